#include "diffusion_facilitator/core/observation/keypoint_features.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/equirect_geometry.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"

namespace diffusion_facilitator {
namespace {

constexpr double kOffsetUnitRad = 0.2;

struct Centre {
  double x = 0.0, y = 0.0;
  bool valid = false;
};

bool usable(const Keypoint& k, double min_confidence) {
  return k.valid() && k.confidence >= min_confidence && std::isfinite(k.x) && std::isfinite(k.y) &&
         std::isfinite(k.confidence);
}

// Seam-aware mean of the torso points (nose, neck, shoulders, mid-hip), or of any usable point.
Centre personCentre(const Person& p, const EquirectGeometry& g, double min_confidence) {
  static const int kTorso[] = {kNeck, kRShoulder, kLShoulder, kMidHip, kNose};
  Centre c;
  for (int pass = 0; pass < 2 && !c.valid; ++pass) {
    double anchor = 0.0, sum_dx = 0.0, sum_y = 0.0;
    int n = 0;
    auto add = [&](const Keypoint& k) {
      if (!usable(k, min_confidence)) return;
      if (n == 0) anchor = k.x;
      sum_dx += g.wrappedDx(anchor, k.x);
      sum_y += k.y;
      ++n;
    };
    if (pass == 0)
      for (int j : kTorso) add(p.keypoints[static_cast<std::size_t>(j)]);
    else
      for (const Keypoint& k : p.keypoints) add(k);
    if (n > 0) {
      c.x = g.wrapX(anchor + sum_dx / n);
      c.y = sum_y / n;
      c.valid = true;
    }
  }
  return c;
}

// The persons of the slots, in the features' order, and the reference direction.
struct Slots {
  struct Slot {
    const Person* person = nullptr;  // nullptr: an empty slot
    Centre centre;
  };
  std::vector<Slot> slots;  // max_people entries, slot 0 the facilitator's
  double reference_x = 0.0;
};

Slots slotPeople(const PeopleFrame& frame, const ObservationSpec& spec, const EquirectGeometry& g) {
  Slots out;
  out.slots.resize(static_cast<std::size_t>(spec.max_people));
  const double rad_per_px_x = 2.0 * M_PI / frame.image_width;
  const Person* facilitator = frame.facilitator();
  out.reference_x = (frame.image_width - 1) / 2.0;  // azimuth 0
  if (facilitator) {
    const Centre c = personCentre(*facilitator, g, spec.min_confidence);
    if (c.valid) {
      out.reference_x = c.x;
      out.slots[0] = {facilitator, c};
    }
  }
  struct Other {
    const Person* person;
    Centre centre;
    double relative_azimuth;
  };
  std::vector<Other> others;
  for (const Person& p : frame.people) {
    if (&p == facilitator) continue;
    const Centre c = personCentre(p, g, spec.min_confidence);
    if (!c.valid) continue;
    others.push_back({&p, c, g.wrappedDx(out.reference_x, c.x) * rad_per_px_x});
  }
  std::sort(others.begin(), others.end(),
            [](const Other& a, const Other& b) { return a.relative_azimuth < b.relative_azimuth; });
  // Slot 0 belongs to the facilitator, seen or not.
  for (std::size_t k = 0; k < others.size() && k + 1 < out.slots.size(); ++k)
    out.slots[k + 1] = {others[k].person, others[k].centre};
  return out;
}

void requireImageSize(const PeopleFrame& frame) {
  if (frame.image_width <= 0 || frame.image_height <= 0)
    throw InputError("keypoints observation: frame " + std::to_string(frame.frame_index) + " has no image size");
}

}  // namespace

int keypointFrameFeatureDim(const ObservationSpec& spec) { return spec.max_people * kKeypointFeaturesPerPerson; }
int keypointFeatureDim(const ObservationSpec& spec) { return spec.history * keypointFrameFeatureDim(spec); }

std::vector<const Person*> keypointSlotPeople(const PeopleFrame& frame, const ObservationSpec& spec) {
  requireImageSize(frame);
  const Slots s = slotPeople(frame, spec, EquirectGeometry(frame.image_width, frame.image_height));
  std::vector<const Person*> out;
  for (const Slots::Slot& slot : s.slots) out.push_back(slot.person);
  return out;
}

std::vector<float> keypointFrameFeatures(const PeopleFrame& frame, const ObservationSpec& spec) {
  requireImageSize(frame);
  const EquirectGeometry g(frame.image_width, frame.image_height);
  const double rad_per_px_x = 2.0 * M_PI / frame.image_width;
  const double rad_per_px_y = M_PI / frame.image_height;
  const Slots s = slotPeople(frame, spec, g);

  std::vector<float> out(static_cast<std::size_t>(keypointFrameFeatureDim(spec)), 0.f);
  for (std::size_t slot = 0; slot < s.slots.size(); ++slot) {
    if (!s.slots[slot].person) continue;
    const Person& p = *s.slots[slot].person;
    const Centre& c = s.slots[slot].centre;
    float* f = out.data() + slot * kKeypointFeaturesPerPerson;
    const double rel = g.wrappedDx(s.reference_x, c.x) * rad_per_px_x;
    f[0] = 1.f;
    f[1] = static_cast<float>(std::sin(rel));
    f[2] = static_cast<float>(std::cos(rel));
    f[3] = static_cast<float>((0.5 - (c.y + 0.5) / frame.image_height) * 2.0);
    for (int j = 0; j < 25; ++j) {
      const Keypoint& k = p.keypoints[static_cast<std::size_t>(j)];
      if (!usable(k, spec.min_confidence)) continue;
      float* kf = f + 4 + 3 * j;
      kf[0] = static_cast<float>(g.wrappedDx(c.x, k.x) * rad_per_px_x / kOffsetUnitRad);
      kf[1] = static_cast<float>(-(k.y - c.y) * rad_per_px_y / kOffsetUnitRad);
      kf[2] = static_cast<float>(std::min(1.0, k.confidence));
    }
  }
  return out;
}

}  // namespace diffusion_facilitator
