#pragma once
/// @file collision.hpp
/// Self-collision of the body model (Sec. 3, "Self-collision avoidance", Fig. 3): segment shapes
/// sized from the learned model, checked in two levels, bounding boxes first and the detailed
/// shapes (FCL primitives or meshes) only where the boxes overlap. FCL stays in cpp/src.

#include <Eigen/Core>
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "kinfilter/body_model.hpp"
#include "kinfilter/config_fields.hpp"
#include "kinfilter/limb_ik.hpp"
#include "kinfilter/skeleton.hpp"
#include "kinfilter/spline.hpp"

namespace kinfilter {

/// Settings of the self-collision stage (Sec. 3, Fig. 3; Fig. 4c), FilterConfig::collision.
/// Each field is documented, with its unit and range, in fields(), its one list (see
/// FilterConfig for how to add a field).
struct CollisionConfig {
  bool enabled = true;
  double radius_scale = 1.0;
  double clearance_m = 0.01;
  bool arm_torso = true;
  bool arm_head = true;
  bool arm_arm = true;
  bool arm_leg = true;
  bool leg_leg = true;
  bool leg_trunk = true;

  static auto fields() {
    using C = CollisionConfig;
    return std::make_tuple(
        config_field("enabled", &C::enabled,
                     "self-collision in the IK, the push-out of hands and elbows, and on "
                     "interpolated poses (Algorithm 1, line 9)"),
        config_field("radius_scale", &C::radius_scale,
                     "factor on every default shape's radius and half width (SegmentShapeRatios)",
                     Range{0.25, 2.0, "a factor"}),
        config_field("clearance_m", &C::clearance_m,
                     "gap left by a hand or elbow pushed out of the head or trunk",
                     Range{0.0, 0.1, "metres"}),
        config_field("arm_torso", &C::arm_torso,
                     "check forearms and hands against torso and pelvis, upper arms against the pelvis"),
        config_field("arm_head", &C::arm_head, "check arm segments against the head"),
        config_field("arm_arm", &C::arm_arm, "check the two arms against each other"),
        config_field("arm_leg", &C::arm_leg, "check arm segments against leg segments"),
        config_field("leg_leg", &C::leg_leg, "check the two legs against each other"),
        config_field("leg_trunk", &C::leg_trunk,
                     "check the shanks against the trunk and head, the thighs against the head"));
  }
  /// Throws std::invalid_argument naming the field ("config.collision.clearance_m = ..."), its
  /// value and the allowed range.
  void validate() const { validate_fields(*this, "config.collision"); }
};

/// The body segments that carry a collision shape.
enum class Segment : int {
  head,
  torso,
  pelvis,
  upper_arm_left,
  forearm_left,
  hand_left,
  upper_arm_right,
  forearm_right,
  hand_right,
  thigh_left,
  shank_left,
  thigh_right,
  shank_right,
};
constexpr int kSegmentCount = 13;

/// Names of the segments ("head", "torso", ...), indexed by Segment.
const std::array<std::string, kSegmentCount>& segment_names();
/// The segment of a name; throws std::out_of_range naming it and listing the known ones.
Segment segment_from_name(const std::string& name);
/// A limb's segments, proximal first: index 0 upper arm / thigh, 1 forearm / shank, 2 hand
/// (arms only); std::out_of_range otherwise.
Segment limb_segment(Limb limb, int index);

/// Sizes of the default shapes as fractions of the standing height H, which is estimated from
/// the model's bone lengths through Contini's ratios (body_model.hpp). Each shape is meant to lie
/// inside the body part it stands for (half the part's narrowest breadth or depth), so limbs that
/// touch in a real pose (thighs, a hand on the chest) never count as penetrating.
/// Breadths, depths and circumferences: ANSUR II male means (Gordon et al., "2012 Anthropometric
/// Survey of U.S. Army Personnel", NATICK/TR-15/007, 2014) over their mean stature of 1756 mm,
/// rounded down; widths and the hand's length: Contini's ratios.
struct SegmentShapeRatios {
  /// Sphere: half the head breadth (about 155 mm).
  static constexpr double head_radius = 0.043;
  /// Torso and pelvis boxes: half Contini's hip width across (ContiniRatios::hip_width), half
  /// the waist depth (about 230 mm) front to back; the pelvis box reaches `pelvis_half_height`
  /// above and below the hips (the hip joint lies about 90 mm below the iliac crest).
  static constexpr double trunk_half_depth = 0.065;
  static constexpr double pelvis_half_height = 0.05;
  /// Capsules: the smallest girth along each segment over 2 pi (upper arm at the elbow, about
  /// 265 mm; forearm at the wrist, about 175 mm; shank at the ankle, about 230 mm), and for the
  /// thigh half the knee breadth (about 100 mm), so that knees together do not collide.
  static constexpr double upper_arm_radius = 0.024;
  static constexpr double forearm_radius = 0.0155;
  static constexpr double thigh_radius = 0.028;
  static constexpr double shank_radius = 0.021;
  /// Hand capsule: from the wrist along the forearm over a quarter of Contini's hand length
  /// (the carpus and the base of the palm, which stay in line with the forearm however the wrist
  /// bends; the fingers are left out), radius half the hand's thickness with its flesh (about
  /// 45 mm).
  static constexpr double hand_radius = 0.0125;
  static constexpr double hand_capsule_fraction = 0.25;
};

/// Triangles of a mesh: (F, 3) vertex indices.
using TrianglesMatrix = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;

/// Counts of one check, for the benchmarks and the tests.
struct CollisionStats {
  /// Segment pairs whose bounding boxes were compared.
  long broad_tests = 0;
  /// Pairs whose boxes overlapped and so went to the detailed shapes (FCL).
  long narrow_tests = 0;
};

/// One segment's shape placed in a pose, as plain numbers (to draw it; no FCL type). The shape's
/// frame: `center` (metres) and `rotation`, whose columns are its x, y, z axes in the pose's
/// frame; capsules lie along z, and the z of head, torso and pelvis is the trunk's up axis.
struct PlacedShape {
  enum class Kind { sphere, capsule, box, mesh };
  Segment segment = Segment::head;
  Kind kind = Kind::sphere;
  Vec3 center = Vec3::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  /// Sphere and capsule radius, metres.
  double radius_m = 0.0;
  /// Capsule: length of its axis (between the centres of its end caps), metres.
  double length_m = 0.0;
  /// Box: half its size along x, y, z; mesh: half the size of its bounding box, metres.
  Vec3 half_size_m = Vec3::Zero();
};

class SelfCollision;

/// The placed segments of one pose while its limbs are being solved (Algorithm 1, lines 3 and
/// 9). It starts with the trunk (head, torso, pelvis) and a ball at each limb's root; each limb,
/// once placed, is checked against by the limbs solved after it, so every checked pair of the
/// final pose has been tested exactly once.
class CollisionScene {
 public:
  CollisionScene(CollisionScene&&) noexcept;
  CollisionScene& operator=(CollisionScene&&) noexcept;
  ~CollisionScene();

  /// True when the chain root -> middle -> end of `limb` (with the hand for an arm) penetrates
  /// a segment it is checked against: bounding boxes first, FCL only where they overlap.
  bool limb_collides(Limb limb, const Vec3& root, const Vec3& middle, const Vec3& end) const;
  /// True when limb_collides() holds for every chain of `limb` ending at `end` whose distal bone
  /// is `distal_length_m` long, whatever its middle joint: the distal segment, which ends at the
  /// end effector, or an arm's hand, which starts there, meets a segment it is checked against
  /// there. False when it cannot tell (a mesh).
  bool end_collides(Limb limb, const Vec3& end, double distal_length_m) const;
  /// Places a solved limb, so that the limbs after it are checked against it.
  void place_limb(Limb limb, const Vec3& root, const Vec3& middle, const Vec3& end);
  /// Fig. 4c: a point of segment `moving` (its capsule's radius around it) that lies inside the
  /// head, torso or pelvis, inflated by the clearance, is moved along its camera ray (the
  /// camera at the input frame's origin: the tracker's error is in depth) out of that shape, on
  /// the side, nearer or farther than the body, where `previous_point` lay in `previous_pose`
  /// (the previous valid pose), or on the nearer side without one. Returns true if it moved.
  bool push_out(Segment moving, Vec3& point, const PositionsMatrix* previous_pose,
                const std::optional<Vec3>& previous_point) const;
  /// push_out() for the hand of arm `limb` as a whole: its capsule runs from the wrist along
  /// the forearm (seen from `elbow`), so its far end is moved out first, carrying the wrist
  /// with it, and then the wrist itself. Returns true if the wrist moved.
  bool push_out_hand(Limb limb, Vec3& wrist, const Vec3& elbow, const PositionsMatrix* previous_pose,
                     const std::optional<Vec3>& previous_wrist) const;
  /// Counts since the scene was made.
  const CollisionStats& stats() const;

 private:
  friend class SelfCollision;
  struct Impl;
  explicit CollisionScene(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// The collision model of one performer: shapes from the learned bone lengths, the pairs to
/// check, and the clearance. Copies share the (immutable) detailed shapes.
class SelfCollision {
 public:
  /// Throws std::invalid_argument if the config or the model is invalid. `config.enabled` is
  /// the filter's switch; a SelfCollision always checks.
  SelfCollision(const SkeletonProfile& profile, const BodyModel& model, const CollisionConfig& config);
  SelfCollision(const SelfCollision&);
  SelfCollision& operator=(const SelfCollision&);
  SelfCollision(SelfCollision&&) noexcept;
  SelfCollision& operator=(SelfCollision&&) noexcept;
  ~SelfCollision();

  /// Resizes the default shapes for new bone lengths (metres, by bone); meshes keep their size.
  void set_bone_lengths(const std::array<double, kBoneCount>& bone_lengths_m);
  /// Replaces a segment's default shape by a triangle mesh (fcl::BVHModel<OBBRSS>). Vertices
  /// (V, 3) in metres in the segment's frame: origin at its proximal joint (head: the head joint;
  /// torso: the pelvis joint; pelvis: midway between the hips; hand: the wrist), z along the
  /// segment (limbs: toward the distal joint, hand: along the forearm; head, torso, pelvis: the
  /// trunk's up axis), x the trunk's right axis made perpendicular to z (its forward axis where
  /// z is along right). Triangles (F, 3) index the vertices. Throws std::invalid_argument naming
  /// the bad argument; the model is then unchanged.
  void set_segment_mesh(Segment segment, const Eigen::Ref<const PositionsMatrix>& vertices_m,
                        const Eigen::Ref<const TrianglesMatrix>& triangles);
  /// Back to the default shape.
  void clear_segment_mesh(Segment segment);

  const SkeletonProfile& profile() const;
  /// The bone lengths the default shapes are sized for, metres, by bone.
  const std::array<double, kBoneCount>& bone_lengths_m() const;
  /// Standing height the default shapes are sized from, metres.
  double height_m() const;
  /// Radius of a segment's default shape (capsule or sphere radius, box half depth), metres.
  double radius_m(Segment segment) const;
  /// True when the pair is checked (non-adjacent and its group switched on). A pose drops two
  /// more kinds of pair that no limb pose could free: the proximal segments of two limbs whose
  /// roots lie closer than their radii add up to (hips the tracker puts together), and a
  /// proximal segment whose root lies inside the head, torso or pelvis it is checked against.
  bool checks(Segment a, Segment b) const;

  /// The scene of a pose (J, 3) before its limbs are placed: trunk shapes from the pelvis, neck,
  /// head and limb roots, and a ball at each limb root.
  CollisionScene scene(const PositionsMatrix& positions) const;
  /// The same scene made in `reuse`'s storage (a scene of any model), which it replaces: the
  /// filter makes two a frame.
  void scene(const PositionsMatrix& positions, CollisionScene& reuse) const;
  /// Largest penetration depth over the checked pairs of a whole pose (J, 3), metres; 0 if none.
  /// Throws std::invalid_argument for a wrong row count or a non-finite coordinate.
  /// Capsule pairs: FCL's analytic signed distance; others: the depth of FCL's contacts.
  double max_penetration_m(const Eigen::Ref<const PositionsMatrix>& positions,
                           CollisionStats* stats = nullptr) const;
  /// The checked pairs that penetrate in a pose (J, 3).
  std::vector<std::pair<Segment, Segment>> colliding_pairs(
      const Eigen::Ref<const PositionsMatrix>& positions) const;
  /// Every segment's shape as the checks place it in a pose (J, 3), in Segment order. Throws
  /// std::invalid_argument for a wrong row count or a non-finite coordinate.
  std::vector<PlacedShape> shapes(const Eigen::Ref<const PositionsMatrix>& positions) const;

 private:
  friend class CollisionScene;
  struct Impl;
  std::shared_ptr<Impl> impl_;  // copy-on-write: mutators clone it when shared
  void detach();
};

}  // namespace kinfilter
