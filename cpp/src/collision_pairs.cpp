// The pair policy: which segment pairs are checked, from the config's groups (the model's), and
// which of them a pose drops because no pose of its limbs could free them (the scene's).
#include "collision_internal.hpp"

namespace kinfilter {

void SelfCollision::Impl::choose_pairs(const CollisionConfig& config) {
  // Adjacent segments share a joint and are never checked; the groups are the config's.
  const auto group = [&](int a, int b, bool on) { checked[a][b] = checked[b][a] = on; };
  for (const Limb arm : kArms) {
    const int* a = segments_of(arm);
    for (int k = 0; k < 3; ++k) {
      group(a[k], kHead, config.arm_head);
      group(a[k], kPelvis, config.arm_torso);
      if (k > 0) group(a[k], kTorso, config.arm_torso);  // the upper arm joins it
      for (int j = 0; j < 3; ++j) group(a[k], segments_of(opposite(arm))[j], config.arm_arm);
      for (const Limb leg : kLegs) {
        for (int j = 0; j < 2; ++j) group(a[k], segments_of(leg)[j], config.arm_leg);
      }
    }
  }
  for (int j = 0; j < 2; ++j) {
    for (int i = 0; i < 2; ++i) {
      group(segments_of(Limb::leg_left)[j], segments_of(Limb::leg_right)[i], config.leg_leg);
    }
  }
  // Legs against the trunk: the shanks against torso, pelvis and head, the thighs against the
  // head. A thigh leaves its hip inside the pelvis and the torso's base, so those pairs are
  // adjacent in effect and stay unchecked.
  for (const Limb leg : kLegs) {
    const int thigh = segments_of(leg)[0], shank = segments_of(leg)[1];
    group(shank, kTorso, config.leg_trunk);
    group(shank, kPelvis, config.leg_trunk);
    group(shank, kHead, config.leg_trunk);
    group(thigh, kHead, config.leg_trunk);
  }
  // Whether any segment of a limb is checked against a segment.
  std::array<std::array<bool, kSegmentCount>, kLimbCount> limb_checked{};
  for (int l = 0; l < kLimbCount; ++l) {
    for (int t = 0; t < kSegmentCount; ++t) {
      for (const int seg : kLimbSegments[l]) {
        if (seg >= 0 && checked[seg][t]) limb_checked[l][t] = true;
      }
    }
  }
  for (const Limb limb : kLimbs) {
    const int l = index_of(limb);
    limb_targets[l] = 0;
    for (int t = 0; t < kSegmentCount; ++t) {
      if (limb_of(t) != limb && limb_checked[l][t]) limb_targets[l] |= 1u << t;
    }
    for (const Limb other : kLimbs) {
      const int o = index_of(other);
      if (other != limb && limb_checked[l][kLimbSegments[o][0]]) limb_targets[l] |= 1u << (kSegmentCount + o);
    }
  }
}

bool SelfCollision::checks(Segment a, Segment b) const {
  return impl_->checked[static_cast<int>(a)][static_cast<int>(b)];
}

void CollisionScene::Impl::drop_pairs_no_pose_frees(const PositionsMatrix& positions) {
  const SelfCollision::Impl& m = *model;
  // Two limbs whose roots lie closer than their proximal radii (hips the tracker puts together)
  // make their proximal segments collide in every pose; that pair is left to the tracker.
  for (int a = 0; a < kLimbCount; ++a) {
    for (int b = a + 1; b < kLimbCount; ++b) {
      const int pa = kLimbSegments[a][0], pb = kLimbSegments[b][0];
      const double gap = (positions.row(m.profile.limbs[a].root) - positions.row(m.profile.limbs[b].root)).norm();
      if (gap < m.radius[pa] + m.radius[pb]) checked[pa][pb] = checked[pb][pa] = false;
    }
  }
  // Likewise a root the tracker put inside the head or pelvis (a shoulder squashed against the
  // head by a lying pose): no pose of the limb frees its proximal segment from that body.
  for (int l = 0; l < kLimbCount; ++l) {
    const int proximal = kLimbSegments[l][0];
    for (const int body : {kHead, kTorso, kPelvis}) {
      if (checked[proximal][body] && overlap(*root_balls[l], *segments[body]) &&
          intersect(*root_balls[l], *segments[body])) {
        checked[proximal][body] = checked[body][proximal] = false;
      }
    }
  }
}

}  // namespace kinfilter
