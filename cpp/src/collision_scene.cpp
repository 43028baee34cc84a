// The scene's tests: bounding boxes first, then exact answers for the default shapes, and FCL
// only for the pairs those leave (meshes, boxes against boxes, the capsules' depth); and the
// queries of a whole pose built on them (max_penetration_m, colliding_pairs, shapes).
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "collision_internal.hpp"

namespace kinfilter {
namespace {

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

std::optional<double> CollisionScene::Impl::capsule_distance(const Placed& a, const Placed& b) const {
  if (a.geometry->getNodeType() != fcl::GEOM_CAPSULE || b.geometry->getNodeType() != fcl::GEOM_CAPSULE) {
    return std::nullopt;
  }
  const fcl::DistanceRequestd request;
  fcl::DistanceResultd result;
  fcl::distance(a.geometry, frame_of(a), b.geometry, frame_of(b), request, result);
  return result.min_distance;
}

std::optional<Swept> CollisionScene::Impl::swept(const Placed& p) {
  if (p.radius >= 0.0) return Swept{p.axis_from, p.axis_to, p.radius};
  if (p.geometry->getNodeType() == fcl::GEOM_SPHERE) {
    const Vec3 centre = p.tf.translation();
    return Swept{centre, centre, static_cast<const fcl::Sphered*>(p.geometry)->radius};
  }
  return std::nullopt;
}

std::optional<bool> CollisionScene::Impl::primitive_intersect(const Placed& a, const Placed& b) {
  const std::optional<Swept> sa = swept(a);
  if (sa) return swept_intersect(*sa, b);
  const std::optional<Swept> sb = swept(b);
  if (sb) return swept_intersect(*sb, a);
  return std::nullopt;
}

std::optional<bool> CollisionScene::Impl::swept_intersect(const Swept& round, const Placed& other) {
  if (const std::optional<Swept> o = swept(other)) {
    const double reach = round.radius + o->radius;
    return segment_distance_sq(round.from, round.to, o->from, o->to) < reach * reach;
  }
  if (other.geometry->getNodeType() != fcl::GEOM_BOX) return std::nullopt;
  const Vec3 half = 0.5 * static_cast<const fcl::Boxd*>(other.geometry)->side;
  return segment_box_distance_sq(round.from, round.to, other.tf.translation(), other.tf.linear(), half) <
         round.radius * round.radius;
}

bool CollisionScene::Impl::intersect(const Placed& a, const Placed& b) const {
  ++stats.narrow_tests;
  if (const auto exact = primitive_intersect(a, b)) return *exact;
  const fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  fcl::collide(a.geometry, frame_of(a), b.geometry, frame_of(b), request, result);
  return result.isCollision();
}

double CollisionScene::Impl::depth(const Placed& a, const Placed& b) const {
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

CollisionScene::CollisionScene(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
CollisionScene::CollisionScene(CollisionScene&&) noexcept = default;
CollisionScene& CollisionScene::operator=(CollisionScene&&) noexcept = default;
CollisionScene::~CollisionScene() = default;

const CollisionStats& CollisionScene::stats() const { return impl_->stats; }

bool CollisionScene::limb_collides(Limb limb, const Vec3& root, const Vec3& middle,
                                   const Vec3& end) const {
  const Impl& s = *impl_;
  using Part = Impl::LimbPart;
  std::array<Part, 3>& parts = s.parts;
  int& count = s.part_count;
  count = 0;
  s.last_clear.reset();
  // The box around them all: a shape that misses it meets no segment of the chain, so most
  // shapes cost one box test for the whole chain instead of one per segment.
  Vec3 chain_lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 chain_hi = -chain_lo;
  for (const int seg : kLimbSegments[index_of(limb)]) {
    if (seg < 0) continue;
    Part& part = parts[count++];
    part.segment = seg;
    if (s.model->mesh[seg]) {
      part.mesh = s.limb_segment(seg, root, middle, end);
      part.lo = part.mesh->lo;
      part.hi = part.mesh->hi;
    } else {
      part.mesh.reset();  // the scratch part may hold another chain's
      const Impl::Axis axis = s.limb_axis(seg, root, middle, end);
      part.capsule = {axis.from, axis.from + s.model->length[seg] * axis.z, s.model->radius[seg]};
      part.z = axis.z;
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
  // The shapes by one index: the segments, then the root balls; and the segment each stands for
  // in the pairs (a root ball for its limb's proximal one).
  const auto shape = [&](int o) -> const std::optional<Placed>& {
    return o < kSegmentCount ? s.segments[o] : s.root_balls[o - kSegmentCount];
  };
  const auto target_of = [](int o) { return o < kSegmentCount ? o : kLimbSegments[o - kSegmentCount][0]; };
  // The pair that met last for this limb goes first: the swivel search's neighbouring candidates
  // mostly collide the same way (ELK's forearm along the thigh, lying down). A part that meets a
  // shape it is checked against passes the tests below too (its box lies in the chain's), and
  // which pair is found first changes only the count of tests.
  auto& hit = s.last_hit[index_of(limb)];
  if (hit.first > 0) {
    const Part& part = parts[hit.first - 1];
    const auto& other = shape(hit.second - 1);
    if (other && s.checked[part.segment][target_of(hit.second - 1)] && meets(part, *other)) return true;
  }
  const auto against = [&](int o) {
    const int target = target_of(o);
    const Placed& other = *shape(o);
    if (!Impl::boxes_overlap(chain_lo, chain_hi, other)) return false;
    for (int i = 0; i < count; ++i) {
      if (s.checked[parts[i].segment][target] && meets(parts[i], other)) {
        hit = {i + 1, o + 1};
        return true;
      }
    }
    return false;
  };
  // The shapes the scene holds that the limb is tested against, segments first, in index order.
  for (std::uint32_t m = s.present & s.model->limb_targets[index_of(limb)]; m != 0; m &= m - 1) {
    if (against(__builtin_ctz(m))) return true;
  }
  s.last_clear = Impl::Chain{limb, root, middle, end};
  return false;
}

bool CollisionScene::end_collides(Limb limb, const Vec3& end, double distal_length_m) const {
  const Impl& s = *impl_;
  // Two segments reach the end effector whatever the middle joint: the distal one ends there
  // (as far off as its capsule's length differs from the bone), and an arm's hand starts there.
  // Each one's ball there lies inside its capsule, less that offset and a nanometre, so that
  // where the ball meets a shape, limb_collides' own rounding (some 1e-16 m) cannot miss the
  // capsule.
  for (int index = 1; index < 3; ++index) {
    const int seg = kLimbSegments[index_of(limb)][index];
    if (seg < 0 || s.model->mesh[seg]) continue;
    const double offset = index == 1 ? std::abs(s.model->length[seg] - distal_length_m) : 0.0;
    const Swept ball{end, end, s.model->radius[seg] - offset - 1e-9};
    if (!(ball.radius > 0.0)) continue;
    const Vec3 lo = end.array() - ball.radius, hi = end.array() + ball.radius;
    const auto meets = [&](int target, const Placed& other) {
      if (!s.checked[seg][target] || !Impl::boxes_overlap(lo, hi, other)) return false;
      const std::optional<bool> exact = Impl::swept_intersect(ball, other);
      return exact && *exact;
    };
    for (int t = 0; t < kSegmentCount; ++t) {
      if (s.segments[t] && limb_of(t) != limb && meets(t, *s.segments[t])) return true;
    }
    for (const Limb other : kLimbs) {
      const int l = index_of(other);
      if (s.root_balls[l] && other != limb && meets(kLimbSegments[l][0], *s.root_balls[l])) return true;
    }
  }
  return false;
}

namespace {

// Places every limb of a whole pose, then visits each pair of segments once.
template <typename PairVisit>
void visit_pose(const PositionsMatrix& positions, const SkeletonProfile& profile,
                CollisionScene& scene, const PairVisit& visit) {
  for (const Limb limb : kLimbs) {
    const LimbJoints& j = profile.limb(limb);
    scene.place_limb(limb, positions.row(j.root).transpose(), positions.row(j.middle).transpose(),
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
