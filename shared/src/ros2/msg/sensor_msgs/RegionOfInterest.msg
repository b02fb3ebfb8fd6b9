# This message is used to specify a region of interest within an image.
uint32 x_offset  # Leftmost pixel of the ROI
uint32 y_offset  # Topmost pixel of the ROI
uint32 height    # Height of ROI
uint32 width     # Width of ROI
bool do_rectify
