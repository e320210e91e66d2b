# Everyone seen in one frame. header.stamp and header.frame_id are the image's.
std_msgs/Header header
uint32 image_width
uint32 image_height
TrackedPerson[] people
