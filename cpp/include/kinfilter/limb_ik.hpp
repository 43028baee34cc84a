#pragma once
/// @file limb_ik.hpp
/// Analytic two-bone IK with swivel choice and joint limits (Sec. 3, Eq. (2), Fig. 4b and 4d).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <functional>
#include <optional>

#include "kinfilter/body_model.hpp"
#include "kinfilter/skeleton.hpp"

namespace kinfilter {

using Vec3 = Eigen::Vector3d;

/// Orthonormal axes of a limb's side of the torso, in the input's (the camera's) coordinates:
/// `out` points away from the midline on the limb's side, `up` from pelvis to neck, `fwd` out of
/// the chest.
/// The left side mirrors `out`, so one set of limits and one sign convention serve both sides.
struct SideAxes {
  Vec3 out = Vec3::UnitX();
  Vec3 up = Vec3::UnitY();
  Vec3 fwd = Vec3::UnitZ();

  /// Coordinates of a world direction along these axes (out, up, fwd).
  Vec3 local(const Vec3& v) const { return {out.dot(v), up.dot(v), fwd.dot(v)}; }
};

/// `v` normalised, or `fallback()` when `v` is too short to have a direction: the fallback is
/// made only when it is taken. Inline: the collision shapes call it for every segment of every
/// candidate pose.
template <typename Fallback>
Vec3 unit_or_else(const Vec3& v, const Fallback& fallback) {
  const double n = v.norm();
  return n > 1e-9 ? Vec3(v / n) : Vec3(fallback());
}

/// unit_or_else with a fallback at hand.
inline Vec3 unit_or(const Vec3& v, const Vec3& fallback) {
  return unit_or_else(v, [&] { return fallback; });
}

/// Hips closer together than this across the trunk's axis (metres) give it no lateral direction
/// of their own.
constexpr double kMinHipWidth_m = 1e-6;

/// The trunk's axes in the input frame, the one place they are computed (the IK's side axes,
/// Sec. 3's torso frame, the self-collision shapes and the clavicle test use them): `up` from
/// the torso root to the neck; `chest_right` from the left to the right shoulder and
/// `hips_right` from the left to the right hip, each made perpendicular to `up` (either stands
/// in for the other when its joints coincide).
struct TrunkAxes {
  Vec3 up = Vec3::UnitY();
  Vec3 chest_right = Vec3::UnitX();
  Vec3 hips_right = Vec3::UnitX();
  /// True when the hips lie at least kMinHipWidth_m apart across `up`: `hips_right` is then
  /// their own direction, and a frame can stand on the hips and `up` alone. False when they
  /// coincide or a hip is missing (not finite): `hips_right` is then the chest's, or a fallback.
  bool hips_apart = false;
};
/// `positions` (J, 3) of `profile`'s joints.
TrunkAxes trunk_axes(const SkeletonProfile& profile, const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& positions);

/// std::atan2(y, x) within 2 ulp (and exactly it at zeros, infinities and NaNs), in about a
/// third of its time: the IK asks for four angles of every candidate of its swivel search.
double arc_tangent(double y, double x);

/// Joint angles of one chain, radians.
struct LimbAngles {
  double elevation_plane_rad = 0.0;
  double elevation_rad = 0.0;
  /// Axial rotation of the proximal bone from the swing reference, internal positive.
  double rotation_rad = 0.0;
  double flexion_rad = 0.0;
};
constexpr int kAnglesPerLimb = 4;

/// Angles of the chain root -> middle -> end along the side axes. `arm` selects the neutral
/// direction of the distal bone when flexed (forward for the forearm, backward for the shank).
LimbAngles limb_angles(const SideAxes& axes, bool arm, const Vec3& root, const Vec3& middle,
                       const Vec3& end);

/// True when the angles satisfy the limits (margin included).
bool within_limits(const LimbLimits& limits, const LimbAngles& angles);

/// Extra validity test for a candidate chain (the self-collision check plugs in here).
using ChainPredicate = std::function<bool(const Vec3& root, const Vec3& middle, const Vec3& end)>;
/// True only for an end effector where the extra check rejects every chain, whatever its middle
/// joint: the swivel search there could only fail, and is skipped. False when it cannot tell.
using EndPredicate = std::function<bool(const Vec3& end)>;

/// What the solver did.
struct LimbSolution {
  Vec3 middle = Vec3::Zero();
  Vec3 end = Vec3::Zero();
  LimbAngles angles;
  /// The target was farther than the stretched limb: the limb points at it, fully stretched.
  bool out_of_reach = false;
  /// A limit (or the predicate) rejected the preferred swivel angle or the target itself.
  bool limited = false;
  /// No pose within the limits passed the predicate: the limb hangs, though the predicate
  /// rejects that (a self-collision the limb alone cannot leave).
  bool rejected = false;
};

/// One chain's problem: the root stays, the end effector goes as near its target as the
/// model allows, and the middle joint is the valid point of the IK circle nearest the
/// preferred middle.
struct LimbProblem {
  Vec3 root = Vec3::Zero();
  Vec3 target = Vec3::Zero();
  /// Observed middle joint when confident, else the previous model one (Sec. 3).
  std::optional<Vec3> preferred_middle;
  /// The previous valid end effector and middle joint relative to the root, where the search
  /// for a valid end-effector position falls back to.
  std::optional<Vec3> previous_end_from_root;
  std::optional<Vec3> previous_middle_from_root;
  double proximal_length_m = 0.0;
  double distal_length_m = 0.0;
  SideAxes axes;
  bool arm = true;
  /// The target is this frame's observation of the end effector (not a stand-in): only then is
  /// the valid pose nearest it worth a search before the way down.
  bool target_observed = false;
};

/// Solves Eq. (2) for one chain. Never fails: when no swivel angle is valid for the target, the
/// end effector is moved toward the previous valid pose until one is; failing that, for an
/// observed target, toward the nearest of 300 ends spread over the limb's reach where a valid
/// configuration exists; then toward the limb hanging stretched along -up (a pose inside every
/// limit table). As a last resort it hangs so, or, if `extra_check` rejects that, of the
/// stretched poses raised sideways, forward, backward or across in 30 degree steps, the one
/// nearest the target that passes both, or the search over the reach. Only where none of these
/// is valid does the hanging pose come back, `rejected`.
LimbSolution solve_limb(const LimbProblem& problem, const LimbLimits& limits,
                        const ChainPredicate& extra_check = {}, const EndPredicate& blocked_end = {});

}  // namespace kinfilter
