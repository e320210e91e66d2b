#!/usr/bin/env bash
# The package as catkin_lint -W2 sees it; any error, warning or notice fails. The test of the same name runs
# it: catkin-lint.sh PACKAGE_DIR [JUNIT_RESULTS]
# rosdep's database needs the network, which the machines here do not have: without it catkin_lint checks
# every rule except whether each dependency is a known rosdep key (those are checked against rosdistro's
# base.yaml by hand; docs/ros.md lists them).
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
package_dir="$1"
results="${2:-}"
log="$(mktemp)"
trap 'rm -f "$log"' EXIT
# A clone's folder name is its user's choice (catkin_lint would note that it differs from the package name).
catkin_lint -W2 --ignore package_path_name "$package_dir" 2>&1 | grep -v "cannot load rosdep database\|unknown dependencies will be ignored" >"$log"
cat "$log"
status=0
if grep -Eq ": (error|warning|notice):" "$log"; then status=1; fi
if [ -n "$results" ]; then "$here/write-junit.sh" "$results" catkin_lint "$status" "$log"; fi
exit $status
