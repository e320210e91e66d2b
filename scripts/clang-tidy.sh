#!/usr/bin/env bash
# clang-tidy (.clang-tidy at the root) over the package's sources, with the compile commands of the last
# build (scripts/build.sh writes compile_commands.json at the root). With no argument, the C++ files changed
# since origin/main (or the last commit); `all` for every source (about an hour on 2 cores: libtorch's and
# ROS's headers are parsed for each file); or the files given. Exits non-zero when clang-tidy reports any.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source "$here/env.sh"
cd "$DF_SOURCE_DIR"
[ -f compile_commands.json ] || { echo "[clang-tidy] no compile_commands.json: run scripts/build.sh first" >&2; exit 2; }
if [ $# -eq 0 ]; then
  base="$(git merge-base HEAD origin/main 2>/dev/null || git rev-parse HEAD~1)"
  mapfile -t files < <(git diff --name-only --diff-filter=d "$base" -- '*.cpp')
elif [ "$1" = all ]; then
  mapfile -t files < <(git ls-files 'src/*.cpp' 'tools/*.cpp')
else
  files=("$@")
fi
[ ${#files[@]} -gt 0 ] || { echo "[clang-tidy] no C++ source to check"; exit 0; }
echo "[clang-tidy] ${#files[@]} files"
status=0
for f in "${files[@]}"; do
  # Only files the build compiles have compile commands (test and benchmark files need a `tests` build).
  grep -q "\"file\": \"$DF_SOURCE_DIR/$f\"" compile_commands.json || { echo "[clang-tidy] $f: not in compile_commands.json, skipped"; continue; }
  clang-tidy -p . --quiet "$f" 2>/dev/null | grep -E 'warning:|error:' -A3 && status=1 || true
done
exit $status
