# One 2D keypoint in pixels of the source frame; confidence 0 means missing.
float32 x
float32 y
float32 confidence
