#pragma once
// Private to the self-collision: the types its files share. collision.cpp keeps the model (its
// segments, its FCL shapes, its copies), collision_sizing.cpp sizes the default shapes from the
// bone lengths, collision_pairs.cpp chooses the pairs checked, collision_placement.cpp places a
// pose's segments, collision_scene.cpp tests them (exact answers for the default shapes, FCL for
// the rest) and collision_push_out.cpp moves a point out along its camera ray. FCL's types are
// only declared here: FCL's headers are slow to compile (seconds and hundreds of MB a file), so
// only the files that call FCL include them, each just the headers it needs.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <utility>

#include "kinfilter/collision.hpp"

namespace fcl {
template <typename S>
class CollisionGeometry;
template <typename S>
class Box;
}  // namespace fcl

namespace kinfilter {

using Geometry = fcl::CollisionGeometry<double>;
using GeometryPtr = std::shared_ptr<const Geometry>;
// fcl::Transform3d, without FCL's headers.
using Transform = Eigen::Isometry3d;

constexpr int kHead = static_cast<int>(Segment::head);
constexpr int kTorso = static_cast<int>(Segment::torso);
constexpr int kPelvis = static_cast<int>(Segment::pelvis);

constexpr int index_of(Segment s) { return static_cast<int>(s); }

// The segments of a limb, proximal first; the third is the hand, for arms only.
inline constexpr int kLimbSegments[kLimbCount][3] = {
    {index_of(Segment::upper_arm_left), index_of(Segment::forearm_left), index_of(Segment::hand_left)},
    {index_of(Segment::upper_arm_right), index_of(Segment::forearm_right), index_of(Segment::hand_right)},
    {index_of(Segment::thigh_left), index_of(Segment::shank_left), -1},
    {index_of(Segment::thigh_right), index_of(Segment::shank_right), -1}};

// The segments of `limb`, as kLimbSegments.
constexpr const int (&segments_of(Limb limb))[3] { return kLimbSegments[index_of(limb)]; }

// The limb of each segment, none for head, torso and pelvis: a table, since the broad phase asks
// it for every segment of every candidate pose.
inline constexpr std::array<std::optional<Limb>, kSegmentCount> kLimbOf = [] {
  std::array<std::optional<Limb>, kSegmentCount> limb{};
  for (const Limb l : kLimbs) {
    for (const int s : kLimbSegments[index_of(l)]) {
      if (s >= 0) limb[s] = std::optional<Limb>(l);
    }
  }
  return limb;
}();

inline std::optional<Limb> limb_of(int segment) { return kLimbOf[segment]; }

// The trunk's axes (trunk_axes, the IK's too) with forward = up x right, and the trunk's joints.
struct TrunkFrame {
  Vec3 up, chest_right, hips_right, fwd, pelvis_fwd;
  Vec3 pelvis, neck, head, hips_center;
};

TrunkFrame trunk_frame(const SkeletonProfile& k, const PositionsMatrix& p);

// The point of segment [a, b] nearest p.
inline Vec3 nearest_on_segment(const Vec3& a, const Vec3& b, const Vec3& p) {
  const Vec3 d = b - a;
  const double n = d.squaredNorm();
  const double s = n > 0.0 ? std::clamp((p - a).dot(d) / n, 0.0, 1.0) : 0.0;
  return a + s * d;
}

// Local box of a geometry, in its own frame.
struct LocalBox {
  Vec3 center = Vec3::Zero();
  Vec3 half = Vec3::Zero();
};

LocalBox local_box(const Geometry& g);

// A box's sides and its local box (collision.cpp): a torso box takes its pose's height in every
// scene.
void set_box_size(fcl::Box<double>& box, const Vec3& side);

// A default sphere or limb capsule: the points within `radius` of the segment [from, to] (a
// sphere's is a point).
struct Swept {
  Vec3 from, to;
  double radius;
};

// One placed shape: its geometry, the geometry's world transform and its world bounding box.
struct Placed {
  const Geometry* geometry = nullptr;
  // A default limb capsule's transform is made only when FCL reads it (CollisionScene's
  // frame_of): the exact tests and the push-out read its axis alone, and the IK places and tests
  // thousands of them a second.
  Transform tf = Transform::Identity();
  Vec3 lo = Vec3::Zero();
  Vec3 hi = Vec3::Zero();
  // A default limb capsule's axis (unit direction `axis_z`) and radius; radius < 0 for other
  // shapes.
  Vec3 axis_from = Vec3::Zero();
  Vec3 axis_to = Vec3::Zero();
  Vec3 axis_z = Vec3::Zero();
  double radius = -1.0;
  // The default limb capsule's segment, -1 for other shapes (whose `tf` is made with them).
  int capsule_segment = -1;
};

struct SelfCollision::Impl {
  SkeletonProfile profile;
  std::array<double, kBoneCount> bone_lengths_m{};
  double radius_scale = 1.0;
  double clearance_m = 0.0;
  std::array<std::array<bool, kSegmentCount>, kSegmentCount> checked{};
  // Per limb, the shapes of a scene that some segment of the limb is checked against (bit o:
  // segment o, then the root ball of limb o - kSegmentCount, as limb_collides numbers them), less
  // the limb's own: the shapes a chain of the limb is tested against, when the scene holds them
  // (a pose only drops pairs, so this holds for every scene).
  std::array<std::uint32_t, kLimbCount> limb_targets{};

  double height_m = 0.0;
  std::array<double, kSegmentCount> radius{};   // default shapes: capsule / sphere radius, box half depth
  std::array<double, kSegmentCount> length{};   // capsule axis lengths (limb segments)
  double trunk_half_width = 0.0;
  double pelvis_half_height = 0.0;
  // Default shapes; the torso's box is made per scene because its height is the pose's.
  std::array<GeometryPtr, kSegmentCount> primitive;
  std::array<GeometryPtr, kLimbCount> root_ball;
  // Meshes (fcl::BVHModel<OBBRSS>), empty where the default shape stands.
  std::array<GeometryPtr, kSegmentCount> mesh;

  // collision_pairs.cpp: `checked` and `limb_targets` from the config's groups.
  void choose_pairs(const CollisionConfig& config);
  // collision_sizing.cpp: the default shapes' sizes from the bone lengths.
  void size_shapes(const std::array<double, kBoneCount>& lengths);
  // collision.cpp: sizes, then makes the default shapes.
  void resize(const std::array<double, kBoneCount>& lengths);
};

struct CollisionScene::Impl {
  std::shared_ptr<const SelfCollision::Impl> model;
  TrunkFrame trunk;
  std::unique_ptr<fcl::Box<double>> torso_box;
  std::array<std::optional<Placed>, kSegmentCount> segments;
  std::array<std::optional<Placed>, kLimbCount> root_balls;
  // Which of them the scene holds, by limb_targets' bits.
  std::uint32_t present = 0;
  // The model's pairs, less those this pose makes unsatisfiable (drop_pairs_no_pose_frees).
  std::array<std::array<bool, kSegmentCount>, kSegmentCount> checked{};
  // One segment of a chain as limb_collides tests it: a default capsule's axis (its direction z)
  // and exact bounding box, since its axis and radius are all the tests need but against a mesh
  // (the placement FCL would want is made only then).
  struct LimbPart {
    int segment;
    Swept capsule;
    Vec3 z;
    Vec3 lo, hi;
    std::optional<Placed> mesh;
  };
  // limb_collides' parts of the chain it tested last, and that chain when it was clear: place_limb
  // takes the parts when it places that chain (the IK's answer is mostly the last candidate it
  // tested).
  struct Chain {
    Limb limb;
    Vec3 root, middle, end;
  };
  mutable std::array<LimbPart, 3> parts;
  mutable int part_count = 0;
  mutable std::optional<Chain> last_clear;
  mutable CollisionStats stats;
  // limb_collides' memory, per limb: the part (its index in the chain, + 1) and the shape (a
  // segment, or kSegmentCount + the limb of a root ball, + 1) that met last; zeros for none.
  mutable std::array<std::pair<int, int>, kLimbCount> last_hit{};

  // collision_placement.cpp.
  static Placed place(const Geometry* g, const Transform& tf);
  // A default sphere of `radius` in frame `tf`: its box is the sphere's own, whatever the frame.
  static Placed place_ball(const Geometry* g, double radius, const Transform& tf);
  struct Axis {
    Vec3 from, z;
  };
  // Where one segment of a limb chain starts and points (the hand continues the forearm from
  // the wrist).
  Axis limb_axis(int segment, const Vec3& root, const Vec3& middle, const Vec3& end) const;
  // A limb segment's frame (a mesh's, and its default capsule's before centring).
  Transform limb_frame(int segment, const Vec3& from, const Vec3& z) const;
  // The world placement of one segment of a limb chain. A default capsule's box is its exact
  // one, its axis's box grown by the radius (tighter than the rotated box of FCL's local one).
  Placed limb_segment(int segment, const Vec3& root, const Vec3& middle, const Vec3& end) const;
  // The world transform FCL reads.
  Transform frame_of(const Placed& p) const;

  // collision_pairs.cpp: drops the pairs that no pose of the limbs could free in this scene.
  void drop_pairs_no_pose_frees(const PositionsMatrix& positions);

  // collision_scene.cpp.
  static bool boxes_overlap(const Vec3& lo, const Vec3& hi, const Placed& b) {
    return (lo.array() <= b.hi.array()).all() && (b.lo.array() <= hi.array()).all();
  }
  // A segment pair's boxes, counted in the stats.
  bool overlap(const Vec3& lo, const Vec3& hi, const Placed& b) const {
    ++stats.broad_tests;
    return boxes_overlap(lo, hi, b);
  }
  bool overlap(const Placed& a, const Placed& b) const { return overlap(a.lo, a.hi, b); }
  // Two capsules' penetration depth: FCL's analytic capsule-capsule distance, signed (negative
  // when they penetrate), is exact and much cheaper than the contacts of its GJK/MPR collide.
  std::optional<double> capsule_distance(const Placed& a, const Placed& b) const;
  // A default sphere or limb capsule as a Swept; empty for boxes and meshes.
  static std::optional<Swept> swept(const Placed& p);
  // Exact answers without FCL for the default shapes, spheres and capsules against each other
  // and against a box: the distance between their axes (or from an axis to the box) against the
  // radii. They run for every candidate of the swivel search; FCL's GJK/MPR (and its traversal
  // set-up) costs several times as much. Empty for a mesh, or two boxes.
  static std::optional<bool> primitive_intersect(const Placed& a, const Placed& b);
  static std::optional<bool> swept_intersect(const Swept& round, const Placed& other);
  bool intersect(const Placed& a, const Placed& b) const;
  double depth(const Placed& a, const Placed& b) const;
};

}  // namespace kinfilter
