# Sourced by the tests that are shell scripts (ctest module_boundaries, ros_spaces, experiment_main_job_smoke):
# one line per check, each command's output kept in $checks_log (its tail printed when it fails), then a
# summary line, a junit result and the exit status.
#   source test/script_checks.sh "[name]"
#   check DESCRIPTION COMMAND...
#   checks_finish JUNIT_NAME [RESULTS_FILE]     (exits: 0 when every check passed)
checks_prefix="$1"
checks_source_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
checks_log="$(mktemp)"
failures=0

check() {
  local what="$1"; shift
  if "$@" >>"$checks_log" 2>&1; then
    echo "$checks_prefix ok: $what"
  else
    echo "$checks_prefix FAILED: $what"; failures=$((failures + 1)); tail -n 20 "$checks_log"
  fi
}

checks_finish() {
  local name="$1" results="${2:-}" status=0
  [ "$failures" -eq 0 ] || status=1
  echo "$checks_prefix $failures failed"
  if [ -n "$results" ]; then
    echo "$failures checks failed" >>"$checks_log"
    "$checks_source_dir/scripts/write-junit.sh" "$results" "$name" "$status" "$checks_log"
  fi
  rm -f "$checks_log"
  exit "$status"
}
