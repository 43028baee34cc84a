// The camera-ray push-out (Fig. 4c): a model of the tracker's error rather than of geometry. A
// hand or elbow the tracker put inside the head or trunk lies there because the tracker erred in
// depth, so it goes back along its camera ray, to the side where it lay in the previous valid
// pose; out of another limb's capsule it goes radially.
#include <algorithm>
#include <cmath>
#include <limits>

#include "collision_internal.hpp"

namespace kinfilter {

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
    // The limb segments the scene holds (the bits of `present` above the pelvis's).
    for (std::uint32_t bits = s.present & ((1u << kSegmentCount) - (1u << (kPelvis + 1))); bits != 0; bits &= bits - 1) {
      const int other = __builtin_ctz(bits);
      const auto& placed = s.segments[other];
      if (placed->radius < 0.0 || !s.checked[mover][other]) continue;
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

bool CollisionScene::push_out_hand(Limb limb, Vec3& wrist, const Vec3& elbow,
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

}  // namespace kinfilter
