// The only translation unit that includes FCL (it costs ~20 s and 1 GB to compile).
#include "kinfilter/collision.hpp"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace kinfilter {
namespace {

using Geometry = fcl::CollisionGeometryd;
using GeometryPtr = std::shared_ptr<const Geometry>;
using Mesh = fcl::BVHModel<fcl::OBBRSSd>;

constexpr int kHead = static_cast<int>(Segment::head);
constexpr int kTorso = static_cast<int>(Segment::torso);
constexpr int kPelvis = static_cast<int>(Segment::pelvis);

constexpr int index_of(Segment s) { return static_cast<int>(s); }

// The segments of a limb, proximal first; the third is the hand, for arms only.
constexpr int kLimbSegments[kLimbCount][3] = {
    {index_of(Segment::upper_arm_left), index_of(Segment::forearm_left), index_of(Segment::hand_left)},
    {index_of(Segment::upper_arm_right), index_of(Segment::forearm_right), index_of(Segment::hand_right)},
    {index_of(Segment::thigh_left), index_of(Segment::shank_left), -1},
    {index_of(Segment::thigh_right), index_of(Segment::shank_right), -1}};

// The limb of each segment, -1 for head, torso and pelvis: a table, since the broad phase asks
// it for every segment of every candidate pose.
constexpr std::array<int, kSegmentCount> kLimbOf = [] {
  std::array<int, kSegmentCount> limb{};
  for (int& l : limb) l = -1;
  for (int l = 0; l < kLimbCount; ++l) {
    for (const int s : kLimbSegments[l]) {
      if (s >= 0) limb[s] = l;
    }
  }
  return limb;
}();

int limb_of(int segment) { return kLimbOf[segment]; }

// The trunk's axes (trunk_axes, the IK's too) with forward = up x right, and the trunk's joints.
struct TrunkFrame {
  Vec3 up, chest_right, hips_right, fwd, pelvis_fwd;
  Vec3 pelvis, neck, head, hips_center;
};

TrunkFrame trunk_frame(const SkeletonProfile& k, const PositionsMatrix& p) {
  const TrunkAxes axes = trunk_axes(k, p);
  TrunkFrame t;
  t.pelvis = p.row(k.pelvis).transpose();
  t.neck = p.row(k.neck).transpose();
  t.head = p.row(k.head).transpose();
  t.up = axes.up;
  t.chest_right = axes.chest_right;
  t.hips_right = axes.hips_right;
  t.fwd = t.up.cross(t.chest_right).normalized();
  t.pelvis_fwd = t.up.cross(t.hips_right).normalized();
  t.hips_center =
      0.5 * (p.row(k.limbs[2].root).transpose() + p.row(k.limbs[3].root).transpose());
  return t;
}

// A segment frame: origin at `origin`, z along `z`, x the reference axis made perpendicular to z.
fcl::Transform3d segment_frame(const Vec3& origin, const Vec3& z, const Vec3& x_reference,
                               const Vec3& x_fallback) {
  Vec3 x = x_reference - x_reference.dot(z) * z;
  if (x.squaredNorm() < 1e-6) x = x_fallback - x_fallback.dot(z) * z;
  x = unit_or(x, z.unitOrthogonal());
  fcl::Transform3d tf = fcl::Transform3d::Identity();
  tf.linear().col(0) = x;
  tf.linear().col(1) = z.cross(x);
  tf.linear().col(2) = z;
  tf.translation() = origin;
  return tf;
}

// Local box of a geometry, in its own frame.
struct LocalBox {
  Vec3 center = Vec3::Zero();
  Vec3 half = Vec3::Zero();
};

LocalBox local_box(const Geometry& g) {
  return {0.5 * (g.aabb_local.min_ + g.aabb_local.max_), 0.5 * (g.aabb_local.max_ - g.aabb_local.min_)};
}

template <typename Shape, typename... Args>
GeometryPtr make_geometry(Args... args) {
  auto g = std::make_shared<Shape>(args...);
  g->computeLocalAABB();
  return g;
}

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
  fcl::Transform3d tf = fcl::Transform3d::Identity();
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

// The point of segment [a, b] nearest p.
Vec3 nearest_on_segment(const Vec3& a, const Vec3& b, const Vec3& p) {
  const Vec3 d = b - a;
  const double n = d.squaredNorm();
  const double s = n > 0.0 ? std::clamp((p - a).dot(d) / n, 0.0, 1.0) : 0.0;
  return a + s * d;
}

// Squared distance between segments [p0, p1] and [q0, q1]. |p(s) - q(t)|^2 is a convex quadratic
// over the unit square of (s, t): its minimum is the stationary point when that lies inside,
// and otherwise on an edge, where one end is fixed and the other segment's nearest point is
// exact. Parallel segments (no single stationary point) have a minimum on an edge too.
double segment_distance_sq(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1) {
  const Vec3 u = p1 - p0, v = q1 - q0, r = p0 - q0;
  const double a = u.dot(u), b = u.dot(v), e = v.dot(v), c = u.dot(r), f = v.dot(r);
  // Stationary point: a s - b t = -c, b s - e t = -f.
  const double det = a * e - b * b;
  if (det > 1e-12 * a * e) {
    const double s = (b * f - c * e) / det, t = (a * f - b * c) / det;
    if (s >= 0.0 && s <= 1.0 && t >= 0.0 && t <= 1.0) return (r + s * u - t * v).squaredNorm();
  }
  const auto to = [](const Vec3& x, const Vec3& a0, const Vec3& a1) {
    return (nearest_on_segment(a0, a1, x) - x).squaredNorm();
  };
  return std::min({to(p0, q0, q1), to(p1, q0, q1), to(q0, p0, p1), to(q1, p0, p1)});
}

// Squared distance from segment [p0, p1] to a box (centre, axes as the columns of `axes`, half
// sizes). In the box's frame the squared distance of the point at s is sum_i max(0, |x_i(s)| -
// half_i)^2: convex, and a quadratic between the values of s where some x_i crosses +-half_i.
// Each piece's minimum is exact, and the least of them is the segment's.
double segment_box_distance_sq(const Vec3& p0, const Vec3& p1, const Vec3& centre,
                               const Eigen::Matrix3d& axes, const Vec3& half) {
  const Vec3 x0 = axes.transpose() * (p0 - centre);
  const Vec3 dx = axes.transpose() * (p1 - p0);
  const auto at = [&](double s) {
    double sum = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double outside = std::abs(x0[i] + s * dx[i]) - half[i];
      if (outside > 0.0) sum += outside * outside;
    }
    return sum;
  };
  std::array<double, 8> breaks;
  int count = 0;
  breaks[count++] = 0.0;
  breaks[count++] = 1.0;
  for (int i = 0; i < 3; ++i) {
    if (dx[i] == 0.0) continue;
    for (const double face : {-half[i], half[i]}) {
      const double s = (face - x0[i]) / dx[i];
      if (s > 0.0 && s < 1.0) breaks[count++] = s;
    }
  }
  for (int k = 1; k < count; ++k) {  // insertion sort: at most eight
    for (int i = k; i > 0 && breaks[i] < breaks[i - 1]; --i) std::swap(breaks[i], breaks[i - 1]);
  }
  double best = std::min(at(0.0), at(1.0));
  for (int k = 0; k + 1 < count; ++k) {
    const double lo = breaks[k], hi = breaks[k + 1];
    if (!(hi > lo)) continue;
    // The axes outside the box over this piece, read at its middle, make the quadratic
    // alpha s^2 + beta s + const.
    const double mid = 0.5 * (lo + hi);
    double alpha = 0.0, beta = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double x = x0[i] + mid * dx[i];
      if (std::abs(x) <= half[i]) continue;
      const double offset = x0[i] - (x > 0.0 ? half[i] : -half[i]);
      alpha += dx[i] * dx[i];
      beta += 2.0 * offset * dx[i];
    }
    if (alpha > 0.0) best = std::min(best, at(std::clamp(-beta / (2.0 * alpha), lo, hi)));
  }
  return best;
}

}  // namespace

const std::array<std::string, kSegmentCount>& segment_names() {
  static const std::array<std::string, kSegmentCount> names{
      "head",       "torso",         "pelvis",        "upper_arm_left", "forearm_left",
      "hand_left",  "upper_arm_right", "forearm_right", "hand_right",     "thigh_left",
      "shank_left", "thigh_right",   "shank_right"};
  return names;
}

Segment segment_from_name(const std::string& name) {
  const auto& names = segment_names();
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) {
    std::string known;
    for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
    throw std::out_of_range("segment: unknown segment '" + name + "', expected one of: " + known);
  }
  return static_cast<Segment>(it - names.begin());
}

Segment limb_segment(int limb, int index) {
  if (limb < 0 || limb >= kLimbCount || index < 0 || index > 2 || kLimbSegments[limb][index] < 0) {
    throw std::out_of_range("limb_segment: no segment " + std::to_string(index) + " in limb " +
                            std::to_string(limb));
  }
  return static_cast<Segment>(kLimbSegments[limb][index]);
}

struct SelfCollision::Impl {
  SkeletonProfile profile;
  std::array<double, kBoneCount> bone_lengths_m{};
  double radius_scale = 1.0;
  double clearance_m = 0.0;
  std::array<std::array<bool, kSegmentCount>, kSegmentCount> checked{};
  // Whether any segment of a limb is checked against a segment, for the IK's pre-test of a
  // whole chain (a pose only drops pairs, so this holds for every scene).
  std::array<std::array<bool, kSegmentCount>, kLimbCount> limb_checked{};

  double height_m = 0.0;
  std::array<double, kSegmentCount> radius{};   // default shapes: capsule / sphere radius, box half depth
  std::array<double, kSegmentCount> length{};   // capsule axis lengths (limb segments)
  double trunk_half_width = 0.0;
  double pelvis_half_height = 0.0;
  // Default shapes; the torso's box is made per scene because its height is the pose's.
  std::array<GeometryPtr, kSegmentCount> primitive;
  std::array<GeometryPtr, kLimbCount> root_ball;
  std::array<std::shared_ptr<const Mesh>, kSegmentCount> mesh;

  void resize(const std::array<double, kBoneCount>& lengths) {
    using R = SegmentShapeRatios;
    using C = ContiniRatios;
    bone_lengths_m = lengths;
    double sum = 0.0;
    for (const double l : lengths) sum += l;
    // Contini's ratios invert: H = (sum of the eight modelled bones) / (sum of their ratios).
    height_m = sum / (2.0 * (C::upper_arm + C::forearm + C::thigh + C::shank));
    const double h = height_m;
    const double s = radius_scale;
    radius[kHead] = s * R::head_radius * h;
    radius[kTorso] = radius[kPelvis] = s * R::trunk_half_depth * h;
    trunk_half_width = s * 0.5 * C::hip_width * h;
    pelvis_half_height = R::pelvis_half_height * h;
    for (int l = 0; l < kLimbCount; ++l) {
      const int* seg = kLimbSegments[l];
      const bool arm = is_arm(l);
      radius[seg[0]] = s * (arm ? R::upper_arm_radius : R::thigh_radius) * h;
      radius[seg[1]] = s * (arm ? R::forearm_radius : R::shank_radius) * h;
      length[seg[0]] = lengths[2 * l];
      length[seg[1]] = lengths[2 * l + 1];
      if (arm) {
        radius[seg[2]] = s * R::hand_radius * h;
        length[seg[2]] = R::hand_capsule_fraction * C::hand * h;
      }
      root_ball[l] = make_geometry<fcl::Sphered>(radius[seg[0]]);
    }
    primitive[kHead] = make_geometry<fcl::Sphered>(radius[kHead]);
    primitive[kPelvis] = make_geometry<fcl::Boxd>(2.0 * trunk_half_width, 2.0 * radius[kPelvis],
                                                  2.0 * pelvis_half_height);
    for (int seg = 3; seg < kSegmentCount; ++seg) {
      primitive[seg] = make_geometry<fcl::Capsuled>(radius[seg], length[seg]);
    }
  }
};

struct CollisionScene::Impl {
  std::shared_ptr<const SelfCollision::Impl> model;
  TrunkFrame trunk;
  std::unique_ptr<fcl::Boxd> torso_box;
  std::array<std::optional<Placed>, kSegmentCount> segments;
  std::array<std::optional<Placed>, kLimbCount> root_balls;
  // The model's pairs, less those this pose makes unsatisfiable (see SelfCollision::scene).
  std::array<std::array<bool, kSegmentCount>, kSegmentCount> checked{};
  mutable CollisionStats stats;

  static Placed place(const Geometry* g, const fcl::Transform3d& tf) {
    Placed p;
    p.geometry = g;
    p.tf = tf;
    const LocalBox b = local_box(*g);
    const Vec3 c = tf * b.center;
    const Vec3 half = tf.linear().cwiseAbs() * b.half;
    p.lo = c - half;
    p.hi = c + half;
    return p;
  }

  // Where one segment of a limb chain starts and points (the hand continues the forearm from
  // the wrist).
  struct Axis {
    Vec3 from, z;
  };
  Axis limb_axis(int segment, const Vec3& root, const Vec3& middle, const Vec3& end) const {
    const int index = segment - kLimbSegments[limb_of(segment)][0];
    const Vec3 from = index == 0 ? root : (index == 1 ? middle : end);
    const Vec3 along = index == 0 ? Vec3(middle - root) : Vec3(end - middle);
    return {from, unit_or(along, -trunk.up)};
  }

  // A segment of a limb chain with its default capsule (no mesh), as the exact tests read it.
  Swept limb_capsule(int segment, const Vec3& root, const Vec3& middle, const Vec3& end) const {
    const Axis a = limb_axis(segment, root, middle, end);
    return {a.from, a.from + model->length[segment] * a.z, model->radius[segment]};
  }

  // A limb segment's frame (a mesh's, and its default capsule's before centring).
  fcl::Transform3d limb_frame(int segment, const Vec3& from, const Vec3& z) const {
    const Vec3& right = is_arm(limb_of(segment)) ? trunk.chest_right : trunk.hips_right;
    return segment_frame(from, z, right, trunk.fwd);
  }

  // The world placement of one segment of a limb chain. A default capsule's box is its exact
  // one, its axis's box grown by the radius (tighter than the rotated box of FCL's local one).
  Placed limb_segment(int segment, const Vec3& root, const Vec3& middle, const Vec3& end) const {
    const Axis a = limb_axis(segment, root, middle, end);
    if (const auto& m = model->mesh[segment]) return place(m.get(), limb_frame(segment, a.from, a.z));
    Placed p;
    p.geometry = model->primitive[segment].get();
    p.axis_from = a.from;
    p.axis_to = a.from + model->length[segment] * a.z;
    p.axis_z = a.z;
    p.radius = model->radius[segment];
    p.capsule_segment = segment;
    p.lo = p.axis_from.cwiseMin(p.axis_to).array() - p.radius;
    p.hi = p.axis_from.cwiseMax(p.axis_to).array() + p.radius;
    return p;
  }

  // The world transform FCL reads.
  fcl::Transform3d frame_of(const Placed& p) const {
    if (p.capsule_segment < 0) return p.tf;
    fcl::Transform3d tf = limb_frame(p.capsule_segment, p.axis_from, p.axis_z);
    tf.translation() += 0.5 * model->length[p.capsule_segment] * p.axis_z;  // FCL capsules are centred on z
    return tf;
  }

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
  std::optional<double> capsule_distance(const Placed& a, const Placed& b) const {
    if (a.geometry->getNodeType() != fcl::GEOM_CAPSULE || b.geometry->getNodeType() != fcl::GEOM_CAPSULE) {
      return std::nullopt;
    }
    const fcl::DistanceRequestd request;
    fcl::DistanceResultd result;
    fcl::distance(a.geometry, frame_of(a), b.geometry, frame_of(b), request, result);
    return result.min_distance;
  }

  // A default sphere or limb capsule as a Swept; empty for boxes and meshes.
  static std::optional<Swept> swept(const Placed& p) {
    if (p.radius >= 0.0) return Swept{p.axis_from, p.axis_to, p.radius};
    if (p.geometry->getNodeType() == fcl::GEOM_SPHERE) {
      const Vec3 centre = p.tf.translation();
      return Swept{centre, centre, static_cast<const fcl::Sphered*>(p.geometry)->radius};
    }
    return std::nullopt;
  }

  // Exact answers without FCL for the default shapes, spheres and capsules against each other
  // and against a box: the distance between their axes (or from an axis to the box) against the
  // radii. They run for every candidate of the swivel search; FCL's GJK/MPR (and its traversal
  // set-up) costs several times as much. Empty for a mesh, or two boxes.
  static std::optional<bool> primitive_intersect(const Placed& a, const Placed& b) {
    const std::optional<Swept> sa = swept(a);
    if (sa) return swept_intersect(*sa, b);
    const std::optional<Swept> sb = swept(b);
    if (sb) return swept_intersect(*sb, a);
    return std::nullopt;
  }
  static std::optional<bool> swept_intersect(const Swept& round, const Placed& other) {
    if (const std::optional<Swept> o = swept(other)) {
      const double reach = round.radius + o->radius;
      return segment_distance_sq(round.from, round.to, o->from, o->to) < reach * reach;
    }
    if (other.geometry->getNodeType() != fcl::GEOM_BOX) return std::nullopt;
    const Vec3 half = 0.5 * static_cast<const fcl::Boxd*>(other.geometry)->side;
    return segment_box_distance_sq(round.from, round.to, other.tf.translation(), other.tf.linear(), half) <
           round.radius * round.radius;
  }

  bool intersect(const Placed& a, const Placed& b) const {
    ++stats.narrow_tests;
    if (const auto exact = primitive_intersect(a, b)) return *exact;
    const fcl::CollisionRequestd request;
    fcl::CollisionResultd result;
    fcl::collide(a.geometry, frame_of(a), b.geometry, frame_of(b), request, result);
    return result.isCollision();
  }

  double depth(const Placed& a, const Placed& b) const {
    ++stats.narrow_tests;
    if (const auto d = capsule_distance(a, b)) return std::max(0.0, -*d);
    fcl::CollisionRequestd request(100, true);
    fcl::CollisionResultd result;
    fcl::collide(a.geometry, frame_of(a), b.geometry, frame_of(b), request, result);
    double worst = 0.0;
    for (std::size_t i = 0; i < result.numContacts(); ++i) {
      worst = std::max(worst, result.getContact(i).penetration_depth);
    }
    return worst;
  }
};

CollisionScene::CollisionScene(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
CollisionScene::CollisionScene(CollisionScene&&) noexcept = default;
CollisionScene& CollisionScene::operator=(CollisionScene&&) noexcept = default;
CollisionScene::~CollisionScene() = default;

const CollisionStats& CollisionScene::stats() const { return impl_->stats; }

bool CollisionScene::limb_collides(int limb, const Vec3& root, const Vec3& middle,
                                   const Vec3& end) const {
  const Impl& s = *impl_;
  // Each segment's bounding box: a default capsule's exact one, since its axis and radius are
  // all the tests need but against a mesh (the placement FCL would want is made only then).
  struct Part {
    int segment;
    Swept capsule;
    Vec3 lo, hi;
    std::optional<Placed> mesh;
  };
  std::array<Part, 3> parts;
  int count = 0;
  // The box around them all: a shape that misses it meets no segment of the chain, so most
  // shapes cost one box test for the whole chain instead of one per segment.
  Vec3 chain_lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 chain_hi = -chain_lo;
  for (const int seg : kLimbSegments[limb]) {
    if (seg < 0) continue;
    Part& part = parts[count++];
    part.segment = seg;
    if (s.model->mesh[seg]) {
      part.mesh = s.limb_segment(seg, root, middle, end);
      part.lo = part.mesh->lo;
      part.hi = part.mesh->hi;
    } else {
      part.capsule = s.limb_capsule(seg, root, middle, end);
      part.lo = part.capsule.from.cwiseMin(part.capsule.to).array() - part.capsule.radius;
      part.hi = part.capsule.from.cwiseMax(part.capsule.to).array() + part.capsule.radius;
    }
    chain_lo = chain_lo.cwiseMin(part.lo);
    chain_hi = chain_hi.cwiseMax(part.hi);
  }
  // Sec. 3, Fig. 3: the detailed shapes only where the bounding boxes collide.
  const auto meets = [&](const Part& part, const Placed& other) {
    if (!s.overlap(part.lo, part.hi, other)) return false;
    if (part.mesh) return s.intersect(*part.mesh, other);
    if (const auto exact = Impl::swept_intersect(part.capsule, other)) {
      ++s.stats.narrow_tests;
      return *exact;
    }
    return s.intersect(s.limb_segment(part.segment, root, middle, end), other);
  };
  // `other` stands for segment `target` in the pairs (a root ball for its limb's proximal one).
  const auto against = [&](int target, const Placed& other) {
    if (!s.model->limb_checked[limb][target] || !Impl::boxes_overlap(chain_lo, chain_hi, other)) {
      return false;
    }
    for (int i = 0; i < count; ++i) {
      if (s.checked[parts[i].segment][target] && meets(parts[i], other)) return true;
    }
    return false;
  };
  for (int t = 0; t < kSegmentCount; ++t) {
    if (s.segments[t] && limb_of(t) != limb && against(t, *s.segments[t])) return true;
  }
  for (int l = 0; l < kLimbCount; ++l) {
    if (s.root_balls[l] && l != limb && against(kLimbSegments[l][0], *s.root_balls[l])) return true;
  }
  return false;
}

void CollisionScene::place_limb(int limb, const Vec3& root, const Vec3& middle, const Vec3& end) {
  Impl& s = *impl_;
  for (const int seg : kLimbSegments[limb]) {
    if (seg >= 0) s.segments[seg] = s.limb_segment(seg, root, middle, end);
  }
  s.root_balls[limb].reset();
}

bool CollisionScene::push_out(Segment moving, Vec3& point, const PositionsMatrix* previous_pose,
                              const std::optional<Vec3>& previous_point) const {
  const Impl& s = *impl_;
  const SelfCollision::Impl& m = *s.model;
  const int mover = static_cast<int>(moving);
  const double reach = m.radius[mover] + m.clearance_m;
  // The previous pose's trunk, made only when the point lies inside a body (rarely).
  std::optional<TrunkFrame> before;
  bool moved = false;
  // Two sweeps: leaving the head's sphere cannot land inside the torso's box with the default
  // proportions, but a user's radius scale may make them overlap. A sweep that moved nothing
  // leaves the point where the next would find it, so that one is skipped.
  for (int sweep = 0; sweep < 2; ++sweep) {
    bool moved_in_sweep = false;
    for (const int body : {kTorso, kPelvis, kHead}) {
      if (!s.segments[body] || !s.checked[mover][body]) continue;
      const TrunkFrame& t = s.trunk;
      const bool pelvis = body == kPelvis;
      const Vec3 right = pelvis ? t.hips_right : t.chest_right;
      const Vec3 fwd = pelvis ? t.pelvis_fwd : t.fwd;
      const auto center_of = [&](const TrunkFrame& f) {
        return body == kHead ? f.head : pelvis ? f.hips_center : Vec3(0.5 * (f.pelvis + f.neck));
      };
      const Vec3 d = point - center_of(t);
      const Vec3 local(d.dot(right), d.dot(t.up), d.dot(fwd));
      Vec3 half;  // of the inflated box; unused for the head's sphere
      if (body == kHead) {
        const double r = m.radius[kHead] + reach;
        if (local.squaredNorm() >= r * r) continue;
      } else {
        const double half_height =
            pelvis ? m.pelvis_half_height : 0.5 * (t.neck - t.pelvis).norm();
        half = Vec3(m.trunk_half_width + reach, half_height + reach, m.radius[body] + reach);
        if ((local.cwiseAbs() - half).maxCoeff() >= 0.0) continue;
      }
      // The tracker errs in depth (Fig. 4c: a hidden hand takes the occluder's depth), so the
      // point leaves the shape along its camera ray, the camera at the input frame's origin.
      const Vec3 ray = unit_or(point, -fwd);
      const Vec3 along(ray.dot(right), ray.dot(t.up), ray.dot(fwd));
      // Fig. 4c: the side, nearer or farther than the body along the ray, is the one of the
      // previous valid pose, so a hidden hand stays hidden.
      double side = local.dot(along) >= 0.0 ? 1.0 : -1.0;
      if (previous_pose && previous_point) {
        if (!before) before = trunk_frame(m.profile, *previous_pose);
        const double previous = (*previous_point - center_of(*before)).dot(ray);
        if (previous != 0.0) side = previous > 0.0 ? 1.0 : -1.0;
      }
      const Vec3 v = side * along;
      double exit = 0.0;
      if (body == kHead) {
        const double r = m.radius[kHead] + reach;
        const double b = local.dot(v);
        exit = -b + std::sqrt(b * b - local.squaredNorm() + r * r);
      } else {
        exit = std::numeric_limits<double>::infinity();
        for (int i = 0; i < 3; ++i) {
          if (std::abs(v[i]) > 1e-12) exit = std::min(exit, ((v[i] > 0 ? half[i] : -half[i]) - local[i]) / v[i]);
        }
      }
      point += exit * side * ray;
      moved_in_sweep = true;
    }
    // Out of another limb's capsule (a hand the tracker puts inside a thigh): radially, to the
    // nearest side, which is the side it came from when it moves less than a radius a frame.
    for (int other = 3; other < kSegmentCount; ++other) {
      const auto& placed = s.segments[other];
      if (!placed || placed->radius < 0.0 || !s.checked[mover][other]) continue;
      const double r = placed->radius + reach;
      // Outside the capsule's box grown by the reach, the point is out of the grown capsule.
      if ((point.array() < placed->lo.array() - reach).any() || (point.array() > placed->hi.array() + reach).any()) {
        continue;
      }
      const Vec3 axis = nearest_on_segment(placed->axis_from, placed->axis_to, point);
      const Vec3 away = point - axis;
      if (away.squaredNorm() >= r * r) continue;
      const Vec3 direction = unit_or(away, s.trunk.chest_right.cross(placed->axis_to - placed->axis_from)
                                               .normalized());
      point = axis + r * direction;
      moved_in_sweep = true;
    }
    moved = moved || moved_in_sweep;
    if (!moved_in_sweep) break;
  }
  return moved;
}

bool CollisionScene::push_out_hand(int limb, Vec3& wrist, const Vec3& elbow,
                                   const PositionsMatrix* previous_pose,
                                   const std::optional<Vec3>& previous_wrist) const {
  const Segment hand = limb_segment(limb, 2);
  const double length = impl_->model->length[static_cast<int>(hand)];
  const Vec3 tip = wrist + length * unit_or(wrist - elbow, -impl_->trunk.up);
  Vec3 moved_tip = tip;
  const bool tip_moved = push_out(hand, moved_tip, previous_pose, previous_wrist);
  wrist += moved_tip - tip;
  return push_out(hand, wrist, previous_pose, previous_wrist) || tip_moved;
}

SelfCollision::SelfCollision(const SkeletonProfile& profile, const BodyModel& model,
                             const CollisionConfig& config)
    : impl_(std::make_shared<Impl>()) {
  config.validate();
  model.validate();
  Impl& m = *impl_;
  m.profile = profile;
  m.radius_scale = config.radius_scale;
  m.clearance_m = config.clearance_m;

  // Adjacent segments share a joint and are never checked; the groups are the config's.
  const auto group = [&](int a, int b, bool on) { m.checked[a][b] = m.checked[b][a] = on; };
  for (int arm = 0; arm < 2; ++arm) {
    const int* a = kLimbSegments[arm];
    for (int k = 0; k < 3; ++k) {
      group(a[k], kHead, config.arm_head);
      group(a[k], kPelvis, config.arm_torso);
      if (k > 0) group(a[k], kTorso, config.arm_torso);  // the upper arm joins it
      for (int j = 0; j < 3; ++j) group(a[k], kLimbSegments[1 - arm][j], config.arm_arm);
      for (int leg = 2; leg < 4; ++leg) {
        for (int j = 0; j < 2; ++j) group(a[k], kLimbSegments[leg][j], config.arm_leg);
      }
    }
  }
  for (int j = 0; j < 2; ++j) {
    for (int i = 0; i < 2; ++i) group(kLimbSegments[2][j], kLimbSegments[3][i], config.leg_leg);
  }
  // Legs against the trunk: the shanks against torso, pelvis and head, the thighs against the
  // head. A thigh leaves its hip inside the pelvis and the torso's base, so those pairs are
  // adjacent in effect and stay unchecked.
  for (int leg = 2; leg < 4; ++leg) {
    const int thigh = kLimbSegments[leg][0], shank = kLimbSegments[leg][1];
    group(shank, kTorso, config.leg_trunk);
    group(shank, kPelvis, config.leg_trunk);
    group(shank, kHead, config.leg_trunk);
    group(thigh, kHead, config.leg_trunk);
  }
  for (int l = 0; l < kLimbCount; ++l) {
    for (int t = 0; t < kSegmentCount; ++t) {
      for (const int seg : kLimbSegments[l]) {
        if (seg >= 0 && m.checked[seg][t]) m.limb_checked[l][t] = true;
      }
    }
  }
  m.resize(model.bone_lengths_m);
}

SelfCollision::SelfCollision(const SelfCollision&) = default;
SelfCollision& SelfCollision::operator=(const SelfCollision&) = default;
SelfCollision::SelfCollision(SelfCollision&&) noexcept = default;
SelfCollision& SelfCollision::operator=(SelfCollision&&) noexcept = default;
SelfCollision::~SelfCollision() = default;

void SelfCollision::detach() {
  if (impl_.use_count() > 1) impl_ = std::make_shared<Impl>(*impl_);
}

void SelfCollision::set_bone_lengths(const std::array<double, kBoneCount>& bone_lengths_m) {
  if (bone_lengths_m == impl_->bone_lengths_m) return;
  BodyModel check = BodyModel::from_lengths(bone_lengths_m);  // throws naming the bone
  detach();
  impl_->resize(check.bone_lengths_m);
}

void SelfCollision::set_segment_mesh(Segment segment,
                                     const Eigen::Ref<const PositionsMatrix>& vertices_m,
                                     const Eigen::Ref<const TrianglesMatrix>& triangles) {
  const long v = vertices_m.rows();
  if (v < 3) {
    throw std::invalid_argument("vertices_m: expected at least 3 vertices, got " + std::to_string(v));
  }
  if (!vertices_m.allFinite()) throw std::invalid_argument("vertices_m: expected finite coordinates");
  if (triangles.rows() < 1) throw std::invalid_argument("triangles: expected at least 1 triangle, got 0");
  if (triangles.minCoeff() < 0 || triangles.maxCoeff() >= v) {
    throw std::invalid_argument("triangles: expected vertex indices in [0, " + std::to_string(v - 1) +
                                "], got [" + std::to_string(triangles.minCoeff()) + ", " +
                                std::to_string(triangles.maxCoeff()) + "]");
  }
  std::vector<fcl::Vector3d> points(v);
  for (long i = 0; i < v; ++i) points[i] = vertices_m.row(i).transpose();
  std::vector<fcl::Triangle> faces(triangles.rows());
  for (long i = 0; i < triangles.rows(); ++i) {
    faces[i] = fcl::Triangle(triangles(i, 0), triangles(i, 1), triangles(i, 2));
  }
  auto mesh = std::make_shared<Mesh>();
  mesh->beginModel(static_cast<int>(faces.size()), static_cast<int>(points.size()));
  mesh->addSubModel(points, faces);
  mesh->endModel();
  mesh->computeLocalAABB();
  detach();
  impl_->mesh[static_cast<int>(segment)] = std::move(mesh);
}

void SelfCollision::clear_segment_mesh(Segment segment) {
  detach();
  impl_->mesh[static_cast<int>(segment)].reset();
}

const SkeletonProfile& SelfCollision::profile() const { return impl_->profile; }
double SelfCollision::height_m() const { return impl_->height_m; }
double SelfCollision::radius_m(Segment segment) const { return impl_->radius[static_cast<int>(segment)]; }
bool SelfCollision::checks(Segment a, Segment b) const {
  return impl_->checked[static_cast<int>(a)][static_cast<int>(b)];
}

CollisionScene SelfCollision::scene(const PositionsMatrix& positions) const {
  // Default-initialised, not value-initialised: every member has its initialiser, and zeroing
  // the whole scene first (some 4 kB, twice a frame) is wasted.
  std::unique_ptr<CollisionScene::Impl> s(new CollisionScene::Impl);
  const Impl& m = *impl_;
  s->model = impl_;
  s->checked = m.checked;
  // Two limbs whose roots lie closer than their proximal radii (hips the tracker puts together)
  // make their proximal segments collide in every pose; that pair is left to the tracker.
  for (int a = 0; a < kLimbCount; ++a) {
    for (int b = a + 1; b < kLimbCount; ++b) {
      const int pa = kLimbSegments[a][0], pb = kLimbSegments[b][0];
      const double gap = (positions.row(m.profile.limbs[a].root) - positions.row(m.profile.limbs[b].root)).norm();
      if (gap < m.radius[pa] + m.radius[pb]) s->checked[pa][pb] = s->checked[pb][pa] = false;
    }
  }
  s->trunk = trunk_frame(m.profile, positions);
  const TrunkFrame& t = s->trunk;
  using P = CollisionScene::Impl;
  const fcl::Transform3d head = segment_frame(t.head, t.up, t.chest_right, t.fwd);
  s->segments[kHead] = P::place(m.mesh[kHead] ? m.mesh[kHead].get() : m.primitive[kHead].get(), head);
  const fcl::Transform3d torso = segment_frame(t.pelvis, t.up, t.chest_right, t.fwd);
  if (m.mesh[kTorso]) {
    s->segments[kTorso] = P::place(m.mesh[kTorso].get(), torso);
  } else {
    const double height = (t.neck - t.pelvis).norm();
    s->torso_box = std::make_unique<fcl::Boxd>(2.0 * m.trunk_half_width, 2.0 * m.radius[kTorso],
                                                std::max(height, 1e-6));
    s->torso_box->computeLocalAABB();
    fcl::Transform3d tf = torso;
    tf.translation() += 0.5 * height * t.up;
    s->segments[kTorso] = P::place(s->torso_box.get(), tf);
  }
  const fcl::Transform3d pelvis = segment_frame(t.hips_center, t.up, t.hips_right, t.pelvis_fwd);
  s->segments[kPelvis] =
      P::place(m.mesh[kPelvis] ? m.mesh[kPelvis].get() : m.primitive[kPelvis].get(), pelvis);
  for (int l = 0; l < kLimbCount; ++l) {
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.translation() = positions.row(m.profile.limbs[l].root).transpose();
    s->root_balls[l] = P::place(m.root_ball[l].get(), tf);
    // Likewise a root the tracker put inside the head or pelvis (a shoulder squashed against the
    // head by a lying pose): no pose of the limb frees its proximal segment from that body.
    const int proximal = kLimbSegments[l][0];
    for (const int body : {kHead, kTorso, kPelvis}) {
      if (s->checked[proximal][body] && s->overlap(*s->root_balls[l], *s->segments[body]) &&
          s->intersect(*s->root_balls[l], *s->segments[body])) {
        s->checked[proximal][body] = s->checked[body][proximal] = false;
      }
    }
  }
  s->stats = CollisionStats{};
  return CollisionScene(std::move(s));
}

namespace {

// Places every limb of a whole pose, then visits each pair of segments once.
template <typename PairVisit>
void visit_pose(const PositionsMatrix& positions, const SkeletonProfile& profile,
                CollisionScene& scene, const PairVisit& visit) {
  for (int l = 0; l < kLimbCount; ++l) {
    const LimbJoints& j = profile.limbs[l];
    scene.place_limb(l, positions.row(j.root).transpose(), positions.row(j.middle).transpose(),
                     positions.row(j.end).transpose());
  }
  for (int a = 0; a < kSegmentCount; ++a) {
    for (int b = a + 1; b < kSegmentCount; ++b) visit(a, b);
  }
}

}  // namespace

namespace {

void check_pose(const SkeletonProfile& profile, const Eigen::Ref<const PositionsMatrix>& positions) {
  if (positions.rows() != profile.joint_count()) {
    throw std::invalid_argument("positions: expected shape (" + std::to_string(profile.joint_count()) +
                                ", 3) for profile '" + profile.name + "', got (" +
                                std::to_string(positions.rows()) + ", 3)");
  }
  if (!positions.allFinite()) throw std::invalid_argument("positions: expected finite coordinates");
}

}  // namespace

double SelfCollision::max_penetration_m(const Eigen::Ref<const PositionsMatrix>& positions,
                                        CollisionStats* stats) const {
  check_pose(impl_->profile, positions);
  const PositionsMatrix p = positions;
  CollisionScene scene = this->scene(p);
  const CollisionScene::Impl& s = *scene.impl_;
  double worst = 0.0;
  visit_pose(p, impl_->profile, scene, [&](int a, int b) {
    if (!s.checked[a][b] || !s.segments[a] || !s.segments[b]) return;
    if (s.overlap(*s.segments[a], *s.segments[b])) {
      worst = std::max(worst, s.depth(*s.segments[a], *s.segments[b]));
    }
  });
  if (stats) *stats = s.stats;
  return worst;
}

std::vector<std::pair<Segment, Segment>> SelfCollision::colliding_pairs(
    const Eigen::Ref<const PositionsMatrix>& positions) const {
  check_pose(impl_->profile, positions);
  const PositionsMatrix p = positions;
  CollisionScene scene = this->scene(p);
  const CollisionScene::Impl& s = *scene.impl_;
  std::vector<std::pair<Segment, Segment>> out;
  visit_pose(p, impl_->profile, scene, [&](int a, int b) {
    if (!s.checked[a][b] || !s.segments[a] || !s.segments[b]) return;
    if (s.overlap(*s.segments[a], *s.segments[b]) && s.intersect(*s.segments[a], *s.segments[b])) {
      out.emplace_back(static_cast<Segment>(a), static_cast<Segment>(b));
    }
  });
  return out;
}

std::vector<PlacedShape> SelfCollision::shapes(const Eigen::Ref<const PositionsMatrix>& positions) const {
  check_pose(impl_->profile, positions);
  const PositionsMatrix p = positions;
  CollisionScene scene = this->scene(p);
  visit_pose(p, impl_->profile, scene, [](int, int) {});
  std::vector<PlacedShape> out;
  for (int seg = 0; seg < kSegmentCount; ++seg) {
    const Placed& placed = *scene.impl_->segments[seg];
    PlacedShape shape;
    shape.segment = static_cast<Segment>(seg);
    const fcl::Transform3d tf = scene.impl_->frame_of(placed);
    shape.rotation = tf.linear();
    const LocalBox box = local_box(*placed.geometry);
    shape.center = tf * box.center;
    if (const auto* sphere = dynamic_cast<const fcl::Sphered*>(placed.geometry)) {
      shape.kind = PlacedShape::Kind::sphere;
      shape.radius_m = sphere->radius;
    } else if (const auto* capsule = dynamic_cast<const fcl::Capsuled*>(placed.geometry)) {
      shape.kind = PlacedShape::Kind::capsule;
      shape.radius_m = capsule->radius;
      shape.length_m = capsule->lz;
    } else if (const auto* cuboid = dynamic_cast<const fcl::Boxd*>(placed.geometry)) {
      shape.kind = PlacedShape::Kind::box;
      shape.half_size_m = 0.5 * cuboid->side;
    } else {
      shape.kind = PlacedShape::Kind::mesh;
      shape.half_size_m = box.half;
    }
    out.push_back(shape);
  }
  return out;
}

}  // namespace kinfilter
