<library path="lib/libdiffusion_facilitator_nodelets">
  <class name="diffusion_facilitator/capture" type="diffusion_facilitator::CaptureNodelet" base_class_type="nodelet::Nodelet">
    <description>capture_node as a nodelet: 360-degree frames from a camera, a video or an image folder</description>
  </class>
  <class name="diffusion_facilitator/pose" type="diffusion_facilitator::PoseNodelet" base_class_type="nodelet::Nodelet">
    <description>pose_node as a nodelet: everyone's keypoints in each frame</description>
  </class>
</library>
