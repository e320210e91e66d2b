// The package's version ("0.1.0-<git describe>"), recorded in sessions, datasets and checkpoints.
#pragma once

namespace diffusion_facilitator {

// Compiled into one file only, so that a new commit rebuilds one object, not every torch file.
const char* softwareVersion();

}  // namespace diffusion_facilitator
