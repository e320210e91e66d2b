// The rule every tool that writes follows before it does any work: an existing file is replaced only when
// asked (--overwrite), never a folder, a device or one of the tool's own inputs. The tools then write
// temporaryOutputPath(path) in the same folder and rename it over path once it is complete, so that a
// failure or a kill leaves the old file as it was (and the temporary is removed after a failure).
#pragma once

#include <string>
#include <vector>

namespace diffusion_facilitator {

// path + ".tmp": the same folder, so that the final rename is atomic.
std::string temporaryOutputPath(const std::string& path);

// Throws InputError, naming `what` (e.g. "--output"), when path
//   - is empty, is (or resolves to) a folder or is not a regular file (a device such as /dev/full, a pipe);
//   - equals one of `inputs` (files) or lies inside one of them (folders), after resolving symbolic links;
//     whatever `overwrite` says;
//   - its temporary (temporaryOutputPath) exists and is not a regular file, or is one of the inputs;
//   - its folder exists but is not a folder;
//   - exists and overwrite is false ("nothing was overwritten").
// Inputs that are empty strings are ignored. A missing output (and a missing folder) is fine.
void checkOutputPath(const std::string& path, const std::vector<std::string>& inputs, bool overwrite,
                     const std::string& what);

// The same rule for an output folder (a session): throws InputError, naming `what`, when path is empty,
// exists and is not a folder, equals one of `inputs`, lies inside one, or holds one (replacing the folder
// would delete the input). Whether an existing session may be replaced is the session writer's check.
void checkOutputFolder(const std::string& path, const std::vector<std::string>& inputs, const std::string& what);

// THE way every output file reaches its place: made under a temporary name in the same folder, then moved
// over `path` by commit() (one rename, so a reader sees the old file or the whole new one). Until commit(),
// the destructor removes the temporary: a failure or an exception on the way leaves the old file as it was.
// For files a library writes itself (HDF5, rosbag, a video writer): hand it temporaryPath().
class AtomicOutputFile {
 public:
  // temporary: where the file is made; empty: temporaryOutputPath(path). It must lie in path's folder.
  explicit AtomicOutputFile(std::string path, std::string temporary = "");
  ~AtomicOutputFile();
  AtomicOutputFile(const AtomicOutputFile&) = delete;
  AtomicOutputFile& operator=(const AtomicOutputFile&) = delete;

  const std::string& path() const { return path_; }
  const std::string& temporaryPath() const { return temporary_; }
  // Moves the finished temporary over path. Throws FormatError naming path and why (the temporary is
  // removed then too).
  void commit();
  // Removes the temporary now (a regular file only, never a folder); nothing is thrown.
  void discard() noexcept;

 private:
  std::string path_;
  std::string temporary_;
  bool committed_ = false;
};

// Writes `bytes` to temporaryOutputPath(path), flushes it and renames it over path, so that a reader sees
// the old file or the whole new one. Throws FormatError naming path and the reason (writeFailureHint); the
// temporary is removed after a failure. (The output rule, checkOutputPath, is the caller's.)
void writeFileAtomically(const std::string& path, const std::string& bytes);

// Why a write failed, for the message a tool prints: from errno read right after the failure, else from
// a library's text (libtorch, rosbag, HDF5 may lose errno), else by looking at the file system holding
// `where` (a file or folder; statvfs: mounted read-only, or less than 1 MiB free). "disk full" only for a
// full disk, "read-only file system", "permission denied", "file too large ..."; "" when nothing says (no
// guess).
std::string writeFailureReason(int saved_errno, const std::string& library_message = "", const std::string& where = "");
// " (reason)" or "", to append to a message.
std::string writeFailureHint(int saved_errno, const std::string& library_message = "", const std::string& where = "");

}  // namespace diffusion_facilitator
