# The robot's speed: a burst of actions to retarget_node, checked against the URDF's velocity limits in
# wall-clock time (rostest test/fault/retarget_burst.test). Sourced by fault_injection.sh.

expect_success retarget_burst_velocity_limits "$source_dir/scripts/run-rostest.sh" retarget_burst.test
