# This message contains a compressed image.
std_msgs/Header header # Header timestamp should be acquisition time of image
string format                # Specifies the format of the data
uint8[] data                 # Compressed image buffer
