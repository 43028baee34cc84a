// The default shapes' sizes from the body's proportions: the standing height from the bone
// lengths, and each radius, half width and capsule length from it (SegmentShapeRatios).
#include "collision_internal.hpp"

namespace kinfilter {

void SelfCollision::Impl::size_shapes(const std::array<double, kBoneCount>& lengths) {
  using R = SegmentShapeRatios;
  using C = ContiniRatios;
  bone_lengths_m = lengths;
  // Contini's ratios invert: H = (sum of the eight modelled bones) / (sum of their ratios).
  double sum = 0.0, ratios = 0.0;
  for (int b = 0; b < kBoneCount; ++b) {
    sum += lengths[b];
    ratios += C::of_bone(b);
  }
  height_m = sum / ratios;
  const double h = height_m;
  const double s = radius_scale;
  radius[kHead] = s * R::head_radius * h;
  radius[kTorso] = radius[kPelvis] = s * R::trunk_half_depth * h;
  trunk_half_width = s * 0.5 * C::hip_width * h;
  pelvis_half_height = R::pelvis_half_height * h;
  for (const Limb limb : kLimbs) {
    const int l = index_of(limb);
    const int* seg = kLimbSegments[l];
    const bool arm = is_arm(limb);
    radius[seg[0]] = s * (arm ? R::upper_arm_radius : R::thigh_radius) * h;
    radius[seg[1]] = s * (arm ? R::forearm_radius : R::shank_radius) * h;
    length[seg[0]] = lengths[2 * l];
    length[seg[1]] = lengths[2 * l + 1];
    if (arm) {
      radius[seg[2]] = s * R::hand_radius * h;
      length[seg[2]] = R::hand_capsule_fraction * C::hand * h;
    }
  }
}

const std::array<double, kBoneCount>& SelfCollision::bone_lengths_m() const { return impl_->bone_lengths_m; }
double SelfCollision::height_m() const { return impl_->height_m; }
double SelfCollision::radius_m(Segment segment) const { return impl_->radius[static_cast<int>(segment)]; }

}  // namespace kinfilter
