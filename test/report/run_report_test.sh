#!/usr/bin/env bash
# ctest `report`: the experiment's Python tools on small fake inputs (plain unittest): the report generator
# (test_make_report.py, a fake run folder) and the visible-state probe (test_probe_visible_state.py, hand-made
# datasets), with a junit result for catkin: run_report_test.sh [RESULTS_FILE]
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source_dir="$(cd "$here/../.." && pwd)"
results="${1:-}"
log="$(mktemp)"
/usr/bin/python3 -m unittest discover -s "$here" -p 'test_*.py' -v >"$log" 2>&1
status=$?
cat "$log"
if [ -n "$results" ]; then "$source_dir/scripts/write-junit.sh" "$results" report "$status" "$log"; fi
rm -f "$log"
exit "$status"
