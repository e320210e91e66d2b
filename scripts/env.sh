# Sourced by the scripts: the environment every build and run of the package uses.
# catkin and the ROS python tools need Debian's python3, which must come first on PATH.
export PATH="/usr/bin:/bin:$PATH"
# libtorch's threads: the machines here have 2 cores; more threads than cores only slows it down.
export OMP_NUM_THREADS="${OMP_NUM_THREADS:-$(nproc)}"
DF_SOURCE_DIR="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# The catkin workspace scripts/build.sh makes: src/diffusion_facilitator (a link to this checkout), build/ (the
# CMake build space, where ctest runs), devel/ (setup.bash, the executables) and install/.
DF_WS_DIR="${DF_WS_DIR:-$DF_SOURCE_DIR/build}"
DF_BUILD_DIR="$DF_WS_DIR/build"
DF_DEVEL_DIR="$DF_WS_DIR/devel"
DF_BIN_DIR="$DF_DEVEL_DIR/lib/diffusion_facilitator"
export DF_SOURCE_DIR DF_WS_DIR DF_BUILD_DIR DF_DEVEL_DIR DF_BIN_DIR
