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

}  // namespace diffusion_facilitator
