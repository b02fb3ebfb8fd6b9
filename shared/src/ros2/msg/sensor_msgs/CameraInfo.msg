# This message defines meta information for a camera.
std_msgs/Header header
uint32 height
uint32 width
# The distortion model used.
string distortion_model
# The distortion parameters, size depending on the distortion model.
float64[] d
# Intrinsic camera matrix for the raw (distorted) images.
float64[9]  k # 3x3 row-major matrix
# Rectification matrix (stereo cameras only)
float64[9]  r # 3x3 row-major matrix
# Projection/camera matrix
float64[12] p # 3x4 row-major matrix
# Binning refers here to any camera setting which combines rectangular
# neighborhoods of pixels into larger "super-pixels."
uint32 binning_x
uint32 binning_y
# Region of interest (subwindow of full camera resolution)
RegionOfInterest roi
