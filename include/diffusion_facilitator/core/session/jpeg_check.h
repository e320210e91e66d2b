// Byte-level checks of JPEG data, for the places frames enter: libjpeg (through OpenCV) decodes a truncated
// stream without an error, filling the missing rows with grey and printing a warning on stderr only, so a
// frame cut off by a full disk or an interrupted copy would otherwise be used as if it were whole.
#pragma once

#include <cstddef>

namespace diffusion_facilitator {

// True if the data begin like a JPEG stream: the SOI marker FF D8 followed by another marker's FF.
bool isJpegData(const unsigned char* data, std::size_t size);

// True if JPEG data end where a whole stream ends: with the EOI marker FF D9, after which only zero bytes
// (padding some cameras and file systems add) may follow. False for a truncated stream and for data too
// short to hold SOI and EOI. Does not decode; corruption in the middle of a stream is not seen.
bool jpegIsComplete(const unsigned char* data, std::size_t size);

}  // namespace diffusion_facilitator
