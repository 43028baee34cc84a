#include "kinfilter/depth_check.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace kinfilter {
namespace {

constexpr double kMillimetre_m = 1e-3;
constexpr double kPi = 3.14159265358979323846;

// The pixel (column, row) holding image point (u, v), or nullopt outside the image. Compared as
// doubles first: a point far outside (a joint a hair in front of the camera's plane) is beyond
// any integer, and NaN is nowhere.
std::optional<std::pair<long, long>> pixel_at(const DepthIntrinsics& k, double u_px, double v_px) {
  if (!(u_px >= -0.5 && u_px < k.width_px - 0.5 && v_px >= -0.5 && v_px < k.height_px - 0.5)) return std::nullopt;
  // Pixel i covers [i - 1/2, i + 1/2): OpenNI2 puts pixel i at u = i.
  return std::pair{static_cast<long>(std::floor(u_px + 0.5)), static_cast<long>(std::floor(v_px + 0.5))};
}

}  // namespace

DepthIntrinsics DepthIntrinsics::from_field_of_view(int width_px, int height_px, double horizontal_fov_rad,
                                                    double vertical_fov_rad) {
  for (const auto& [name, fov] : {std::pair{"horizontal_fov_rad", horizontal_fov_rad},
                                  std::pair{"vertical_fov_rad", vertical_fov_rad}}) {
    if (!(fov > 0.0 && fov < kPi)) {
      std::ostringstream s;
      s << name << " = " << fov << ", expected a field of view in (0, pi) radians";
      throw std::invalid_argument(s.str());
    }
  }
  DepthIntrinsics k;
  k.width_px = width_px;
  k.height_px = height_px;
  // OpenNI2's xzFactor = 2 tan(hfov / 2) is the image width over the focal length.
  k.fx_px = width_px / (2.0 * std::tan(horizontal_fov_rad / 2.0));
  k.fy_px = height_px / (2.0 * std::tan(vertical_fov_rad / 2.0));
  k.cx_px = width_px / 2.0;
  k.cy_px = height_px / 2.0;
  k.validate("intrinsics");
  return k;
}

Vec3 DepthIntrinsics::world_to_depth(const Vec3& p_m) const {
  return {cx_px + fx_px * p_m.x() / p_m.z(), cy_px - fy_px * p_m.y() / p_m.z(), p_m.z()};
}

Vec3 DepthIntrinsics::depth_to_world(double u_px, double v_px, double z_m) const {
  return {(u_px - cx_px) * z_m / fx_px, (cy_px - v_px) * z_m / fy_px, z_m};
}

void DepthImage::validate(const std::string& name) const {
  intrinsics.validate(name + ".intrinsics");
  if (depth_mm.rows() != intrinsics.height_px || depth_mm.cols() != intrinsics.width_px) {
    std::ostringstream s;
    s << name << ".depth_mm: expected shape (" << intrinsics.height_px << ", " << intrinsics.width_px
      << ") (intrinsics.height_px, intrinsics.width_px), got (" << depth_mm.rows() << ", "
      << depth_mm.cols() << ")";
    throw std::invalid_argument(s.str());
  }
}

std::optional<double> surface_depth_m(const DepthImage& depth, double u_px, double v_px,
                                      double half_size_px) {
  const DepthIntrinsics& k = depth.intrinsics;
  int valid = 0;
  std::uint16_t nearest = 0;
  for (int a = 0; a < kDepthSamplesPerSide; ++a) {
    for (int b = 0; b < kDepthSamplesPerSide; ++b) {
      // Samples from -half to +half in even steps, centred on the joint's pixel.
      const double du = half_size_px * (2.0 * a / (kDepthSamplesPerSide - 1) - 1.0);
      const double dv = half_size_px * (2.0 * b / (kDepthSamplesPerSide - 1) - 1.0);
      const auto pixel = pixel_at(k, u_px + du, v_px + dv);
      if (!pixel) continue;
      const std::uint16_t d = depth.depth_mm(pixel->second, pixel->first);
      if (d == 0) continue;
      nearest = valid == 0 ? d : std::min(nearest, d);
      ++valid;
    }
  }
  if (valid < kDepthMinValidSamples) return std::nullopt;
  return nearest * kMillimetre_m;
}

std::optional<double> depth_check_radius_m(const SkeletonProfile& profile, const SelfCollision& shapes,
                                           int joint) {
  const auto largest = [&](std::initializer_list<Segment> segments) {
    double r = 0.0;
    for (const Segment s : segments) r = std::max(r, shapes.radius_m(s));
    return r;
  };
  if (joint == profile.head) return largest({Segment::head});
  if (joint == profile.neck) return largest({Segment::torso});
  if (joint == profile.pelvis) return largest({Segment::torso, Segment::pelvis});
  for (const Limb l : kLimbs) {
    const LimbJoints& j = profile.limb(l);
    const Segment proximal = limb_segment(l, 0);
    const Segment distal = limb_segment(l, 1);
    // The root joins its limb to the trunk: the shoulder to the torso, the hip to the pelvis.
    if (joint == j.root) return largest({proximal, is_arm(l) ? Segment::torso : Segment::pelvis});
    if (joint == j.middle) return largest({proximal, distal});
    if (joint == j.end) return is_arm(l) ? largest({distal, limb_segment(l, 2)}) : largest({distal});
  }
  return std::nullopt;
}

JointMask depth_check(const SkeletonProfile& profile, const SelfCollision& shapes,
                      const DepthImage& depth, PositionsMatrix& observed,
                      const JointMask& usable) {
  const DepthIntrinsics& k = depth.intrinsics;
  JointMask moved(profile.joint_count(), 0);
  for (int j = 0; j < profile.joint_count(); ++j) {
    if (!usable[j]) continue;
    const std::optional<double> radius_m = depth_check_radius_m(profile, shapes, j);
    if (!radius_m) continue;
    const Vec3 p = observed.row(j).transpose();
    if (!(p.z() > 0.0)) continue;  // at or behind the camera: no pixel sees it
    const Vec3 pixel = k.world_to_depth(p);
    if (!pixel_at(k, pixel.x(), pixel.y())) continue;
    // The part's radius as the camera sees it at the joint's depth (the larger focal length: the
    // square then covers the part's outline along both axes).
    const double half_size_px = *radius_m * std::max(k.fx_px, k.fy_px) / p.z();
    const std::optional<double> surface_m = surface_depth_m(depth, pixel.x(), pixel.y(), half_size_px);
    if (!surface_m) continue;
    const double allowed_z_m = *surface_m - *radius_m;
    if (!(p.z() < allowed_z_m)) continue;
    // Along the camera ray (through the origin), so the joint keeps its pixel.
    observed.row(j) = (p * (allowed_z_m / p.z())).transpose();
    moved[j] = true;
  }
  return moved;
}

}  // namespace kinfilter
