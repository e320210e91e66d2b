#!/usr/bin/env bash
# Runs one rostest of the package (in the devel space's environment; the fault suite's own rostest) and, when it fails, prints what its test nodes
# reported, so that a CI log says why. (rostest --text would show it live, but then its exit status does not
# reflect the result.)
set -uo pipefail
test_file="$1"
ROS_HOME="${ROS_HOME:-$HOME/.ros}"
results="$ROS_HOME/test_results/diffusion_facilitator"
rm -rf "$results"
rostest diffusion_facilitator "$test_file"
status=$?
if [ $status -ne 0 ]; then
  # On stderr, and the failures last: a caller that keeps only stderr's tail (the fault-injection suite) still
  # shows which check failed and why.
  {
    echo "---- rostest $test_file failed; test node results and logs:"
    latest_log="$(ls -td "$ROS_HOME"/log/*/ 2>/dev/null | head -1)"
    [ -n "$latest_log" ] && tail -n 40 "$latest_log"/*.log 2>/dev/null
    for f in "$results"/*.xml; do [ -f "$f" ] && { echo "== $f"; cat "$f"; echo; }; done
    echo "---- the failed checks of $test_file:"
    grep -ho '<failure[^>]*>' "$results"/*.xml 2>/dev/null | sed 's/&#x0A;/ /g; s/&lt;/</g; s/&gt;/>/g; s/&quot;/"/g; s/&amp;/\&/g'
  } >&2
fi
exit $status
