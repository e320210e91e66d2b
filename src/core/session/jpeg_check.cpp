#include "diffusion_facilitator/core/session/jpeg_check.h"

namespace diffusion_facilitator {

bool isJpegData(const unsigned char* data, std::size_t size) {
  return data != nullptr && size >= 3 && data[0] == 0xFF && data[1] == 0xD8 && data[2] == 0xFF;
}

bool jpegIsComplete(const unsigned char* data, std::size_t size) {
  if (!isJpegData(data, size)) return false;
  std::size_t end = size;
  while (end > 0 && data[end - 1] == 0x00) --end;
  // In entropy-coded data FF is always followed by 00 or a restart marker, so FF D9 at the end is the EOI;
  // 4 bytes at least, so that SOI's D8 cannot count as half of it.
  return end >= 4 && data[end - 2] == 0xFF && data[end - 1] == 0xD9;
}

}  // namespace diffusion_facilitator
