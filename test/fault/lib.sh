# Helpers of the fault-injection suite (sourced by fault_injection.sh): one case = one command run as a
# hostile but realistic user would, with what it must do (fail cleanly, or succeed) and what must survive it.
#
# A clean failure: exit status 1 or 2 (runTool's error and usage exits; not a crash, an abort, a signal or
# "command not found"), a message on stderr matching the case's pattern, no sign of an uncaught exception or
# a library's assertion, and no temporary file left beside the output.

tried=0
passed=0
failed_cases=()
verified_files=0

log_dir="$work/logs"
mkdir -p "$log_dir"

# Prints a failed case and why, and remembers it for the summary.
fail_case() {
  local name="$1" why="$2"
  failed_cases+=("$name")
  echo "FAIL  $name: $why"
  if [ -s "$log_dir/$name.err" ]; then sed 's/^/      | /' "$log_dir/$name.err" | tail -n 8; fi
}

pass_case() {
  passed=$((passed + 1))
  echo "ok    $1"
}

# Signs that a library error escaped the tool's boundary or the process crashed.
crash_signs='terminate called|Aborted|Segmentation fault|core dumped|INTERNAL ASSERT|c10::Error|what\(\):|HDF5-DIAG|Traceback'

# expect_error NAME PATTERN COMMAND...: the command must fail cleanly, saying something matching PATTERN
# (an extended regular expression, case-insensitive).
expect_error() {
  local name="$1" pattern="$2"
  shift 2
  tried=$((tried + 1))
  local status=0
  "$@" >"$log_dir/$name.out" 2>"$log_dir/$name.err" </dev/null || status=$?
  if [ "$status" -eq 0 ]; then fail_case "$name" "exit 0, expected an error matching /$pattern/"; return; fi
  if [ "$status" -ne 1 ] && [ "$status" -ne 2 ]; then fail_case "$name" "exit $status (a crash or a signal, not a clean error)"; return; fi
  if grep -Eq "$crash_signs" "$log_dir/$name.err"; then fail_case "$name" "an uncaught library error on stderr"; return; fi
  if ! grep -Eiq "$pattern" "$log_dir/$name.err"; then fail_case "$name" "message does not match /$pattern/"; return; fi
  pass_case "$name"
}

# expect_success NAME COMMAND...: the command must exit 0 (a sibling of an error case: the same input made
# valid, or the run that follows an interrupted one).
expect_success() {
  local name="$1"
  shift
  tried=$((tried + 1))
  local status=0
  "$@" >"$log_dir/$name.out" 2>"$log_dir/$name.err" </dev/null || status=$?
  if [ "$status" -ne 0 ]; then fail_case "$name" "exit $status, expected success"; return; fi
  if grep -Eq "$crash_signs" "$log_dir/$name.err"; then fail_case "$name" "an uncaught library error on stderr"; return; fi
  pass_case "$name"
}

# expect_warning NAME PATTERN COMMAND...: the command must succeed and warn (stderr) with PATTERN.
expect_warning() {
  local name="$1" pattern="$2"
  shift 2
  expect_success "$name" "$@"
  if [ "${failed_cases[-1]:-}" = "$name" ]; then return; fi
  if ! grep -Eiq "$pattern" "$log_dir/$name.err"; then
    passed=$((passed - 1))
    fail_case "$name" "succeeded without a warning matching /$pattern/"
  fi
}

# expect_true NAME DESCRIPTION COMMAND...: a check of what a run left behind (the command's status).
expect_true() {
  local name="$1" what="$2"
  shift 2
  tried=$((tried + 1))
  if "$@" >"$log_dir/$name.err" 2>&1 </dev/null; then pass_case "$name"; else fail_case "$name" "$what"; fi
}

# The hash of a file, or of every file in a folder (names and contents), to show that nothing was lost.
tree_hash() {
  if [ -d "$1" ]; then
    (cd "$1" && find . -type f -print0 | LC_ALL=C sort -z | xargs -0 sha256sum) | sha256sum | cut -d' ' -f1
  else
    sha256sum "$1" | cut -d' ' -f1
  fi
}

declare -A recorded_hash
remember() { recorded_hash["$1"]="$(tree_hash "$1")"; }

# expect_intact NAME PATH: PATH is bit-identical to when remember() recorded it.
expect_intact() {
  local name="$1" path="$2"
  tried=$((tried + 1))
  if [ ! -e "$path" ]; then fail_case "$name" "$path is gone"; return; fi
  if [ "$(tree_hash "$path")" != "${recorded_hash[$path]}" ]; then fail_case "$name" "$path changed"; return; fi
  verified_files=$((verified_files + 1))
  pass_case "$name"
}

# expect_no_temporaries NAME FOLDER: no *.tmp left in FOLDER (a failure cleans up after itself).
expect_no_temporaries() {
  local name="$1" folder="$2"
  tried=$((tried + 1))
  local left
  left="$(find "$folder" -maxdepth 2 -name '*.tmp' 2>/dev/null | head -3)"
  if [ -n "$left" ]; then fail_case "$name" "temporaries left: $left"; else pass_case "$name"; fi
}

# Every file a checkpoint's manifest names has the manifest's size and sha256: a checkpoint that a kill or a
# failed save left behind is either the previous one or the next one, never a mixture.
checkpoint_consistent() {
  /usr/bin/python3 - "$1" <<'EOF'
import hashlib, os, sys, yaml
folder = sys.argv[1]
files = yaml.safe_load(open(os.path.join(folder, "checkpoint.yaml")))["files"]
for key in ("weights", "optimizer"):
    if key not in files:
        continue
    path = os.path.join(folder, files[key])
    data = open(path, "rb").read()
    assert len(data) == files[key + "_bytes"], f"{path}: size {len(data)}, manifest {files[key + '_bytes']}"
    assert hashlib.sha256(data).hexdigest() == files[key + "_sha256"], f"{path}: sha256 differs from the manifest"
EOF
}

# A folder on a small file system of its own (a full disk): a tmpfs of SIZE where this machine lets us mount
# one. Prints the folder, or nothing (then the disk-full cases fall back to a file-size limit, see
# run_with_full_disk).
full_disk_dir=""
make_full_disk() {
  local dir="$work/full_disk"
  mkdir -p "$dir"
  if mount -t tmpfs -o size="$1" tmpfs "$dir" 2>/dev/null; then full_disk_dir="$dir"; fi
}
release_full_disk() {
  if [ -n "$full_disk_dir" ]; then umount "$full_disk_dir" 2>/dev/null || true; fi
}

# run_with_file_limit KIB COMMAND...: the command with every file it writes limited to KIB KiB (EFBIG, as a
# full disk gives ENOSPC; SIGXFSZ ignored so that the write fails instead of killing the process).
run_with_file_limit() {
  local kib="$1"
  shift
  (trap '' XFSZ; ulimit -f "$kib"; exec "$@")
}

# kill_at NAME SECONDS COMMAND...: starts the command, kills it with SIGKILL after SECONDS (fractional).
# Returns 0 if it was killed, 1 if it had already finished.
kill_at() {
  local name="$1" delay="$2"
  shift 2
  "$@" >"$log_dir/$name.out" 2>"$log_dir/$name.err" </dev/null &
  local pid=$!
  sleep "$delay"
  if kill -0 "$pid" 2>/dev/null; then
    kill -KILL "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
    return 0
  fi
  wait "$pid" 2>/dev/null || true
  return 1
}

# A random delay in [LOW, HIGH) seconds from the suite's seeded stream (printed, so a failure can be replayed).
random_delay() {
  local low="$1" high="$2"
  /usr/bin/python3 -c "import random, sys; random.seed(int(sys.argv[3])); print(f'{random.uniform(float(sys.argv[1]), float(sys.argv[2])):.2f}')" \
    "$low" "$high" "$((fault_seed * 1000 + tried))"
}

# Copies a file and flips COUNT bytes spread over it (from 5% to 95% of its length).
flip_bytes() {
  local src="$1" dst="$2" count="$3"
  cp "$src" "$dst"
  /usr/bin/python3 - "$dst" "$count" <<'EOF'
import sys
path, count = sys.argv[1], int(sys.argv[2])
data = bytearray(open(path, "rb").read())
for i in range(count):
    at = int(len(data) * (0.05 + 0.9 * i / max(count - 1, 1)))
    data[at] ^= 0x5A
open(path, "wb").write(bytes(data))
EOF
}

# Copies a file and keeps only its first FRACTION.
truncate_copy() {
  local src="$1" dst="$2" fraction="$3"
  cp "$src" "$dst"
  truncate -s "$(( $(stat -c %s "$src") * fraction / 100 ))" "$dst"
}
