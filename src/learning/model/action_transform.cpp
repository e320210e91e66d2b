#include "diffusion_facilitator/learning/model/action_transform.h"

namespace diffusion_facilitator {

const EnumNames<ActionTransform>& actionTransformNames() {
  static const EnumNames<ActionTransform> names = {{"none", ActionTransform::kNone},
                                                   {"asinh", ActionTransform::kAsinh}};
  return names;
}

}  // namespace diffusion_facilitator
