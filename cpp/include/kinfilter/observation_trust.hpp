#pragma once
/// @file observation_trust.hpp
/// The model's own confidence in each observed joint, multiplied with the tracker's before the
/// confidence gate of Eq. (1) and in the `fit` weights.
///
/// Trackers call joints "tracked" that no human could hold there (the KERAAL Kinect v2 files
/// report every joint tracked, always). The model knows more: the performer's bone lengths and
/// joint limits, how fast a limb can move, and the previous valid pose, which shows a left/right
/// swap (Kinect v2 and NiTE swap sides when the performer turns).

#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

#include "kinfilter/body_model.hpp"
#include "kinfilter/config_fields.hpp"
#include "kinfilter/limb_ik.hpp"
#include "kinfilter/skeleton.hpp"
#include "kinfilter/spline.hpp"

namespace kinfilter {

/// Settings of the observation test; defaults are here and nowhere else.
struct TrustConfig {
  bool enabled = true;
  /// The default: on KERAAL's Kinect v2 trials the tracker's arm bones depart from their median
  /// by 2-4 cm in well-tracked frames and 5-9 cm where the wrist is over 15 cm off; 8 cm keeps a
  /// weight of 0.8 at 4 cm and falls below the gate's 0.5 past 8 cm.
  double length_scale_m = 0.08;
  double max_speed_m_s = 8.0;
  double outside_limits_weight = 0.5;
  double swap_margin_m = 0.2;
  /// Half the body's left-right spread: a turn passes it only past 131 degrees between two
  /// frames (mirrored() in body_flip.cpp derives it).
  double flip_margin_share = 0.5;
  /// The tracker's shoulder departs from its median distance to the neck by 0.4-1.5 cm in half
  /// of KERAAL's frames and by up to 18 cm where it fails (correlation with the shoulder's error
  /// 0.6-0.9); the clavicle does not stretch, and the scapula moves the shoulder centre by a few
  /// centimetres: the weight halves at 3 cm.
  double clavicle_length_scale_m = 0.03;
  int clavicle_learn_frames = 60;
  /// In KERAAL's well-tracked frames the tracker's shoulder width, its shoulders' midpoint's
  /// distance from the pelvis and its neck's distance from the nearer shoulder depart from
  /// their medians by 0.1-0.7 cm in half of them and by at most 2 cm in 99 % (CTK's width 4 cm,
  /// its raised arms): like the clavicle, a weight of 0.7 at 2 cm, halved at 3 cm.
  double neck_scale_m = 0.03;

  static auto fields() {
    using C = TrustConfig;
    return std::make_tuple(
        config_field("enabled", &C::enabled,
                     "the model's tests of each observation; off, only the tracker's confidence "
                     "counts (Eq. (1) as published)"),
        config_field("length_scale_m", &C::length_scale_m,
                     "an observed bone departing from the model's length by d weighs its distal "
                     "joint (and the elbow or knee) by 1 / (1 + (d / length_scale_m)^2)",
                     Range{0.005, 1.0, "metres"}),
        config_field("max_speed_m_s", &C::max_speed_m_s,
                     "a joint observed moving faster than this relative to the torso root since "
                     "the previous frame is weighted by (max_speed_m_s / speed)^2; a stand-in's "
                     "velocity is capped to it",
                     Range{0.5, 100.0, "m/s"}),
        config_field("outside_limits_weight", &C::outside_limits_weight,
                     "weight of a limb's middle and end joints when the observed chain breaks a "
                     "joint limit (1: no test)",
                     Range{0.0, 1.0}),
        config_field("swap_margin_m", &C::swap_margin_m,
                     "a limb pair whose observed middle and end joints fit the previous pose's "
                     "other side better by more than this sum of distances is swapped back",
                     Range{0.0, 10.0, "metres", true}),
        config_field("flip_margin_share", &C::flip_margin_share,
                     "the whole body (shoulders, hips, limbs), or the legs with their hips, is "
                     "relabelled left <-> right when its observed joints fit the previous pose "
                     "better mirrored, by a sum of distances over this share of that pose's own "
                     "left-right spread (each joint's distance to its namesake, summed; metres), "
                     "and the trunk's right axis reversed with it (1: never, by the triangle "
                     "inequality)",
                     Range{0.0, 1.0, "a share of the spread", true}),
        config_field("clavicle_length_scale_m", &C::clavicle_length_scale_m,
                     "a shoulder whose distance from the neck departs from the learned one by d "
                     "is weighted by w = 1 / (1 + (d / clavicle_length_scale_m)^2) and moved to "
                     "w x the observation + (1 - w) x the learned place",
                     Range{0.005, 1.0, "metres"}),
        config_field("clavicle_learn_frames", &C::clavicle_learn_frames,
                     "observed frames, each counted by its weight, averaged into each shoulder's "
                     "learned place relative to the trunk before it is frozen",
                     Range{1, 100000, "an integer"}),
        config_field("neck_scale_m", &C::neck_scale_m,
                     "the neck is weighted by w = 1 - (1 - c(d_near)) c(d_width) c(d_pelvis), c(d) = "
                     "1 / (1 + (d / neck_scale_m)^2), from the departures of its distance to the "
                     "nearer shoulder, of the shoulders' width and of their midpoint's distance "
                     "from the pelvis; it and the head move by (1 - w) toward the neck's learned "
                     "place between the shoulders",
                     Range{0.005, 1.0, "metres"}));
  }
  /// Throws std::invalid_argument naming the field ("config.trust.length_scale_m = ..."), its
  /// value and the allowed range.
  void validate() const { validate_fields(*this, "config.trust"); }
};

/// The neck test, before the clavicle test judges the shoulders against the neck: the tracker
/// throws its neck and head aside while both shoulders stay (KERAAL ELK's lying performer: 17
/// and 26 cm in one frame). A neck far from both shoulders' learned places is wrong when the
/// shoulders agree with the rest of the trunk, with each other (their width) and with the pelvis
/// (their midpoint's distance from it); when they do not, a shoulder is the likelier culprit and
/// the clavicle test judges it. The weight w (TrustConfig::neck_scale_m) moves the neck to w x
/// the observation + (1 - w) x its place from the two shoulders and their learned offsets (in
/// the hips' frame, as the clavicle test stands), and the head (which the collision scene
/// places) by the same step, with the joints the profile's bones hang from it (the face) or
/// put between it and the neck. Needs the trunk (neck, pelvis, hips) and both shoulders `tracked`,
/// the hips apart and both clavicles learned; returns 1 where untested. Updates `girdle`.
/// `head` is head_joints(profile), which the caller derives once.
double repair_neck(const SkeletonProfile& profile, const TrustConfig& config, const std::vector<int>& head,
                   PositionsMatrix& observed, const JointMask& tracked,
                   const std::array<ClavicleReference, 2>& clavicles, GirdleReference& girdle);

/// The joints that go with the head when repair_neck moves the neck: the head, those the
/// profile's bones hang from it (the face) and those between the neck and the head (Kinect v2's
/// Neck), so the repaired head keeps its own joints with it.
std::vector<int> head_joints(const SkeletonProfile& profile);

/// The clavicle test: the tracker loses a shoulder against the head or the trunk (KERAAL ELK's
/// lying performer, CTK's raised arm) with the rest of the trunk right, and the arm's frames,
/// tests and chain all start from it. For each arm whose shoulder and the trunk (neck, pelvis,
/// both hips) are `tracked`, the hips apart (TrunkAxes::hips_apart: the test's frame stands on
/// them and the trunk's axis, not on the shoulders under test), the shoulder's distance from the
/// neck is compared with the learned one, the shoulder moved toward its learned place by the
/// weight (a robust weight, not a cliff) and the reference updated. `references` and the returned weights are by arm
/// (index_of(Limb::arm_left), then arm_right); a weight is 1 where untested.
std::array<double, 2> repair_shoulders(const SkeletonProfile& profile, const TrustConfig& config,
                                       PositionsMatrix& observed, const JointMask& tracked,
                                       std::array<ClavicleReference, 2>& references);

/// Joint permutation that exchanges the middle and end joints (and their followers) of the two
/// limbs of a pair: `permutation[j]` is the joint whose observation joint j takes.
std::vector<int> side_swap(const SkeletonProfile& profile, Limb left_limb, Limb right_limb);

/// True when the observation fits the previous valid pose better with the pair's sides
/// exchanged, by more than `margin_m` summed over the pair's middle and end joints. Only joints
/// usable in the observation count; false unless all four are.
bool sides_swapped(const SkeletonProfile& profile, Limb left_limb, Limb right_limb,
                   const PositionsMatrix& observed, const JointMask& usable,
                   const PositionsMatrix& previous, double margin_m);

/// The profile's mirror image by label: each joint whose name says left with its namesake that
/// says right (ShoulderLeft and ShoulderRight, CLAVICLE_LEFT, EYE_LEFT, left_ear, ...), in the
/// groups a tracker flips together. Each is a permutation as side_swap's (`permutation[j]` the
/// joint whose observation j takes; j itself where j has no namesake or is not in the group):
/// `body` every pair but the face's (the trunk with its limbs: clavicles, shoulders, hips and
/// all below them), `legs` the pairs from the hips down, `face` the head's (head_joints()).
struct MirrorGroups {
  std::vector<int> body, legs, face;
};
MirrorGroups mirror_groups(const SkeletonProfile& profile);

/// Summed over the pairs of one permutation whose joints are both usable in the observation and
/// finite in `previous`: each observed joint's distance to the same joint of `previous`
/// (`kept_m`), to its namesake there (`exchanged_m`), and the previous joint's to its namesake
/// (`spread_m`: the body's size across, in that pose).
struct MirrorFit {
  double kept_m = 0.0;
  double exchanged_m = 0.0;
  double spread_m = 0.0;
};
MirrorFit mirror_fit(const std::vector<int>& mirror, const PositionsMatrix& observed, const JointMask& usable,
                     const PositionsMatrix& previous);

/// True when `fit` shows a flip: kept_m - exchanged_m > margin_share x spread_m.
bool mirrored(const MirrorFit& fit, double margin_share);

/// Which groups of `groups` the observation shows flipped against the previous valid pose: the
/// whole body where its pairs are `mirrored` and the trunk's right axes (the hips' and the
/// chest's) are reversed; else the legs where theirs are and the hips' axis is; the face with a
/// flipped body where its own pairs fit better exchanged.
struct Flipped {
  bool body = false, legs = false, face = false;
};
Flipped flipped(const SkeletonProfile& profile, const MirrorGroups& groups, double margin_share,
                const PositionsMatrix& previous, const PositionsMatrix& observed, const JointMask& usable);

/// Undoes the tracker's left/right swaps against the previous valid pose: first a flip of the
/// whole body or of the legs (`flipped`, TrustConfig::flip_margin_share), then each limb pair
/// (arms, legs) that `sides_swapped` finds (TrustConfig::swap_margin_m), exchanging the
/// observations' positions, confidences and usability in place. `mirror` is
/// mirror_groups(profile), which the caller derives once. `swapped` becomes the joints whose
/// observation was exchanged (the caller's storage, so that a frame allocates nothing).
void repair_side_swaps(const SkeletonProfile& profile, const MirrorGroups& mirror, const TrustConfig& config,
                       const PositionsMatrix& previous, PositionsMatrix& observed,
                       Eigen::VectorXd& confidence, JointMask& usable, JointMask& swapped);

/// The model's trust in each joint of one observation, in [0, 1] (1 for joints the tests do not
/// cover). `usable` marks joints with coordinates; `side_axes` holds the torso's side axes of the
/// observation, by limb, or is null when the trunk is not observed; `previous_from_root` the
/// previous frame's accepted observations relative to the torso root (empty at a stream's start),
/// `root` this frame's torso root and `dt_s` the time since the previous frame. The trust is
/// written to `trust`, one value a joint (the caller's storage).
void observation_trust(const SkeletonProfile& profile, const BodyModel& model, const TrustConfig& config,
                       const PositionsMatrix& observed, const JointMask& usable, const SideAxes* side_axes,
                       const std::vector<std::optional<Vec3>>& previous_from_root, const Vec3& root,
                       double dt_s, std::vector<double>& trust);

}  // namespace kinfilter
