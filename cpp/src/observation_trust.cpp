#include "kinfilter/observation_trust.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace kinfilter {
namespace {

Vec3 row(const PositionsMatrix& p, int j) { return p.row(j).transpose(); }

double cauchy(double departure, double scale) {
  const double r = departure / scale;
  return 1.0 / (1.0 + r * r);
}

// The axes both trunk tests stand on: the hips' right, the trunk's up, forward (columns);
// nullopt when the hips give no lateral axis.
std::optional<Eigen::Matrix3d> hips_axes(const SkeletonProfile& profile, const PositionsMatrix& p) {
  const TrunkAxes trunk = trunk_axes(profile, p);
  if (!trunk.hips_apart) return std::nullopt;
  Eigen::Matrix3d axes;
  axes.col(0) = trunk.hips_right;
  axes.col(1) = trunk.up;
  axes.col(2) = trunk.up.cross(trunk.hips_right);
  return axes;
}

bool trunk_tracked(const SkeletonProfile& profile, const JointMask& tracked) {
  for (const int j : {profile.neck, profile.pelvis, profile.limb(Limb::leg_left).root,
                      profile.limb(Limb::leg_right).root}) {
    if (!tracked[j]) return false;
  }
  return true;
}

}  // namespace

std::vector<int> head_joints(const SkeletonProfile& profile) {
  const int joints = profile.joint_count();
  std::vector<int> parent(joints, -1);
  for (const auto& bone : profile.bones) parent[bone[1]] = bone[0];
  // The ancestors of j up to the root, at most one per joint (the bones form a tree).
  const auto reaches = [&](int j, int target, int stop) {
    for (int a = j, steps = 0; a >= 0 && steps <= joints; a = parent[a], ++steps) {
      if (a == target) return true;
      if (a == stop) return false;
    }
    return false;
  };
  std::vector<int> out;
  for (int j = 0; j < joints; ++j) {
    if (j != profile.neck && reaches(j, profile.head, profile.neck)) out.push_back(j);
  }
  if (reaches(profile.head, profile.neck, -1)) {
    for (int a = parent[profile.head]; a >= 0 && a != profile.neck; a = parent[a]) out.push_back(a);
  }
  return out;
}

double repair_neck(const SkeletonProfile& profile, const TrustConfig& config, const std::vector<int>& head,
                   PositionsMatrix& observed, const JointMask& tracked,
                   const std::array<ClavicleReference, 2>& clavicles, GirdleReference& girdle) {
  const int left = profile.limb(Limb::arm_left).root;
  const int right = profile.limb(Limb::arm_right).root;
  if (!config.enabled || !trunk_tracked(profile, tracked) || !tracked[left] || !tracked[right]) return 1.0;
  std::optional<Eigen::Matrix3d> axes = hips_axes(profile, observed);
  if (!axes) return 1.0;
  const Vec3 neck = row(observed, profile.neck);
  const Vec3 pelvis = row(observed, profile.pelvis);
  const Vec3 l = row(observed, left), r = row(observed, right);
  const double from_pelvis = (0.5 * (l + r) - pelvis).norm();
  const Vec3& left_offset = clavicles[index_of(Limb::arm_left)].offset_m;
  const Vec3& right_offset = clavicles[index_of(Limb::arm_right)].offset_m;
  const bool learned = clavicles[0].weight > 0.0 && clavicles[1].weight > 0.0;
  const double width = learned ? cauchy(std::abs((l - r).norm() - (left_offset - right_offset).norm()),
                                        config.neck_scale_m)
                               : 1.0;
  double w = 1.0;
  if (learned && girdle.weight > 0.0) {
    // A right neck leaves at least one shoulder at its learned distance.
    const double near = std::min(std::abs((l - neck).norm() - left_offset.norm()),
                                 std::abs((r - neck).norm() - right_offset.norm()));
    const double agree =
        width * cauchy(std::abs(from_pelvis - girdle.shoulders_from_pelvis_m), config.neck_scale_m);
    w = 1.0 - (1.0 - cauchy(near, config.neck_scale_m)) * agree;
  }
  if (w < 1.0) {
    // The neck the shoulders put there: each shoulder less its learned offset, in a frame whose
    // up axis the neck itself sets, so a few fixed-point steps (each moves the axis less), each
    // with the neck of the step before in its place.
    Vec3 place = neck;
    for (int step = 0; step < 3 && axes; ++step) {
      place = 0.5 * ((l - *axes * left_offset) + (r - *axes * right_offset));
      observed.row(profile.neck) = place.transpose();
      axes = hips_axes(profile, observed);
    }
    const Vec3 shift = (1.0 - w) * (place - neck);
    observed.row(profile.neck) = (neck + shift).transpose();
    for (const int j : head) {
      if (tracked[j]) observed.row(j) += shift.transpose();
    }
  }
  if (girdle.weight < config.clavicle_learn_frames) {
    girdle.weight += width;
    if (girdle.weight > 0.0) {
      girdle.shoulders_from_pelvis_m += (width / girdle.weight) * (from_pelvis - girdle.shoulders_from_pelvis_m);
    }
  }
  return w;
}

std::array<double, 2> repair_shoulders(const SkeletonProfile& profile, const TrustConfig& config,
                                       PositionsMatrix& observed, const JointMask& tracked,
                                       std::array<ClavicleReference, 2>& references) {
  std::array<double, 2> trust{1.0, 1.0};
  if (!config.enabled || !trunk_tracked(profile, tracked)) return trust;
  // The trunk's axes from the hips, not the shoulders under test.
  const std::optional<Eigen::Matrix3d> hips = hips_axes(profile, observed);
  if (!hips) return trust;
  const Eigen::Matrix3d& axes = *hips;
  const Vec3 neck = row(observed, profile.neck);
  for (const Limb arm : kArms) {
    const int shoulder = profile.limb(arm).root;
    if (!tracked[shoulder]) continue;
    const Vec3 local = axes.transpose() * (row(observed, shoulder) - neck);
    ClavicleReference& reference = references[index_of(arm)];
    double w = 1.0;
    if (reference.weight > 0.0) {
      w = cauchy(std::abs(local.norm() - reference.offset_m.norm()), config.clavicle_length_scale_m);
      observed.row(shoulder) = (neck + axes * (w * local + (1.0 - w) * reference.offset_m)).transpose();
    }
    trust[index_of(arm)] = w;
    if (reference.weight < config.clavicle_learn_frames) {
      reference.weight += w;
      reference.offset_m += (w / reference.weight) * (local - reference.offset_m);
    }
  }
  return trust;
}

std::vector<int> side_swap(const SkeletonProfile& profile, Limb left_limb, Limb right_limb) {
  std::vector<int> permutation(profile.joint_count());
  for (int j = 0; j < profile.joint_count(); ++j) permutation[j] = j;
  const LimbJoints& a = profile.limb(left_limb);
  const LimbJoints& b = profile.limb(right_limb);
  const auto exchange = [&](int x, int y) {
    permutation[x] = y;
    permutation[y] = x;
  };
  exchange(a.middle, b.middle);
  exchange(a.end, b.end);
  // Followers pair up in the order the profile lists them on each side (hand, hand tip, thumb).
  std::vector<int> left, right;
  for (const FollowerJoint& f : profile.followers) {
    if (f.base == a.middle && f.anchor == a.end) left.push_back(f.joint);
    if (f.base == b.middle && f.anchor == b.end) right.push_back(f.joint);
  }
  for (std::size_t i = 0; i < std::min(left.size(), right.size()); ++i) exchange(left[i], right[i]);
  return permutation;
}

bool sides_swapped(const SkeletonProfile& profile, Limb left_limb, Limb right_limb,
                   const PositionsMatrix& observed, const JointMask& usable,
                   const PositionsMatrix& previous, double margin_m) {
  const LimbJoints& a = profile.limb(left_limb);
  const LimbJoints& b = profile.limb(right_limb);
  for (const int j : {a.middle, a.end, b.middle, b.end}) {
    if (!usable[j]) return false;
  }
  const auto gap = [&](int seen, int before) { return (row(observed, seen) - row(previous, before)).norm(); };
  const double kept = gap(a.middle, a.middle) + gap(a.end, a.end) + gap(b.middle, b.middle) + gap(b.end, b.end);
  const double exchanged = gap(a.middle, b.middle) + gap(a.end, b.end) + gap(b.middle, a.middle) + gap(b.end, a.end);
  return exchanged + margin_m < kept;
}

void repair_side_swaps(const SkeletonProfile& profile, const MirrorGroups& mirror, const TrustConfig& config,
                       const PositionsMatrix& previous, PositionsMatrix& observed,
                       Eigen::VectorXd& confidence, JointMask& usable, JointMask& swapped) {
  swapped.assign(profile.joint_count(), 0);
  const auto exchange = [&](const std::vector<int>& swap) {
    const PositionsMatrix seen = observed;
    const Eigen::VectorXd seen_confidence = confidence;
    const JointMask seen_usable = usable;
    for (int j = 0; j < profile.joint_count(); ++j) {
      if (swap[j] == j) continue;
      observed.row(j) = seen.row(swap[j]);
      confidence[j] = seen_confidence[swap[j]];
      usable[j] = seen_usable[swap[j]];
      swapped[j] = true;
    }
  };
  // The whole body (or the legs with their hips) first: the limb pairs' test below then reads
  // the labels as repaired.
  const Flipped flip = flipped(profile, mirror, config.flip_margin_share, previous, observed, usable);
  if (flip.body) exchange(mirror.body);
  if (flip.face) exchange(mirror.face);
  if (flip.legs) exchange(mirror.legs);
  // Each left limb with its right: the arms, then the legs.
  for (const Limb left : {Limb::arm_left, Limb::leg_left}) {
    const Limb right = opposite(left);
    if (!sides_swapped(profile, left, right, observed, usable, previous, config.swap_margin_m)) continue;
    exchange(side_swap(profile, left, right));
  }
}

void observation_trust(const SkeletonProfile& profile, const BodyModel& model, const TrustConfig& config,
                       const PositionsMatrix& observed, const JointMask& usable, const SideAxes* side_axes,
                       const std::vector<std::optional<Vec3>>& previous_from_root, const Vec3& root,
                       double dt_s, std::vector<double>& trust) {
  trust.assign(profile.joint_count(), 1.0);
  if (!config.enabled) return;
  for (const Limb limb : kLimbs) {
    const int l = index_of(limb);
    const LimbJoints& j = profile.limb(limb);
    if (!(usable[j.root] && usable[j.middle] && usable[j.end])) continue;
    const Vec3 chain_root = row(observed, j.root);
    const Vec3 middle = row(observed, j.middle);
    const Vec3 end = row(observed, j.end);
    // The tracker's bones against the performer's: the root belongs to the trunk, so a wrong
    // length is laid on the joints further out.
    const double proximal = cauchy(std::abs((middle - chain_root).norm() - model.bone_lengths_m[2 * l]),
                                   config.length_scale_m);
    const double distal = cauchy(std::abs((end - middle).norm() - model.bone_lengths_m[2 * l + 1]),
                                 config.length_scale_m);
    trust[j.middle] *= proximal * distal;
    trust[j.end] *= distal;
    // A chain no human joint can take (an elbow bent past its flexion, an arm raised through the
    // trunk) was not observed as it is.
    if (side_axes && !within_limits(model.limits(limb), limb_angles(side_axes[l], is_arm(limb), chain_root, middle, end))) {
      trust[j.middle] *= config.outside_limits_weight;
      trust[j.end] *= config.outside_limits_weight;
    }
  }
  // Speed relative to the torso root: a jump between two observations faster than a limb moves.
  // (Against the model's pose instead, a stand-in that drifted would keep the joint distrusted.)
  if (!previous_from_root.empty() && dt_s > 0.0) {
    for (const LimbJoints& chain : profile.limbs) {
      for (const int j : {chain.middle, chain.end}) {
        if (!usable[j] || !previous_from_root[j]) continue;
        const double speed = ((row(observed, j) - root) - *previous_from_root[j]).norm() / dt_s;
        if (speed > config.max_speed_m_s) {
          const double r = config.max_speed_m_s / speed;
          trust[j] *= r * r;
        }
      }
    }
  }
}

}  // namespace kinfilter
