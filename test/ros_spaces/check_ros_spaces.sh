#!/usr/bin/env bash
# The package as a ROS user finds it in the devel space and in the install space: rospack finds it, rosrun
# runs a tool and a node, and roslaunch starts pipeline.launch, whose five nodes must all come up and stay
# up for a few seconds. The install space is made here (cmake --install into the workspace's install/) and
# used from a clean environment, so nothing of the devel space or the checkout leaks in.
#   check_ros_spaces.sh DEVEL_DIR BUILD_DIR INSTALL_DIR [JUNIT_RESULTS]
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source_dir="$(cd "$here/../.." && pwd)"
devel="$1" build="$2" install="$3" results="${4:-}"
port=$((20000 + RANDOM % 10000))
source "$source_dir/test/script_checks.sh" "[spaces]"
log="$checks_log"  # launch_pipeline keeps roslaunch's output beside it
trap 'rm -f "$log" "$log.launch"' EXIT

# In a fresh shell with only the given space sourced (and Debian's python first on PATH).
in_space() {  # in_space SETUP_BASH SCRIPT
  env -i HOME="$HOME" PATH=/usr/bin:/bin ROS_HOME="${ROS_HOME:-$HOME/.ros}" DF_MODEL_DIR="${DF_MODEL_DIR:-}" \
    XDG_CACHE_HOME="${XDG_CACHE_HOME:-$HOME/.cache}" bash -c "set --; source '$1' && $2"
}

# The pipeline from the space: every node up after 8 s, none died (no_motion policy, the default pose backend).
launch_pipeline() {  # launch_pipeline SETUP_BASH
  in_space "$1" "
    export ROS_MASTER_URI=http://localhost:$port
    roslaunch -p $port diffusion_facilitator pipeline.launch checkpoint:=no_motion > '$log.launch' 2>&1 &
    pid=\$!
    for i in \$(seq 1 40); do rosnode list 2>/dev/null | grep -q people_view_node && break; sleep 0.5; done
    sleep 6
    nodes=\$(rosnode list 2>/dev/null)
    kill -INT \$pid; wait \$pid
    cat '$log.launch'
    for n in pose_node policy_node retarget_node robot_state_publisher people_view_node; do
      echo \"\$nodes\" | grep -qx /\$n || { echo \"node \$n is not running\"; exit 1; }
    done
    ! grep -q 'process has died' '$log.launch'"
}

echo "[spaces] devel space $devel"
check "devel: rospack find" in_space "$devel/setup.bash" "rospack find diffusion_facilitator"
check "devel: rosrun a tool" in_space "$devel/setup.bash" "rosrun diffusion_facilitator simulate_session --help"
check "devel: roslaunch pipeline.launch" launch_pipeline "$devel/setup.bash"

echo "[spaces] install space $install"
check "install: cmake --install" cmake --install "$build"
check "install: the package's share folder" in_space "$install/setup.bash" \
  "test \"\$(rospack find diffusion_facilitator)\" = '$install/share/diffusion_facilitator'"
check "install: rosrun a tool" in_space "$install/setup.bash" "rosrun diffusion_facilitator session_stats --help"
# An installed tool's shipped defaults come from the install space, not from the checkout it was built in.
check "install: a tool's defaults from share/" in_space "$install/setup.bash" \
  "rosrun diffusion_facilitator simulate_session --help | grep -q '(default: $install/share/diffusion_facilitator/config/simulator.yaml)'"
check "install: libraries and headers" test -f "$install/lib/libdiffusion_facilitator_config.so" -a -f "$install/lib/libdiffusion_facilitator_learning.so" -a \
  -f "$install/lib/libdiffusion_facilitator_ros.so" -a \
  -f "$install/include/diffusion_facilitator/core/pose/keypoint.h" -a -f "$install/include/diffusion_facilitator/People.h"
check "install: roslaunch pipeline.launch" launch_pipeline "$install/setup.bash"
rm -f "$log.launch"

checks_finish ros_spaces "$results"
