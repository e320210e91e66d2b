// The package's shipped files (config/, urdf/) as a tool's defaults, wherever the tool runs from: installed,
// they are in <prefix>/share/diffusion_facilitator beside <prefix>/lib/diffusion_facilitator/<tool>; built, in
// the source folder the build came from.
#pragma once

#include <string>

namespace diffusion_facilitator {

// `relative` (e.g. "config/simulator.yaml") in the install space's share folder if the running executable is
// installed and the file is there, else in the source folder (DF_SOURCE_DIR).
std::string shippedFile(const std::string& relative);

}  // namespace diffusion_facilitator
