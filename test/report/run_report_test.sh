#!/usr/bin/env bash
# ctest `report`: the experiment's report generator (scripts/make-report.py) on a small fake run folder
# (test_make_report.py, plain unittest), with a junit result for catkin: run_report_test.sh [RESULTS_FILE]
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source_dir="$(cd "$here/../.." && pwd)"
results="${1:-}"
log="$(mktemp)"
/usr/bin/python3 "$here/test_make_report.py" -v >"$log" 2>&1
status=$?
cat "$log"
if [ -n "$results" ]; then "$source_dir/scripts/write-junit.sh" "$results" report "$status" "$log"; fi
rm -f "$log"
exit "$status"
