#include "diffusion_facilitator/core/config/software_version.h"

namespace diffusion_facilitator {

const char* softwareVersion() { return DF_SOFTWARE_VERSION; }

}  // namespace diffusion_facilitator
