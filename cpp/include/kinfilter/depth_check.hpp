#pragma once
/// @file depth_check.hpp
/// The depth check: the observation against the depth map the camera saw with it. A depth camera
/// sees the nearest surface along each pixel's ray, so a joint that the tracker puts nearer the
/// camera than the surface seen at its pixel, by more than its body part's radius, lies where the
/// camera looked straight through: the part would have been seen there. That joint goes back
/// along its camera ray (the tracker's error lies in depth, as for the push-out of Fig. 4c) to
/// the part's radius in front of the surface. A joint behind the surface (occluded, as a hidden
/// hand is in Fig. 4c and Fig. 8) is possible and left alone, and so is one whose pixels hold
/// no depth (holes) or fall outside the image. The check runs on the observation before the
/// model solves it (before Eq. (1), as the model's other tests of an observation), so the pose
/// that comes out keeps the model's lengths, limits and collision-free shapes.
///
/// No OpenNI2 type here: the camera model is OpenNI2's own (VideoStream's world conversion, a
/// pinhole over the stream's fields of view), written out, and capture.hpp makes it for an opened
/// stream (capture::depth_intrinsics).

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "kinfilter/collision.hpp"
#include "kinfilter/config_fields.hpp"
#include "kinfilter/limb_ik.hpp"
#include "kinfilter/skeleton.hpp"
#include "kinfilter/spline.hpp"

namespace kinfilter {

/// A depth camera's pinhole model, in the camera's coordinates as OpenNI2's world has them: x to
/// the image's right, y up, z forward along the optical axis, metres. A point (x, y, z) falls on
/// pixel u = cx + fx x / z (column), v = cy - fy y / z (row, downward); pixel (i, j) is column
/// u = i, row v = j. The pose given with a depth image is in these coordinates (NiTE's joints
/// are, and a skeleton lifted from the depth map through OpenNI2's converter is).
struct DepthIntrinsics {
  int width_px = 0;
  int height_px = 0;
  double fx_px = 0.0;
  double fy_px = 0.0;
  double cx_px = 0.0;
  double cy_px = 0.0;

  static auto fields() {
    using C = DepthIntrinsics;
    return std::make_tuple(
        config_field("width_px", &C::width_px, "image width", Range{1, 65535, "pixels"}),
        config_field("height_px", &C::height_px, "image height", Range{1, 65535, "pixels"}),
        config_field("fx_px", &C::fx_px, "horizontal focal length", Range{0.0, 1e6, "pixels", true}),
        config_field("fy_px", &C::fy_px, "vertical focal length", Range{0.0, 1e6, "pixels", true}),
        config_field("cx_px", &C::cx_px, "column of the optical axis", Range{-1e6, 1e6, "pixels"}),
        config_field("cy_px", &C::cy_px, "row of the optical axis", Range{-1e6, 1e6, "pixels"}));
  }
  /// Throws std::invalid_argument "NAME.FIELD = VALUE, expected RANGE" for the first bad field
  /// (a non-finite value included).
  void validate(const std::string& name = "intrinsics") const { validate_fields(*this, name); }

  /// OpenNI2's model of a depth stream of `width_px` x `height_px` pixels and these fields of view
  /// (VideoStream::refreshWorldConversionCache): fx = W / (2 tan(hfov / 2)), fy = H / (2 tan(vfov
  /// / 2)), the optical axis at the image's centre (cx = W / 2, cy = H / 2, as OpenNI2's
  /// depth-to-world conversion has it). Throws std::invalid_argument naming a field of view
  /// outside (0, pi) radians or a size below 1.
  static DepthIntrinsics from_field_of_view(int width_px, int height_px, double horizontal_fov_rad,
                                            double vertical_fov_rad);
  /// A camera-frame point (metres) to (u_px, v_px, z_m): OpenNI2's convertWorldToDepth, with z in
  /// metres. Needs z > 0.
  Vec3 world_to_depth(const Vec3& p_m) const;
  /// Pixel (u_px, v_px) at depth z_m to the camera frame, metres: OpenNI2's convertDepthToWorld.
  Vec3 depth_to_world(double u_px, double v_px, double z_m) const;
};

/// A depth map as the check reads it: (height_px, width_px) row-major, millimetres (OpenNI2's
/// DEPTH_1_MM counts), 0 = no depth.
using DepthMatrix = Eigen::Matrix<std::uint16_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// The depth map that came with one frame's pose, and its camera. `depth_mm` is a view of the
/// caller's pixels (no copy), read only during the update it is given to; it is the depth along
/// the optical axis (z, as OpenNI2 gives it), not the distance along the ray.
struct DepthImage {
  DepthIntrinsics intrinsics;
  Eigen::Ref<const DepthMatrix> depth_mm;

  /// Throws std::invalid_argument naming the bad part ("depth.intrinsics.fx_px = ...",
  /// "depth.depth_mm: expected shape (480, 640) ...").
  void validate(const std::string& name = "depth") const;
};

/// The name of kinfilter 0.1, until 0.3.
using DepthFrame [[deprecated("kinfilter 0.2 calls it DepthImage")]] = DepthImage;

/// The surface depth the check compares a joint with is the nearest depth over its part's
/// cross-section: a grid of kDepthSamplesPerSide x kDepthSamplesPerSide pixels spread over the
/// square of the part's projected radius around the joint's pixel (so the cost per joint is
/// fixed whatever the part's size in the image).
constexpr int kDepthSamplesPerSide = 5;
/// Fewer valid samples (in the image, depth not 0) than this, of kDepthSamplesPerSide^2, and the
/// map says too little there: the joint is left alone.
constexpr int kDepthMinValidSamples = 13;

/// The nearest depth (metres) over the valid samples of the square of half size `half_size_px`
/// around pixel (u_px, v_px), or nullopt when fewer than kDepthMinValidSamples are valid. The
/// minimum, not the median: the check then moves a joint only where every valid pixel of its
/// part's cross-section saw past it, so a joint the tracker put on the edge of its part (the
/// background in half the patch), or a 2D error within the part's radius, moves nothing; depth
/// noise nearer than the surface can only keep a joint from moving, never move one.
std::optional<double> surface_depth_m(const DepthImage& depth, double u_px, double v_px,
                                      double half_size_px);

/// The radius (metres) the check allows joint `joint` in front of the surface: the largest of the
/// collision shapes (collision.hpp) of the segments meeting there (a wrist: forearm and hand), so
/// it follows the learned bones. nullopt for joints with no role in the model (followers, spine,
/// clavicles, face), which the check leaves alone.
std::optional<double> depth_check_radius_m(const SkeletonProfile& profile, const SelfCollision& shapes,
                                           int joint);

/// The check on one observation (J, 3), in place: each `usable` joint with a radius r whose pixel
/// lies in the image, with z > 0 and a surface depth D there (surface_depth_m over its part's
/// projected radius), is moved along its camera ray to z = D - r when z < D - r. Returns the
/// joints it moved. `depth` must be valid (DepthImage::validate).
JointMask depth_check(const SkeletonProfile& profile, const SelfCollision& shapes,
                      const DepthImage& depth, PositionsMatrix& observed,
                      const JointMask& usable);

}  // namespace kinfilter
