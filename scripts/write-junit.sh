#!/usr/bin/env bash
# Writes a one-case junit result (what catkin's run_tests and catkin_test_results read) for a test that is a
# script, not a gtest or a rostest: write-junit.sh RESULTS_FILE NAME STATUS LOG_FILE
# STATUS 0 is a pass; otherwise the case fails with the last lines of LOG_FILE as its message.
set -euo pipefail
results="$1" name="$2" status="$3" log="$4"
mkdir -p "$(dirname "$results")"
escape() { sed -e 's/&/\&amp;/g' -e 's/</\&lt;/g' -e 's/>/\&gt;/g' -e 's/"/\&quot;/g'; }
{
  echo '<?xml version="1.0" encoding="UTF-8"?>'
  if [ "$status" -eq 0 ]; then
    echo "<testsuite name=\"$name\" tests=\"1\" failures=\"0\" errors=\"0\">"
    echo "  <testcase classname=\"diffusion_facilitator\" name=\"$name\"/>"
  else
    echo "<testsuite name=\"$name\" tests=\"1\" failures=\"1\" errors=\"0\">"
    echo "  <testcase classname=\"diffusion_facilitator\" name=\"$name\">"
    echo "    <failure message=\"exit status $status\">"
    tail -n 60 "$log" | escape
    echo "    </failure>"
    echo "  </testcase>"
  fi
  echo "</testsuite>"
} >"$results.tmp"
mv "$results.tmp" "$results"
