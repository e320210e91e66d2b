#include <gtest/gtest.h>

#include <c10/util/Exception.h>

#include "diffusion_facilitator/core/config/command_line.h"
#include "diffusion_facilitator/learning/tool/libtorch_errors.h"

namespace diffusion_facilitator {
namespace {

int throwsTorchError(int, char**) {
  TORCH_CHECK(false, "observation must be 3x128x128");
  return 0;
}

int throwsCoreError(int, char**) { throw InputError("a core error"); }

int succeeds(int, char**) { return 0; }

int run(int (*body)(int, char**), std::string* err) {
  std::string program = "tool";
  char* argv[] = {program.data(), nullptr};
  testing::internal::CaptureStderr();
  const int rc = runTool("tool", body, 1, argv);
  *err = testing::internal::GetCapturedStderr();
  return rc;
}

TEST(LibtorchErrors, ReportedAsOneLineCoreErrorWithExitStatusOne) {
  std::string err;
  EXPECT_EQ(run(withLibtorchErrors<throwsTorchError>, &err), 1);
  EXPECT_EQ(err.rfind("tool: libtorch error: ", 0), 0u) << err;
  EXPECT_NE(err.find("observation must be 3x128x128"), std::string::npos) << err;
  EXPECT_EQ(err.find("unexpected error"), std::string::npos) << err;
  EXPECT_EQ(err.find('\n'), err.size() - 1) << err;  // one line, no backtrace
  EXPECT_EQ(run(withLibtorchErrors<throwsCoreError>, &err), 1);
  EXPECT_EQ(err, "tool: a core error\n");
  EXPECT_EQ(run(withLibtorchErrors<succeeds>, &err), 0);
  EXPECT_EQ(err, "");
}

}  // namespace
}  // namespace diffusion_facilitator
