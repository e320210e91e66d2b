#include "diffusion_facilitator/core/dataset/facilitator_motion.h"

#include <cmath>
#include <string>

#include <Eigen/Core>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/equirect_geometry.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"

namespace diffusion_facilitator {

int FacilitatorMotion::validCount() const {
  int n = 0;
  for (auto v : valid) n += v ? 1 : 0;
  return n;
}

FacilitatorMotion facilitatorMotion(const PeopleFrame& current, const PeopleFrame& next, const std::vector<int>& joints,
                                    double min_confidence) {
  for (int j : joints)
    if (j < 0 || j >= kBody25Count) throw InputError("joint index " + std::to_string(j) + " is not a BODY_25 index");
  const std::size_t n = joints.size();
  FacilitatorMotion m;
  m.x.assign(n, 0.f);
  m.y.assign(n, 0.f);
  m.current_valid.assign(n, 0);
  m.dx.assign(n, 0.f);
  m.dy.assign(n, 0.f);
  m.valid.assign(n, 0);
  const Person* a = current.facilitator();
  const Person* b = next.facilitator();
  if (a == nullptr) return m;
  if (current.image_width <= 0 || current.image_height <= 0)
    throw InputError("frame " + std::to_string(current.frame_index) + " has no image size");
  const EquirectGeometry geometry(current.image_width, current.image_height);
  auto usable = [&](const Keypoint& k) {
    return k.valid() && k.confidence >= min_confidence && std::isfinite(k.x) && std::isfinite(k.y);
  };
  for (std::size_t i = 0; i < n; ++i) {
    const Keypoint& ka = a->keypoints[static_cast<std::size_t>(joints[i])];
    if (!usable(ka)) continue;
    m.current_valid[i] = 1;
    m.x[i] = static_cast<float>(ka.x);
    m.y[i] = static_cast<float>(ka.y);
    if (b == nullptr) continue;
    const Keypoint& kb = b->keypoints[static_cast<std::size_t>(joints[i])];
    if (!usable(kb)) continue;
    const Eigen::Vector2d d = geometry.seamAwareDifference({ka.x, ka.y}, {kb.x, kb.y});
    m.dx[i] = static_cast<float>(d.x());
    m.dy[i] = static_cast<float>(d.y());
    m.valid[i] = 1;
  }
  return m;
}

}  // namespace diffusion_facilitator
