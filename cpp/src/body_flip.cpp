// The whole-body flip: a tracker that takes the performer's front for their back (Azure Kinect's
// body tracker with glasses on or leaning back, OpenPose) reports every left joint as the right
// one for a stretch of frames. Told from a real turn by the previous pose (observation_trust.hpp:
// mirror_groups, repair_side_swaps).
#include <cctype>
#include <cmath>
#include <string>

#include "kinfilter/observation_trust.hpp"

namespace kinfilter {
namespace {

Vec3 row(const PositionsMatrix& p, int j) { return p.row(j).transpose(); }

// The joint named as `name` with its side exchanged ("ShoulderLeft", "CLAVICLE_LEFT",
// "left_ear"), or -1: the profiles spell the side in the joint's name, in one of three cases.
int namesake(const SkeletonProfile& profile, const std::string& name) {
  static const char* const sides[][2] = {{"Left", "Right"}, {"LEFT", "RIGHT"}, {"left", "right"}};
  for (const auto& side : sides) {
    for (int s = 0; s < 2; ++s) {
      const std::string::size_type at = name.find(side[s]);
      if (at == std::string::npos) continue;
      std::string other = name;
      other.replace(at, std::string(side[s]).size(), side[1 - s]);
      for (int j = 0; j < profile.joint_count(); ++j) {
        if (profile.joint_names[j] == other) return j;
      }
    }
  }
  return -1;
}

// Both joints of each pair the permutation exchanges observed, and seen in the previous pose.
bool comparable(const std::vector<int>& mirror, int j, const PositionsMatrix& previous, const JointMask& usable) {
  const int m = mirror[j];
  return m != j && usable[j] && usable[m] && previous.row(j).allFinite() && previous.row(m).allFinite();
}

}  // namespace

MirrorGroups mirror_groups(const SkeletonProfile& profile) {
  const int joints = profile.joint_count();
  MirrorGroups groups;
  for (std::vector<int>* p : {&groups.body, &groups.legs, &groups.face}) {
    p->resize(joints);
    for (int j = 0; j < joints; ++j) (*p)[j] = j;
  }
  std::vector<int> parent(joints, -1);
  for (const auto& bone : profile.bones) parent[bone[1]] = bone[0];
  const int hips[2] = {profile.limb(Limb::leg_left).root, profile.limb(Limb::leg_right).root};
  const auto below_hip = [&](int j) {
    for (int a = j, steps = 0; a >= 0 && steps <= joints; a = parent[a], ++steps) {
      if (a == hips[0] || a == hips[1]) return true;
    }
    return false;
  };
  JointMask face(joints, 0);
  for (const int j : head_joints(profile)) face[j] = 1;
  for (int j = 0; j < joints; ++j) {
    const int m = namesake(profile, profile.joint_names[j]);
    if (m < 0) continue;
    (face[j] ? groups.face : groups.body)[j] = m;
    if (below_hip(j)) groups.legs[j] = m;
  }
  return groups;
}

MirrorFit mirror_fit(const std::vector<int>& mirror, const PositionsMatrix& observed, const JointMask& usable,
                     const PositionsMatrix& previous) {
  MirrorFit fit;
  for (int j = 0; j < static_cast<int>(mirror.size()); ++j) {
    if (!comparable(mirror, j, previous, usable)) continue;
    const Vec3 seen = row(observed, j);
    fit.kept_m += (seen - row(previous, j)).norm();
    fit.exchanged_m += (seen - row(previous, mirror[j])).norm();
    fit.spread_m += (row(previous, j) - row(previous, mirror[j])).norm();
  }
  return fit;
}

bool mirrored(const MirrorFit& fit, double margin_share) {
  // With the labels right and the body still, the labels as they are fit the previous pose
  // exactly (kept 0) and the mirrored ones are off by the body's own left-right spread (every
  // joint's distance to its namesake, summed: the body's size across, some 4-6 m summed over an
  // adult's pairs); a flip of a still body gives the reverse, so kept - exchanged runs from
  // -spread to +spread. A real turn moves it continuously: a pair at +-r from the turning axis,
  // turned by theta since the previous frame, has kept 4 r sin(theta / 2) and exchanged
  // 4 r cos(theta / 2) of a spread 4 r, so half the spread (the default share) is passed only
  // past theta = 131 degrees between two frames (3900 degrees/s at 30 fps; a dancer's spin is
  // some 720): a person turning keeps their labels, and a flip still shows through the motion
  // of half the spread summed over the joints between two frames.
  return fit.spread_m > 0.0 && fit.kept_m - fit.exchanged_m > margin_share * fit.spread_m;
}

Flipped flipped(const SkeletonProfile& profile, const MirrorGroups& groups, double margin_share,
                const PositionsMatrix& previous, const PositionsMatrix& observed, const JointMask& usable) {
  Flipped out;
  const bool body = mirrored(mirror_fit(groups.body, observed, usable, previous), margin_share);
  const bool legs = !body && mirrored(mirror_fit(groups.legs, observed, usable, previous), margin_share);
  if (!body && !legs) return out;
  // The trunk's axes say it too: a flip reverses the hips' right (and, for the whole body, the
  // chest's), so forward = up x right turns round in one frame, which no body does (a turn
  // past 90 degrees between two frames); the test of the sums alone would let the arms, swapped
  // far apart, carry a trunk that stayed.
  const TrunkAxes seen = trunk_axes(profile, observed);
  const TrunkAxes before = trunk_axes(profile, previous);
  if (!(seen.hips_right.dot(before.hips_right) < 0.0)) return out;
  if (body && !(seen.chest_right.dot(before.chest_right) < 0.0)) return out;
  out.body = body;
  out.legs = legs;
  // The face goes with the body where its own pairs fit the previous pose better mirrored (a
  // tracker that keeps the face's labels keeps them).
  if (body) {
    const MirrorFit face = mirror_fit(groups.face, observed, usable, previous);
    out.face = face.exchanged_m < face.kept_m;
  }
  return out;
}

}  // namespace kinfilter
