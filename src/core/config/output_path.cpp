#include "diffusion_facilitator/core/config/output_path.h"

#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <system_error>
#include <utility>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {
namespace fs = std::filesystem;

namespace {

// Absolute, symbolic links resolved as far as the path exists, "." and ".." removed.
fs::path resolved(const std::string& p) {
  std::error_code ec;
  fs::path r = fs::weakly_canonical(fs::absolute(p), ec);
  if (ec) r = fs::absolute(p).lexically_normal();
  return r;
}

bool inside(const fs::path& child, const fs::path& folder) {
  auto c = child.begin();
  for (auto f = folder.begin(); f != folder.end(); ++f, ++c) {
    if (f->empty() && std::next(f) == folder.end()) break;  // trailing separator
    if (c == child.end() || *c != *f) return false;
  }
  return true;
}

std::string describe(fs::file_type t) {
  switch (t) {
    case fs::file_type::directory:
      return "a folder";
    case fs::file_type::character:
    case fs::file_type::block:
      return "a device";
    case fs::file_type::fifo:
      return "a pipe";
    case fs::file_type::socket:
      return "a socket";
    default:
      return "not a regular file";
  }
}

void checkNotAnInput(const std::string& path, const fs::path& target, const std::vector<std::string>& inputs,
                     const std::string& what) {
  for (const std::string& in : inputs) {
    if (in.empty()) continue;
    const fs::path r = resolved(in);
    std::error_code ec;
    if (target == r) throw InputError(what + " " + path + ": is one of the inputs (" + in + "); choose another output");
    if (fs::is_directory(r, ec) && inside(target, r))
      throw InputError(what + " " + path + ": lies inside the input folder " + in + "; write it outside the input");
  }
}

}  // namespace

std::string temporaryOutputPath(const std::string& path) { return path + ".tmp"; }

void checkOutputPath(const std::string& path, const std::vector<std::string>& inputs, bool overwrite,
                     const std::string& what) {
  if (path.empty()) throw InputError(what + ": empty path");
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);  // follows symbolic links
  const bool exists = fs::exists(st);
  if (exists && !fs::is_regular_file(st))
    throw InputError(what + " " + path + ": is " + describe(st.type()) + ", not a file; give the path of a file");
  checkNotAnInput(path, resolved(path), inputs, what);
  const std::string tmp = temporaryOutputPath(path);
  const fs::file_status tst = fs::symlink_status(tmp, ec);
  if (fs::exists(tst) && !fs::is_regular_file(tst))
    throw InputError(what + " " + path + ": its temporary " + tmp + " exists and is " +
                     (fs::is_symlink(tst) ? std::string("a symbolic link") : describe(tst.type())) +
                     "; remove it or choose another output");
  checkNotAnInput(path, resolved(tmp), inputs, what);
  const fs::path parent = fs::absolute(path).parent_path();
  const fs::file_status pst = fs::status(parent, ec);
  if (fs::exists(pst) && !fs::is_directory(pst))
    throw InputError(what + " " + path + ": " + parent.string() + " is not a folder");
  if (exists && !overwrite)
    throw InputError(what + " " + path + ": already exists; nothing was overwritten (pass --overwrite to replace it)");
}

void checkOutputFolder(const std::string& path, const std::vector<std::string>& inputs, const std::string& what) {
  if (path.empty()) throw InputError(what + ": empty path");
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (fs::exists(st) && !fs::is_directory(st))
    throw InputError(what + " " + path + ": is " + describe(st.type()) + ", not a folder; give the path of a folder");
  const fs::path out = resolved(path);
  for (const std::string& input : inputs) {
    if (input.empty()) continue;
    const fs::path in = resolved(input);
    if (inside(out, in) || inside(in, out))
      throw InputError(what + " " + path + ": " +
                       (out == in         ? "is the input "
                        : inside(out, in) ? "lies inside the input "
                                          : "holds the input ") +
                       input + "; write the output elsewhere (nothing was written)");
  }
}

AtomicOutputFile::AtomicOutputFile(std::string path, std::string temporary)
    : path_(std::move(path)), temporary_(temporary.empty() ? temporaryOutputPath(path_) : std::move(temporary)) {}

AtomicOutputFile::~AtomicOutputFile() {
  if (!committed_) discard();
}

void AtomicOutputFile::discard() noexcept {
  std::error_code ec;
  if (fs::is_regular_file(fs::symlink_status(temporary_, ec))) fs::remove(temporary_, ec);  // ours; never a folder
}

void AtomicOutputFile::commit() {
  std::error_code ec;
  fs::rename(temporary_, path_, ec);
  if (ec) {
    discard();
    throw FormatError(path_ + ": cannot move the written file into place: " + ec.message() +
                      writeFailureHint(ec.value(), "", path_) + "; nothing was replaced");
  }
  committed_ = true;
}

void writeFileAtomically(const std::string& path, const std::string& bytes) {
  AtomicOutputFile out(path);
  auto fail = [&](const std::string& what, int saved_errno) {
    out.discard();
    return FormatError(path + ": " + what + writeFailureHint(saved_errno, "", path) + "; nothing was replaced");
  };
  {
    errno = 0;
    std::ofstream f(out.temporaryPath(), std::ios::binary | std::ios::trunc);
    if (!f) throw fail("cannot create " + out.temporaryPath(), errno);
    // errno from the write itself: a large write reaches the disk (and fails) before the flush.
    errno = 0;
    f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!f.flush()) throw fail("write failed", errno);
    f.close();
    if (f.fail()) throw fail("write failed", errno);
  }
  out.commit();
}

std::string writeFailureReason(int saved_errno, const std::string& library_message, const std::string& where) {
  struct Known {
    int code;
    const char* reason;
  };
  static const Known known[] = {
      {ENOSPC, "no space left on the device: disk full"},
      {EDQUOT, "disk quota exceeded"},
      {EFBIG, "file too large for the file system or the process's file-size limit"},
      {EROFS, "read-only file system"},
      {EACCES, "permission denied"},
      {EPERM, "operation not permitted"},
      {EIO, "input/output error: the device failed"},
  };
  for (const Known& k : known)
    if (saved_errno == k.code) return k.reason;
  // Libraries that wrap the failure: their text carries strerror's words or the errno's name or number.
  for (const Known& k : known)
    if (!library_message.empty() &&
        (library_message.find(std::strerror(k.code)) != std::string::npos ||
         library_message.find("errno " + std::to_string(k.code)) != std::string::npos ||
         library_message.find("error code: " + std::to_string(k.code)) != std::string::npos))
      return k.reason;
  // Neither says: the file system itself does.
  if (!where.empty()) {
    std::error_code ec;
    fs::path probe = fs::absolute(where);
    while (!probe.empty() && !fs::exists(probe, ec) && probe != probe.root_path()) probe = probe.parent_path();
    struct statvfs st {};
    if (::statvfs(probe.c_str(), &st) == 0) {
      if (st.f_flag & ST_RDONLY) return "read-only file system";
      const unsigned long long free_bytes = static_cast<unsigned long long>(st.f_bavail) * st.f_frsize;
      if (free_bytes < (1ull << 20))
        return "no space left on the device: disk full (" + std::to_string(free_bytes / 1024) + " KiB free)";
    }
    if (::access(probe.c_str(), W_OK) != 0 && errno == EACCES) return "permission denied";
  }
  return "";
}

std::string writeFailureHint(int saved_errno, const std::string& library_message, const std::string& where) {
  const std::string reason = writeFailureReason(saved_errno, library_message, where);
  return reason.empty() ? "" : " (" + reason + ")";
}

}  // namespace diffusion_facilitator
