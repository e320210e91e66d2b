// SHA-256 of a file, to check that downloaded model weights are the ones the code was written for.
// (No crypto library is among the project's dependencies; this is FIPS 180-4, nothing more.)
#pragma once

#include <string>

namespace diffusion_facilitator {

// Lower-case hex digest of a byte string.
std::string sha256Hex(const std::string& bytes);
// Lower-case hex digest of a file's contents; throws FormatError naming the file if it cannot be read.
std::string sha256FileHex(const std::string& path);

}  // namespace diffusion_facilitator
