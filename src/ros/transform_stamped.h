// A geometry_msgs/TransformStamped from a position and roll, pitch, yaw (the camera's static frame, people's
// frames).
#pragma once

#include <string>

#include <geometry_msgs/TransformStamped.h>
#include <ros/time.h>

namespace diffusion_facilitator {

geometry_msgs::TransformStamped makeTransform(const ros::Time& stamp, const std::string& parent,
                                              const std::string& child, double x, double y, double z, double roll,
                                              double pitch, double yaw);

}  // namespace diffusion_facilitator
