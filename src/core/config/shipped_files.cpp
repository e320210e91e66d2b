#include "diffusion_facilitator/core/config/shipped_files.h"

#include <filesystem>
#include <system_error>

namespace diffusion_facilitator {

std::string shippedFile(const std::string& relative) {
  namespace fs = std::filesystem;
  std::error_code ec;
  // <prefix>/lib/diffusion_facilitator/<exe> -> <prefix>/share/diffusion_facilitator/<relative>
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed =
        exe.parent_path().parent_path().parent_path() / "share" / "diffusion_facilitator" / relative;
    if (fs::is_regular_file(installed, ec)) return installed.string();
  }
  return std::string(DF_SOURCE_DIR) + "/" + relative;
}

}  // namespace diffusion_facilitator
