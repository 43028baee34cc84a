// The per-frame height estimates of Sec. 4 ("Initialization") and their running sums.
#include "kinfilter/height_estimate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "kinfilter/body_model.hpp"

namespace kinfilter {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A standing leg: hip-to-ankle distance at least this share of thigh + shank (equal bones: the
// knee flexed by under 2 acos(0.95) = 36 degrees) ...
constexpr double kStandingStraightness = 0.95;
// ... and the hip-to-ankle line within acos(0.9) = 26 degrees of the torso's up direction. Seated
// (KERAAL's exercises) or lying performers fail one of the two, and their head height says
// nothing about their stature.
constexpr double kStandingAlignment = 0.9;

// The head's height over the floor under a standing performer, divided by the eye height ratio;
// NaN unless the torso, the head, a standing leg and a floor point are confident.
double estimated_floor_height(const SkeletonProfile& profile, const Eigen::Ref<const PositionsMatrix>& p,
                              Eigen::Index first, const JointMask& confident) {
  const auto at = [&](int j) -> Eigen::Vector3d { return p.row(first + j).transpose(); };
  if (!confident[profile.pelvis] || !confident[profile.neck] || !confident[profile.head]) return kNaN;
  Eigen::Vector3d up = at(profile.neck) - at(profile.pelvis);
  const double up_size = up.norm();
  if (!(up_size > 0.0)) return kNaN;  // a trunk of no length has no axis
  up /= up_size;
  bool standing = false;
  for (const Limb side : kLegs) {
    const LimbJoints& j = profile.limb(side);
    if (!confident[j.root] || !confident[j.middle] || !confident[j.end]) continue;
    const Eigen::Vector3d leg = at(j.root) - at(j.end);
    const double span = leg.norm();
    const double path = (at(j.root) - at(j.middle)).norm() + (at(j.middle) - at(j.end)).norm();
    standing |= span >= kStandingStraightness * path && leg.dot(up) >= kStandingAlignment * span;
  }
  if (!standing) return kNaN;
  // The joints that rest nearest the floor: the ankles and the feet that follow them.
  double lowest = std::numeric_limits<double>::infinity();
  for (const Limb leg : kLegs) {
    const int ankle = profile.limb(leg).end;
    if (confident[ankle]) lowest = std::min(lowest, at(ankle).dot(up));
    for (const FollowerJoint& f : profile.followers) {
      if (f.anchor == ankle && confident[f.joint]) lowest = std::min(lowest, at(f.joint).dot(up));
    }
  }
  if (!std::isfinite(lowest)) return kNaN;
  return (at(profile.head).dot(up) - lowest) / ContiniRatios::eye_height;
}

}  // namespace

double HeightSums::height_m(double default_height_m) const {
  if (floor_frames > 0) return std::clamp(floor_total_m / floor_frames, kMinHeight_m, kMaxHeight_m);
  if (segments_frames > 0) return std::clamp(segments_total_m / segments_frames, kMinHeight_m, kMaxHeight_m);
  return default_height_m;
}

HeightSource HeightSums::source() const {
  if (floor_frames > 0) return HeightSource::floor;
  if (segments_frames > 0) return HeightSource::segments;
  return HeightSource::default_height;
}

Eigen::VectorXd add_height_estimates(
    HeightSums& sums, const SkeletonProfile& profile, const Eigen::Ref<const PositionsMatrix>& positions,
    const Eigen::Ref<const Eigen::VectorXd>& confidence, double confidence_threshold,
    const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, kBoneCount, Eigen::RowMajor>>& bone_lengths,
    const Eigen::Vector4d* floor_plane, double default_height_m) {
  const Eigen::Index joints = profile.joint_count();
  if (positions.rows() % joints != 0) {
    throw std::invalid_argument("positions: expected a multiple of " + std::to_string(joints) +
                                " joints (frames of profile '" + profile.name + "'), got " +
                                std::to_string(positions.rows()));
  }
  const Eigen::Index frames = positions.rows() / joints;
  if (confidence.size() != positions.rows()) {
    throw std::invalid_argument("confidence: expected " + std::to_string(positions.rows()) +
                                " values, one per joint of each frame, got " +
                                std::to_string(confidence.size()));
  }
  if (bone_lengths.rows() != frames) {
    throw std::invalid_argument("bone_lengths: expected " + std::to_string(frames) +
                                " rows, one per frame, got " + std::to_string(bone_lengths.rows()));
  }
  Eigen::VectorXd heights(frames);
  JointMask confident(static_cast<std::size_t>(joints));
  for (Eigen::Index t = 0; t < frames; ++t) {
    const Eigen::Index first = t * joints;
    for (int j = 0; j < joints; ++j) {
      const auto row = static_cast<int>(first + j);
      confident[j] = joint_present(positions, row) && confidence[row] >= confidence_threshold;
    }
    double from_floor = kNaN;
    if (floor_plane) {
      if (confident[profile.head]) {
        // Either orientation of the plane's normal gives the same height.
        const Eigen::Vector3d normal = floor_plane->head<3>();
        const double above = (positions.row(first + profile.head).dot(normal) + (*floor_plane)[3]) / normal.norm();
        from_floor = std::abs(above) / ContiniRatios::eye_height;
      }
    } else {
      from_floor = estimated_floor_height(profile, positions, first, confident);
    }
    if (std::isfinite(from_floor)) {
      sums.floor_total_m += from_floor;
      ++sums.floor_frames;
    }
    // Each observed bone's H through Contini's ratio, summed bone by bone.
    double total = 0.0;
    int count = 0;
    for (int b = 0; b < kBoneCount; ++b) {
      const double per_bone = bone_lengths(t, b) / ContiniRatios::of_bone(b);
      if (std::isfinite(per_bone)) {
        total += per_bone;
        ++count;
      }
    }
    if (count > 0) {
      sums.segments_total_m += total / count;
      ++sums.segments_frames;
    }
    heights[t] = sums.height_m(default_height_m);
  }
  return heights;
}

}  // namespace kinfilter
