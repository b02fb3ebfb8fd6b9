# Used to send raw mesh files.
# The filename is used for both debug purposes and to provide a file extension
string filename
# The raw data of the file
uint8[] data
