// The placement of segments: a pose's trunk frame, its trunk shapes and root balls (the scene
// before its limbs), and each limb segment's axis, bounding box and FCL transform.
#include <fcl/geometry/shape/box.h>

#include <algorithm>
#include <memory>

#include "collision_internal.hpp"

namespace kinfilter {
namespace {

// A segment frame: origin at `origin`, z along `z`, x the reference axis made perpendicular to z.
fcl::Transform3d segment_frame(const Vec3& origin, const Vec3& z, const Vec3& x_reference,
                               const Vec3& x_fallback) {
  Vec3 x = x_reference - x_reference.dot(z) * z;
  if (x.squaredNorm() < 1e-6) x = x_fallback - x_fallback.dot(z) * z;
  x = unit_or_else(x, [&] { return Vec3(z.unitOrthogonal()); });
  fcl::Transform3d tf = fcl::Transform3d::Identity();
  tf.linear().col(0) = x;
  tf.linear().col(1) = z.cross(x);
  tf.linear().col(2) = z;
  tf.translation() = origin;
  return tf;
}

}  // namespace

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
      0.5 * (p.row(k.limb(Limb::leg_left).root).transpose() + p.row(k.limb(Limb::leg_right).root).transpose());
  return t;
}

LocalBox local_box(const Geometry& g) {
  return {0.5 * (g.aabb_local.min_ + g.aabb_local.max_), 0.5 * (g.aabb_local.max_ - g.aabb_local.min_)};
}

Placed CollisionScene::Impl::place(const Geometry* g, const fcl::Transform3d& tf) {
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

Placed CollisionScene::Impl::place_ball(const Geometry* g, double radius, const fcl::Transform3d& tf) {
  Placed p;
  p.geometry = g;
  p.tf = tf;
  p.lo = tf.translation().array() - radius;
  p.hi = tf.translation().array() + radius;
  return p;
}

CollisionScene::Impl::Axis CollisionScene::Impl::limb_axis(int segment, const Vec3& root, const Vec3& middle,
                                                           const Vec3& end) const {
  const int index = segment - kLimbSegments[index_of(*limb_of(segment))][0];
  const Vec3 from = index == 0 ? root : (index == 1 ? middle : end);
  const Vec3 along = index == 0 ? Vec3(middle - root) : Vec3(end - middle);
  return {from, unit_or(along, -trunk.up)};
}

fcl::Transform3d CollisionScene::Impl::limb_frame(int segment, const Vec3& from, const Vec3& z) const {
  const Vec3& right = is_arm(*limb_of(segment)) ? trunk.chest_right : trunk.hips_right;
  return segment_frame(from, z, right, trunk.fwd);
}

Placed CollisionScene::Impl::limb_segment(int segment, const Vec3& root, const Vec3& middle,
                                          const Vec3& end) const {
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

fcl::Transform3d CollisionScene::Impl::frame_of(const Placed& p) const {
  if (p.capsule_segment < 0) return p.tf;
  fcl::Transform3d tf = limb_frame(p.capsule_segment, p.axis_from, p.axis_z);
  tf.translation() += 0.5 * model->length[p.capsule_segment] * p.axis_z;  // FCL capsules are centred on z
  return tf;
}

void CollisionScene::place_limb(Limb limb, const Vec3& root, const Vec3& middle, const Vec3& end) {
  Impl& s = *impl_;
  const auto& clear = s.last_clear;
  if (clear && clear->limb == limb && clear->root == root && clear->middle == middle && clear->end == end) {
    // The parts limb_collides made of this chain: the placements limb_segment would make.
    for (int i = 0; i < s.part_count; ++i) {
      const Impl::LimbPart& part = s.parts[i];
      if (part.mesh) {
        s.segments[part.segment] = part.mesh;
        continue;
      }
      Placed p;
      p.geometry = s.model->primitive[part.segment].get();
      p.axis_from = part.capsule.from;
      p.axis_to = part.capsule.to;
      p.axis_z = part.z;
      p.radius = part.capsule.radius;
      p.capsule_segment = part.segment;
      p.lo = part.lo;
      p.hi = part.hi;
      s.segments[part.segment] = p;
    }
  } else {
    for (const int seg : kLimbSegments[index_of(limb)]) {
      if (seg >= 0) s.segments[seg] = s.limb_segment(seg, root, middle, end);
    }
  }
  s.last_clear.reset();
  s.root_balls[index_of(limb)].reset();
  s.present &= ~(1u << (kSegmentCount + index_of(limb)));
  for (const int seg : kLimbSegments[index_of(limb)]) {
    if (seg >= 0) s.present |= 1u << seg;
  }
}

CollisionScene SelfCollision::scene(const PositionsMatrix& positions) const {
  // Default-initialised, not value-initialised: every member has its initialiser, and zeroing
  // the whole scene first (some kB) is wasted.
  CollisionScene out(std::unique_ptr<CollisionScene::Impl>(new CollisionScene::Impl));
  scene(positions, out);
  return out;
}

void SelfCollision::scene(const PositionsMatrix& positions, CollisionScene& reuse) const {
  CollisionScene::Impl* s = reuse.impl_.get();
  const Impl& m = *impl_;
  if (s->model != impl_) s->model = impl_;
  s->checked = m.checked;
  s->trunk = trunk_frame(m.profile, positions);
  const TrunkFrame& t = s->trunk;
  using P = CollisionScene::Impl;
  const fcl::Transform3d head = segment_frame(t.head, t.up, t.chest_right, t.fwd);
  s->segments[kHead] = m.mesh[kHead] ? P::place(m.mesh[kHead].get(), head)
                                     : P::place_ball(m.primitive[kHead].get(), m.radius[kHead], head);
  const fcl::Transform3d torso = segment_frame(t.pelvis, t.up, t.chest_right, t.fwd);
  if (m.mesh[kTorso]) {
    s->segments[kTorso] = P::place(m.mesh[kTorso].get(), torso);
  } else {
    const double height = (t.neck - t.pelvis).norm();
    const Vec3 side(2.0 * m.trunk_half_width, 2.0 * m.radius[kTorso], std::max(height, 1e-6));
    if (!s->torso_box) s->torso_box = std::make_unique<fcl::Boxd>(side);
    set_box_size(*s->torso_box, side);
    fcl::Transform3d tf = torso;
    tf.translation() += 0.5 * height * t.up;
    s->segments[kTorso] = P::place(s->torso_box.get(), tf);
  }
  const fcl::Transform3d pelvis = segment_frame(t.hips_center, t.up, t.hips_right, t.pelvis_fwd);
  s->segments[kPelvis] =
      P::place(m.mesh[kPelvis] ? m.mesh[kPelvis].get() : m.primitive[kPelvis].get(), pelvis);
  for (int seg = kPelvis + 1; seg < kSegmentCount; ++seg) s->segments[seg].reset();
  for (const Limb limb : kLimbs) {
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.translation() = positions.row(m.profile.limb(limb).root).transpose();
    s->root_balls[index_of(limb)] =
        P::place_ball(m.root_ball[index_of(limb)].get(), m.radius[kLimbSegments[index_of(limb)][0]], tf);
  }
  // The trunk's three shapes and the four root balls.
  s->present = (1u << kHead) | (1u << kTorso) | (1u << kPelvis) | (((1u << kLimbCount) - 1) << kSegmentCount);
  s->drop_pairs_no_pose_frees(positions);
  s->stats = CollisionStats{};
  s->last_hit = {};
  s->part_count = 0;
  s->last_clear.reset();
}

}  // namespace kinfilter
