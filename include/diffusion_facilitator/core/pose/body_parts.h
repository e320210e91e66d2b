// The BODY_25 joints grouped into the parts of the body that move as one: what the closed loop's rest
// deadband holds together (rest_deadband.h) and what the training's motion oversampling can rank by
// (motion_oversampling.h, the head's turns).
#pragma once

namespace diffusion_facilitator {

enum class BodyPart { kHead, kTrunk, kRightArm, kLeftArm, kLowerBody };  // kLowerBody last

// The part of a BODY_25 joint: nose, eyes and ears the head; neck, shoulders and mid-hip the trunk; elbow and
// wrist an arm; the rest the lower body. Throws InputError outside 0..24.
BodyPart bodyPartOf(int body25_joint);

}  // namespace diffusion_facilitator
