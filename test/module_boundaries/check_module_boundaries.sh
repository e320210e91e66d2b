#!/usr/bin/env bash
# The include check of cmake/check_module_includes.cmake, on made-up modules: it must refuse a wrong-way
# include and another module's private header, name the file and header, and pass a file that keeps to
# its modules. Usage: check_module_boundaries.sh SOURCE_DIR [RESULTS_FILE]
set -uo pipefail
source_dir="$1" results="${2:-}"
script="$source_dir/cmake/check_module_includes.cmake"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
source "$source_dir/test/script_checks.sh" "[boundaries]"
# run_check NAME FILE...: the check of a module "pose" that may use config's and its own headers.
run_check() {
  local name="$1"; shift
  cat >"$work/$name.cmake" <<LISTS
set(DF_CHECK_NAME "$name")
set(DF_CHECK_DEPENDS "pose")
set(DF_CHECK_FILES "$(IFS=';'; echo "$*")")
set(DF_CHECK_ALLOWED "diffusion_facilitator/core/pose/;diffusion_facilitator/core/config/;diffusion_facilitator/core/errors.h")
set(DF_CHECK_PRIVATE "core/pose/")
set(DF_CHECK_STAMP "$work/$name.stamp")
LISTS
  cmake -DDF_CHECK_LISTS="$work/$name.cmake" -P "$script" >"$work/$name.out" 2>&1
}
printf '#include "diffusion_facilitator/core/pose/keypoint.h"\n#include "diffusion_facilitator/core/errors.h"\n#include "core/pose/detail.h"\n#include <vector>\n#include "opencv2/core.hpp"\n' >"$work/good.cpp"
printf '#include "diffusion_facilitator/core/pose/keypoint.h"\n  #  include "diffusion_facilitator/core/session/session.h"\n' >"$work/wrong_way.cpp"
printf '#include "ros/node_main.h"\n' >"$work/private.cpp"

check "a file within its modules passes and leaves the stamp" bash -c "$(declare -f run_check); work='$work' script='$script'; run_check good '$work/good.cpp' && test -f '$work/good.stamp'"
check "a wrong-way include fails, naming file and header" bash -c "$(declare -f run_check); work='$work' script='$script'; ! run_check wrong '$work/good.cpp' '$work/wrong_way.cpp' && grep -q 'wrong_way.cpp: #include \"diffusion_facilitator/core/session/session.h\"' '$work/wrong.out' && ! grep -q 'good.cpp' '$work/wrong.out' && ! test -f '$work/wrong.stamp'"
check "another module's private header fails" bash -c "$(declare -f run_check); work='$work' script='$script'; ! run_check private '$work/private.cpp' && grep -q 'private.cpp: #include \"ros/node_main.h\"' '$work/private.out'"

checks_finish module_boundaries "$results"
