#pragma once
/// @file skeleton.hpp
/// Skeleton profiles: a tracker's joint layout and which joints play the model's roles.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace kinfilter {

/// One flag per joint of a frame, 1 set and 0 not: bytes rather than std::vector<bool>'s bits,
/// which every stage of a frame reads and writes joint by joint.
using JointMask = std::vector<std::uint8_t>;

/// The four two-bone chains of the model, in this order everywhere (bones, angles, flags).
enum class Limb : int { arm_left = 0, arm_right = 1, leg_left = 2, leg_right = 3 };
constexpr int kLimbCount = 4;
/// Every limb, in index order: the arrays kept by limb (SkeletonProfile::limbs, limb_names(),
/// a pose's angles) hold them in this order.
inline constexpr std::array<Limb, kLimbCount> kLimbs{Limb::arm_left, Limb::arm_right, Limb::leg_left,
                                                     Limb::leg_right};
/// The arms and the legs, left first.
inline constexpr std::array<Limb, 2> kArms{Limb::arm_left, Limb::arm_right};
inline constexpr std::array<Limb, 2> kLegs{Limb::leg_left, Limb::leg_right};
/// A limb's place in the arrays kept by limb.
constexpr int index_of(Limb limb) { return static_cast<int>(limb); }
/// Two bones per limb: bone index = 2 * limb + 0 (upper arm / thigh) or + 1 (forearm / shank).
constexpr int kBoneCount = 2 * kLimbCount;

/// Names of the limbs ("arm_left", ...), indexed by Limb.
const std::array<std::string, kLimbCount>& limb_names();
/// Names of the modelled bones ("upper_arm_left", "forearm_left", ...), indexed by bone.
const std::array<std::string, kBoneCount>& bone_names();

constexpr bool is_arm(Limb limb) { return limb == Limb::arm_left || limb == Limb::arm_right; }
constexpr bool is_left(Limb limb) { return limb == Limb::arm_left || limb == Limb::leg_left; }
/// The same limb on the other side.
constexpr Limb opposite(Limb limb) { return static_cast<Limb>(index_of(limb) ^ 1); }

/// The joints of one chain: root (shoulder / hip), middle (elbow / knee), end effector
/// (wrist or hand / ankle). Indices into the profile's joints.
struct LimbJoints {
  int root = -1;
  int middle = -1;
  int end = -1;
};

/// A joint with no role of its own that moves rigidly with a segment of a chain (hand tips,
/// thumbs, feet): its offset from `anchor` turns with the segment `base` -> `anchor`.
struct FollowerJoint {
  int joint = -1;
  int base = -1;
  int anchor = -1;
};

/// How the model reads one tracker's skeleton.
struct SkeletonProfile {
  std::string name;
  std::vector<std::string> joint_names;
  /// Torso root O of the paper (Sec. 3): positions are taken relative to it.
  int pelvis = -1;
  /// Top of the spine; pelvis -> neck is the torso's up axis.
  int neck = -1;
  int head = -1;
  /// Indexed by Limb (see limb()).
  std::array<LimbJoints, kLimbCount> limbs{};
  std::vector<FollowerJoint> followers;
  /// Every bone of the tracker's skeleton as (parent, child) joint indices, the modelled ones
  /// and the others (spine, clavicles, hands, feet, face): a tree over all the joints, rooted
  /// at `pelvis`, for drawing the skeleton and measuring its segments.
  std::vector<std::array<int, 2>> bones;
  /// The tracker's native confidence levels (index = level) mapped to [0, 1].
  std::vector<double> confidence_levels;

  int joint_count() const { return static_cast<int>(joint_names.size()); }
  /// The joints of one chain.
  const LimbJoints& limb(Limb which) const { return limbs[index_of(which)]; }
  /// Index of a joint by name; throws std::out_of_range naming the joint and the profile.
  int joint_index(const std::string& joint_name) const;
  /// The joints at the two ends of each modelled bone, by bone index (bone_names()): a limb's
  /// root and middle joint, then its middle and end joint.
  std::array<std::array<int, 2>, kBoneCount> modelled_bones() const;
};

/// The profile of a shipped tracker layout; throws std::invalid_argument listing the known names.
const SkeletonProfile& profile(const std::string& name);
/// Names of the shipped profiles.
std::vector<std::string> profile_names();

}  // namespace kinfilter
