// For the offline tools that use libtorch (train_policy, evaluate_policy): its c10::Error is not a core
// Error (df_core, where runTool lives, cannot see torch), so without this it would reach runTool as an
// "unexpected error" with a C++ backtrace. Turned into a core Error it is reported like any other:
// "TOOL: libtorch error: what" and exit status 1.
#pragma once

#include <string>

#include <c10/util/Exception.h>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {

// Use as runTool(program, withLibtorchErrors<body>, argc, argv) (tools/train_policy.cpp).
template <int (*Body)(int, char**)>
int withLibtorchErrors(int argc, char** argv) {
  try {
    return Body(argc, argv);
  } catch (const c10::Error& e) {
    throw Error(std::string("libtorch error: ") + e.what_without_backtrace());
  }
}

}  // namespace diffusion_facilitator
