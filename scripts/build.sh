#!/usr/bin/env bash
# Builds the package as a ROS user would: in a catkin workspace (DF_WS_DIR, default build/) whose src/ holds
# the package (links to this checkout), with catkin_make. build.sh [MAKE_TARGETS...], e.g. `build.sh all tests` (what
# scripts/test.sh builds) or `build.sh install`.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
jobs="${DF_JOBS:-$(nproc)}"
if [ -f "$DF_WS_DIR/CMakeCache.txt" ]; then
  # A build/ from before the workspace layout (a plain CMake build of the package): it cannot be reused.
  echo "[build] $DF_WS_DIR holds a build from before the catkin workspace layout; moving it to $DF_WS_DIR-old-layout"
  rm -rf "$DF_WS_DIR-old-layout"; mv "$DF_WS_DIR" "$DF_WS_DIR-old-layout"
  exec "$0" "$@"
fi
# The workspace lives inside the checkout, so src/diffusion_facilitator cannot be a link to the checkout:
# roslaunch, rosrun and rospack search a package's folder following links, and would go round build/src/...
# without end. It is a folder of links to the checkout's entries instead, all but the workspace itself
# (build*) and .git; they are made afresh each time, so an entry added to or removed from the checkout follows.
# Every entry is a symbolic link but package.xml, a hard link: catkin installs that file as it finds it, and
# the install space must not point back into the checkout (CMakeLists.txt installs the folders' contents).
package_dir="$DF_WS_DIR/src/diffusion_facilitator"
[ -L "$package_dir" ] && rm "$package_dir"
mkdir -p "$package_dir"
find "$package_dir" -mindepth 1 -maxdepth 1 \( -type l -o -type f \) -delete
find "$package_dir" -mindepth 1 -maxdepth 1 -type d -exec rm -rf {} +  # copies left by an earlier layout
for entry in "$DF_SOURCE_DIR"/* "$DF_SOURCE_DIR"/.[!.]*; do
  [ -e "$entry" ] || continue
  name="$(basename "$entry")"
  case "$name" in build* | .git) continue ;; esac
  [ "$(cd "$entry" 2>/dev/null && pwd)" = "$(cd "$DF_WS_DIR" && pwd)" ] && continue
  if [ "$name" = package.xml ]; then ln "$entry" "$package_dir/$name"; else ln -s "$entry" "$package_dir/$name"; fi
done
# Nor may catkin find the package a second time below build/ when the checkout sits in another workspace.
touch "$DF_WS_DIR/CATKIN_IGNORE"
# The package's build options from the environment, when set (CI sets DIFFUSION_FACILITATOR_WARNINGS_AS_ERRORS=ON); otherwise
# whatever the build space was configured with stays.
options=()
for option in DIFFUSION_FACILITATOR_WARNINGS_AS_ERRORS DIFFUSION_FACILITATOR_SANITIZE; do
  [ -n "${!option:-}" ] && options+=("-D$option=${!option}")
done
echo "[build] catkin_make in the workspace $DF_WS_DIR (${*:-all}) with $jobs jobs${options:+ (${options[*]})}"
catkin_make -C "$DF_WS_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_EXPORT_COMPILE_COMMANDS=ON "${options[@]}" \
  -j"$jobs" "$@"
# compile_commands.json for clangd and clang-tidy (scripts/clang-tidy.sh), with the checkout's paths rather
# than the workspace's links to them. Only the default workspace writes it into the checkout.
if [ -f "$DF_BUILD_DIR/compile_commands.json" ] && [ "$DF_WS_DIR" = "$DF_SOURCE_DIR/build" ]; then
  sed "s#$DF_WS_DIR/src/diffusion_facilitator/#$DF_SOURCE_DIR/#g" "$DF_BUILD_DIR/compile_commands.json" \
    >"$DF_SOURCE_DIR/compile_commands.json.tmp"
  mv "$DF_SOURCE_DIR/compile_commands.json.tmp" "$DF_SOURCE_DIR/compile_commands.json"
fi
