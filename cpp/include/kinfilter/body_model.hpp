#pragma once
/// @file body_model.hpp
/// The performer's model: bone lengths and joint-angle limits (Sec. 3, "Kinematics constraints"),
/// and the trunk's references the neck and clavicle tests learn.

#include <Eigen/Core>
#include <array>
#include <utility>
#include <vector>

#include "kinfilter/skeleton.hpp"

namespace kinfilter {

/// Segment lengths as fractions of the standing height H (Drillis & Contini 1966, as quoted by
/// the paper's ref. [19] and Winter, "Biomechanics and Motor Control of Human Movement", Fig. 4.1).
struct ContiniRatios {
  static constexpr double upper_arm = 0.186;
  static constexpr double forearm = 0.146;
  static constexpr double hand = 0.108;
  static constexpr double shoulder_width = 0.259;
  static constexpr double hip_width = 0.191;
  static constexpr double thigh = 0.245;
  static constexpr double shank = 0.246;
  static constexpr double eye_height = 0.936;

  /// The ratio of modelled bone `bone` (bone_names() order: upper arm or thigh, then forearm or
  /// shank, limb after limb).
  static constexpr double of_bone(int bone) {
    const bool proximal = bone % 2 == 0;
    if (is_arm(kLimbs[bone / 2])) return proximal ? upper_arm : forearm;
    return proximal ? thigh : shank;
  }
};

/// Standing heights the model accepts, metres (BodyModel::from_height; the learner clips its
/// estimates to them).
constexpr double kMinHeight_m = 0.5;
constexpr double kMaxHeight_m = 2.8;

/// Limits of one two-bone chain, in the torso frame of its side (see limb_ik.hpp for the angles).
///
/// The root joint (shoulder, hip) is a ball joint described by the plane of elevation and the
/// elevation (ISB recommendation, Wu et al., J. Biomech. 2005): elevation 0 is the limb hanging
/// along the trunk; plane 0 is abduction (lateral), +pi/2 flexion (forward), -pi/2 extension
/// (backward), +-pi adduction (across the midline). The allowed elevation depends on the plane,
/// through the nodes of `max_elevation_rad`, interpolated linearly and periodically in the plane.
struct LimbLimits {
  /// (plane of elevation, largest allowed elevation) nodes, planes strictly increasing in (-pi, pi].
  const std::vector<std::pair<double, double>>& max_elevation_rad() const { return max_elevation_rad_; }
  /// Sets the nodes of max_elevation_rad(), and the meridians elevation_allowed() reads off them.
  void set_max_elevation_rad(std::vector<std::pair<double, double>> nodes);
  /// Axial rotation of the proximal bone, internal positive.
  double max_internal_rotation_rad = 0.0;
  double max_external_rotation_rad = 0.0;
  /// Rotation is undefined for a straight limb, and the swing reference has a pole overhead: the
  /// rotation limits widen linearly to a half turn as the flexion falls from
  /// `rotation_min_flexion_rad + rotation_taper_rad` to `rotation_min_flexion_rad`, and as the
  /// elevation rises from `rotation_max_elevation_rad - rotation_taper_rad` to
  /// `rotation_max_elevation_rad`, so that no edge is left for the swivel search to slip through.
  double rotation_min_flexion_rad = 0.0;
  double rotation_max_elevation_rad = 0.0;
  double rotation_taper_rad = 0.0;
  /// Flexion of the middle joint (elbow, knee): 0 is fully stretched.
  double max_flexion_rad = 0.0;
  /// Added to the published maxima of elevation and rotation (not of flexion, whose published
  /// maximum is already the end of the range): tracker joints are not anatomical centres, and
  /// published ranges are population means.
  double margin_rad = 0.0;

  /// Largest allowed elevation in this plane of elevation, margin included.
  double max_elevation_at(double plane_rad) const;
  /// True when a direction of the proximal bone is allowed: its elevation is at most
  /// `max_elevation_at` its plane, or it lies within the margin (an angle on the sphere) of a
  /// node's whole meridian, from hanging to overhead, where a node allows elevation pi.
  bool elevation_allowed(double plane_rad, double elevation_rad) const;
  /// The same test, given also the direction's components along the side frame's out and
  /// forward axes (a unit direction's, whose norm is the sine of its elevation): no trigonometry,
  /// for the IK's swivel search, which asks it of every candidate.
  bool elevation_allowed(double plane_rad, double elevation_rad, double out, double forward) const;
  /// Largest allowed internal (or external) rotation at this elevation and flexion, margin and
  /// widening included; pi where the rotation is free.
  double max_rotation_at(double elevation_rad, double flexion_rad, bool internal) const;
  /// Throws std::invalid_argument naming the field.
  void validate(const char* name) const;

 private:
  // elevation_allowed's test of the meridians allowed whole, for a direction whose components
  // along the out and forward axes are `out` and `forward`.
  bool near_whole_meridian(double out, double forward) const;

  std::vector<std::pair<double, double>> max_elevation_rad_;
  /// The planes of the nodes that allow elevation pi, whose whole meridian (hanging to overhead)
  /// is allowed, as (cos, sin): derived from the nodes once, since elevation_allowed() reads them
  /// on every direction it refuses by elevation.
  std::vector<std::pair<double, double>> whole_meridians_;
};

/// Where a shoulder sits relative to the trunk, learned from the observations as Eq. (3) learns
/// a bone: the mean of its offset from the neck, in the trunk frame (the hips' right, the
/// trunk's up, forward), over the first `TrustConfig::clavicle_learn_frames` frames, each
/// weighted by the trust the clavicle test gave it; then frozen.
struct ClavicleReference {
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();
  double weight = 0.0;  ///< the trust of the frames averaged so far; 0 before the first
};

/// What the neck test learns besides the clavicles: the distance from the pelvis to the
/// shoulders' midpoint, the mean over the first `TrustConfig::clavicle_learn_frames` frames, each
/// weighted by how well the shoulders' width fits the clavicles' (1 before those are learned);
/// then frozen.
struct GirdleReference {
  double shoulders_from_pelvis_m = 0.0;
  double weight = 0.0;  ///< the weight of the frames averaged so far; 0 before the first
};

/// The trunk's references, a performer's as its bone lengths are: a stream learns them (the
/// clavicle and neck tests, observation_trust.hpp), and a performer file keeps them.
struct TrunkReferences {
  /// By arm: left, then right (index_of(Limb::arm_left), index_of(Limb::arm_right)).
  std::array<ClavicleReference, 2> clavicles;
  GirdleReference girdle;

  /// Throws std::invalid_argument naming the field ("trunk_references.girdle.weight = ...")
  /// unless every value is finite, every weight >= 0, and each learned place (weight > 0) lies
  /// within kMaxTrunkReference_m of its origin.
  void validate() const;
};

/// The farthest a learned shoulder may sit from the neck, or the shoulders from the pelvis,
/// metres: twice a tall adult's (a place beyond it was not learned from a body).
constexpr double kMaxTrunkReference_m = 1.0;

/// The model the filter enforces: bone lengths (metres) and the limits of each chain, and the
/// trunk's references each stream starts from (unlearned unless a performer file gave them).
struct BodyModel {
  /// Indexed by bone (see bone_names()).
  std::array<double, kBoneCount> bone_lengths_m{};
  LimbLimits arm_limits;
  LimbLimits leg_limits;
  TrunkReferences trunk_references;

  /// The range validate() accepts for every bone length, metres.
  static constexpr double min_bone_length_m = 0.02;
  static constexpr double max_bone_length_m = 1.5;

  /// Contini's lengths for a standing height, and the default limits.
  static BodyModel from_height(double height_m);
  /// Default limits with the given lengths.
  static BodyModel from_lengths(const std::array<double, kBoneCount>& bone_lengths_m);

  /// Limits of a limb: arm_limits or leg_limits. Throws std::out_of_range for a value that
  /// names no limb (an index outside [0, kLimbCount)).
  const LimbLimits& limits(Limb limb) const;
  /// Throws std::invalid_argument naming the field, its value and the allowed range.
  void validate() const;
  /// validate()'s test of the lengths alone, without a model to hold them.
  static void check_bone_lengths(const std::array<double, kBoneCount>& bone_lengths_m);
};

/// Default shoulder/elbow limits (values and sources in body_model.cpp).
LimbLimits default_arm_limits();
/// Default hip/knee limits (values and sources in body_model.cpp).
LimbLimits default_leg_limits();

}  // namespace kinfilter
