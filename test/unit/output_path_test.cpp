// checkOutputPath: what a tool that writes may replace; writeFileAtomically and the reason a write failed
// (core/config/output_path.h).
#include <gtest/gtest.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "diffusion_facilitator/core/config/output_path.h"
#include "diffusion_facilitator/core/errors.h"
#include "test_temp_dir.h"

namespace diffusion_facilitator {
namespace {
namespace fs = std::filesystem;

void touch(const fs::path& p, const std::string& text = "x") { std::ofstream(p) << text; }

std::string messageOf(const std::string& path, const std::vector<std::string>& inputs, bool overwrite) {
  try {
    checkOutputPath(path, inputs, overwrite, "--output");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(OutputPath, ANewFileIsFineAnExistingOneNeedsOverwrite) {
  TestTempDir dir;
  const std::string out = (dir.path() / "out.h5").string();
  EXPECT_NO_THROW(checkOutputPath(out, {}, false, "--output"));
  EXPECT_NO_THROW(checkOutputPath((dir.path() / "new" / "deeper" / "out.h5").string(), {}, false, "--output"));
  touch(out, "old");
  const std::string msg = messageOf(out, {}, false);
  EXPECT_NE(msg.find("already exists"), std::string::npos) << msg;
  EXPECT_NE(msg.find("nothing was overwritten"), std::string::npos) << msg;
  EXPECT_NE(msg.find("--overwrite"), std::string::npos) << msg;
  EXPECT_NO_THROW(checkOutputPath(out, {}, true, "--output"));
  std::ifstream f(out);
  std::string text;
  f >> text;
  EXPECT_EQ(text, "old");  // checking changes nothing
  EXPECT_EQ(temporaryOutputPath(out), out + ".tmp");
}

TEST(OutputPath, RefusesFoldersAndDevicesWhateverOverwriteSays) {
  TestTempDir dir;
  for (bool overwrite : {false, true}) {
    EXPECT_NE(messageOf(dir.str(), {}, overwrite).find("a folder"), std::string::npos);
    if (fs::exists("/dev/full")) {
      EXPECT_NE(messageOf("/dev/full", {}, overwrite).find("a device"), std::string::npos);
    }
    if (fs::exists("/dev/null")) {
      EXPECT_THROW(checkOutputPath("/dev/null", {}, overwrite, "x"), InputError);
    }
  }
  EXPECT_THROW(checkOutputPath("", {}, true, "--output"), InputError);
  // A symbolic link to a folder is a folder.
  fs::create_symlink(dir.path(), dir.path() / "link");
  EXPECT_THROW(checkOutputPath((dir.path() / "link").string(), {}, true, "--output"), InputError);
  // A file where the output's folder should be.
  touch(dir.path() / "file");
  EXPECT_THROW(checkOutputPath((dir.path() / "file" / "out.h5").string(), {}, true, "--output"), InputError);
}

TEST(OutputPath, RefusesAnInputOrAPathInsideAnInputFolder) {
  TestTempDir dir;
  const fs::path session = dir.path() / "session";
  fs::create_directories(session);
  touch(session / "session.yaml");
  const fs::path config = dir.path() / "learning.yaml";
  touch(config);
  const std::vector<std::string> inputs = {session.string(), config.string(), ""};
  for (bool overwrite : {false, true}) {
    EXPECT_NE(messageOf((session / "session.yaml").string(), inputs, overwrite).find("inside the input folder"),
              std::string::npos);
    EXPECT_THROW(checkOutputPath((session / "new.h5").string(), inputs, overwrite, "--output"), InputError);
    EXPECT_THROW(checkOutputPath((session / "sub" / ".." / "x.h5").string(), inputs, overwrite, "--output"),
                 InputError);
    EXPECT_NE(messageOf(config.string(), inputs, overwrite).find("one of the inputs"), std::string::npos);
    // The same file by another spelling or through a symbolic link.
    EXPECT_THROW(checkOutputPath((dir.path() / "session" / ".." / "learning.yaml").string(), inputs, overwrite, "o"),
                 InputError);
  }
  fs::create_symlink(config, dir.path() / "alias.yaml");
  EXPECT_THROW(checkOutputPath((dir.path() / "alias.yaml").string(), inputs, true, "--output"), InputError);
  // A sibling whose name starts like the session folder is not inside it.
  EXPECT_NO_THROW(checkOutputPath((dir.path() / "session2.h5").string(), inputs, false, "--output"));
  EXPECT_NO_THROW(checkOutputPath((dir.path() / "session.h5").string(), inputs, false, "--output"));
  // A relative spelling of a path inside the session.
  const fs::path cwd = fs::current_path();
  fs::current_path(session);
  EXPECT_THROW(checkOutputPath("out.h5", inputs, true, "--output"), InputError);
  fs::current_path(cwd);
}

TEST(OutputPath, RefusesATemporaryThatIsNotAPlainFile) {
  TestTempDir dir;
  const std::string out = (dir.path() / "out.bag").string();
  touch(out + ".tmp");  // a stale temporary from a killed run is replaced
  EXPECT_NO_THROW(checkOutputPath(out, {}, false, "OUT.bag"));
  fs::remove(out + ".tmp");
  fs::create_directories(out + ".tmp");
  EXPECT_THROW(checkOutputPath(out, {}, false, "OUT.bag"), InputError);
  fs::remove(out + ".tmp");
  touch(dir.path() / "precious");
  fs::create_symlink(dir.path() / "precious", out + ".tmp");  // would be truncated through the link
  EXPECT_THROW(checkOutputPath(out, {}, false, "OUT.bag"), InputError);
}

std::string readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(WriteFileAtomically, WritesAndReplacesWholeFilesWithNoTemporaryLeft) {
  TestTempDir dir;
  const fs::path out = dir.path() / "results.csv";
  writeFileAtomically(out.string(), "first\n");
  EXPECT_EQ(readAll(out), "first\n");
  writeFileAtomically(out.string(), std::string("second\0binary", 13));
  EXPECT_EQ(readAll(out), std::string("second\0binary", 13));
  EXPECT_FALSE(fs::exists(temporaryOutputPath(out.string())));
}

TEST(WriteFileAtomically, AFailureNamesThePathAndLeavesTheOldFile) {
  TestTempDir dir;
  const fs::path out = dir.path() / "kept.csv";
  touch(out, "old");
  // The temporary cannot be made: a folder stands where it would go.
  fs::create_directories(temporaryOutputPath(out.string()));
  try {
    writeFileAtomically(out.string(), "new");
    FAIL() << "no error";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find(out.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("nothing was replaced"), std::string::npos) << e.what();
  }
  EXPECT_EQ(readAll(out), "old");
  EXPECT_THROW(writeFileAtomically((dir.path() / "no_such_folder" / "x.csv").string(), "x"), FormatError);
}

TEST(WriteFailureReason, NamesTheCauseOnlyWhenErrnoOrTheLibrarySaysIt) {
  EXPECT_NE(writeFailureReason(ENOSPC).find("disk full"), std::string::npos);
  EXPECT_NE(writeFailureReason(EROFS).find("read-only"), std::string::npos);
  EXPECT_EQ(writeFailureReason(EROFS).find("disk full"), std::string::npos);
  EXPECT_NE(writeFailureReason(EACCES).find("permission"), std::string::npos);
  EXPECT_NE(writeFailureReason(EFBIG).find("too large"), std::string::npos);
  EXPECT_EQ(writeFailureReason(0), "");
  EXPECT_EQ(writeFailureReason(0, "some unrelated failure"), "");
  // A library that only gives text (libtorch's "errno 28", strerror's words in rosbag's message).
  EXPECT_NE(writeFailureReason(0, "PytorchStreamWriter failed writing file: errno 28").find("disk full"),
            std::string::npos);
  EXPECT_NE(writeFailureReason(0, std::string("write: ") + std::strerror(EROFS)).find("read-only"), std::string::npos);
  EXPECT_EQ(writeFailureHint(0), "");
  EXPECT_EQ(writeFailureHint(EROFS), " (read-only file system)");
}

}  // namespace
}  // namespace diffusion_facilitator
