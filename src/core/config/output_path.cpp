#include "diffusion_facilitator/core/config/output_path.h"

#include <filesystem>
#include <iterator>
#include <system_error>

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
    case fs::file_type::directory: return "a folder";
    case fs::file_type::character:
    case fs::file_type::block: return "a device";
    case fs::file_type::fifo: return "a pipe";
    case fs::file_type::socket: return "a socket";
    default: return "not a regular file";
  }
}

void checkNotAnInput(const std::string& path, const fs::path& target, const std::vector<std::string>& inputs,
                     const std::string& what) {
  for (const std::string& in : inputs) {
    if (in.empty()) continue;
    const fs::path r = resolved(in);
    std::error_code ec;
    if (target == r)
      throw InputError(what + " " + path + ": is one of the inputs (" + in + "); choose another output");
    if (fs::is_directory(r, ec) && inside(target, r))
      throw InputError(what + " " + path + ": lies inside the input folder " + in +
                       "; write it outside the input");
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

}  // namespace diffusion_facilitator
