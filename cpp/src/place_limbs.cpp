// The model stage of one pose (a solved keyframe, a smoothed one, an interpolated one): the limbs
// placed by the placement rule, then each through the IK (Eq. (2)) with its joint limits and
// against the self-collision scene (Sec. 3), legs first.
#include <Eigen/Geometry>
#include <array>
#include <optional>

#include "frame_stages.hpp"

namespace kinfilter {
namespace {

// Legs first: a limb yields to those placed before it (it is checked against them, and they
// not against it), and the tracker's knees are steadier than its hands, so a hand that meets a
// thigh moves rather than the knee.
constexpr std::array<Limb, kLimbCount> kPlacementOrder{Limb::leg_left, Limb::leg_right,
                                                       Limb::arm_left, Limb::arm_right};

}  // namespace

LimbSideAxes limb_side_axes(const SkeletonProfile& profile, const PositionsMatrix& p) {
  const TrunkAxes trunk = trunk_axes(profile, p);
  LimbSideAxes side_axes;
  for (const Limb limb : kLimbs) {
    const Vec3& right = is_arm(limb) ? trunk.chest_right : trunk.hips_right;
    SideAxes& f = side_axes.side[index_of(limb)];
    f.up = trunk.up;
    // Anatomical axes are right-handed: forward = up x right; the left side mirrors `out`.
    f.fwd = trunk.up.cross(right).normalized();
    f.out = is_left(limb) ? Vec3(-right) : right;
  }
  return side_axes;
}

void place_limbs(const SkeletonProfile& profile, const FilterConfig& config, const FilterModel& model,
                 Placement placement, const PositionsMatrix& gated, const Eigen::VectorXd& weight,
                 const Keyframe* previous, PositionsMatrix& out, std::vector<std::uint16_t>& flags,
                 std::array<double, kLimbCount * kAnglesPerLimb>& angles, SceneStorage& scenes) {
  const std::array<double, kBoneCount>& lengths = model.body.bone_lengths_m;
  const LimbSideAxes side_axes = limb_side_axes(profile, gated);
  std::array<std::array<Vec3, 3>, kLimbCount> chains;
  std::array<bool, kLimbCount> beyond_reach{};
  // `fit`: each limb's root as observed, and for each of its two bones the shares of the
  // correction its two joints take (in inverse proportion to their confidence).
  std::array<Vec3, kLimbCount> observed_roots;
  std::array<std::array<std::array<double, 2>, 2>, kLimbCount> shares{};
  for (const Limb limb : kLimbs) {
    const int l = index_of(limb);
    const LimbJoints& j = profile.limb(limb);
    const double l1 = lengths[2 * l];
    const double l2 = lengths[2 * l + 1];
    auto& x = chains[l];
    x = {gated.row(j.root).transpose(), gated.row(j.middle).transpose(),
         gated.row(j.end).transpose()};
    if (placement == Placement::fit) {
      // A target beyond reach is approached stretched along the line to it (Fig. 4d) before the
      // fit, so an object in the hand cannot drag the shoulder toward it.
      observed_roots[l] = x[0];
      const Vec3 reach = x[2] - x[0];
      beyond_reach[l] = reach.norm() > l1 + l2;
      if (beyond_reach[l]) x[2] = x[0] + reach * ((l1 + l2) / reach.norm());
      const double inverse[3] = {1.0 / weight[j.root], 1.0 / weight[j.middle], 1.0 / weight[j.end]};
      for (int bone = 0; bone < 2; ++bone) {
        const double sum = inverse[bone] + inverse[bone + 1];
        shares[l][bone] = {inverse[bone] / sum, inverse[bone + 1] / sum};
      }
    } else if (placement == Placement::angles) {
      // Forward kinematics of the tracker's joint angles (Sec. 3's model, Eq. (2)'s chain): each
      // joint moves only along its own bone. A bone the tracker collapsed onto a point keeps
      // the previous pose's direction, or hangs along -up.
      const auto direction = [&](const Vec3& from, const Vec3& to, int a, int b) {
        return unit_or_else(to - from, [&] {
          const Vec3 fallback =
              previous ? Vec3((previous->positions.row(b) - previous->positions.row(a)).transpose())
                       : Vec3(-side_axes.side[l].up);
          return unit_or(fallback, -side_axes.side[l].up);
        });
      };
      const Vec3 upper = direction(x[0], x[1], j.root, j.middle);
      const Vec3 lower = direction(x[1], x[2], j.middle, j.end);
      x[1] = x[0] + l1 * upper;
      x[2] = x[1] + l2 * lower;
    }
  }
  if (placement == Placement::fit) {
    // Weighted projection onto the two length constraints, in turn (Gauss-Seidel): each moves
    // its two joints along their line by their shares of the correction. The four limbs
    // go in step: each limb's chain of square roots and divisions waits on itself, and the
    // other limbs' fill those waits (one limb at a time, this loop was a fifth of a frame).
    const auto project = [&](int l, int bone) {
      auto& x = chains[l];
      const Vec3 d = x[bone + 1] - x[bone];
      const double n = d.norm();
      if (n < 1e-12) return;
      const Vec3 correction = (n - lengths[2 * l + bone]) / n * d;
      x[bone] += shares[l][bone][0] * correction;
      x[bone + 1] -= shares[l][bone][1] * correction;
    };
    for (int it = 0; it < config.fit_iterations; ++it) {
      for (int l = 0; l < kLimbCount; ++l) {
        project(l, 0);
        project(l, 1);
      }
    }
    // The root belongs to the trunk too: it takes at most its share of the correction.
    for (int l = 0; l < kLimbCount; ++l) {
      const Vec3 shift = chains[l][0] - observed_roots[l];
      if (shift.norm() > config.fit_max_root_shift_m) {
        chains[l][0] = observed_roots[l] + shift * (config.fit_max_root_shift_m / shift.norm());
      }
    }
  }

  // Self-collision (Sec. 3): the trunk and the limb roots are final from here on, so the scene
  // the IK checks against is the one of the output pose.
  // Only `fit` moves the roots.
  CollisionScene* scene = nullptr;
  PositionsMatrix& rooted = scenes.rooted;
  if (config.collision.enabled && placement == Placement::fit) {
    rooted = gated;
    for (const Limb limb : kLimbs) rooted.row(profile.limb(limb).root) = chains[index_of(limb)][0].transpose();
  }
  const PositionsMatrix& trunk = placement == Placement::fit ? rooted : gated;
  if (config.collision.enabled) scene = &scenes.make(model.collision, trunk);

  // One limb through the IK against the scene, then into it; false when it found no pose clear
  // of the limbs placed before it.
  const auto place = [&](Limb limb) {
    const int l = index_of(limb);
    const LimbJoints& j = profile.limb(limb);
    const double l1 = lengths[2 * l];
    const double l2 = lengths[2 * l + 1];
    const auto& x = chains[l];
    const auto write = [&](const Vec3& middle, const Vec3& end, const LimbAngles& a) {
      out.row(j.root) = x[0].transpose();
      out.row(j.middle) = middle.transpose();
      out.row(j.end) = end.transpose();
      angles[kAnglesPerLimb * l + 0] = a.elevation_plane_rad;
      angles[kAnglesPerLimb * l + 1] = a.elevation_rad;
      angles[kAnglesPerLimb * l + 2] = a.rotation_rad;
      angles[kAnglesPerLimb * l + 3] = a.flexion_rad;
    };
    if (placement == Placement::angles) {
      // The chain has the model's lengths: inside its limits and clear of the bodies placed so
      // far, it is the IK's own answer (its swivel angle is the preferred one, and no push-out
      // moves a hand that touches nothing), and the search and the push-outs are skipped.
      const LimbAngles a = limb_angles(side_axes.side[l], is_arm(limb), x[0], x[1], x[2]);
      if (within_limits(model.body.limits(limb), a) && !(scene && scene->limb_collides(limb, x[0], x[1], x[2]))) {
        if (scene) scene->place_limb(limb, x[0], x[1], x[2]);
        write(x[1], x[2], a);
        return true;
      }
    }
    LimbProblem problem;
    problem.root = x[0];
    problem.target = x[2];
    // Eq. (1) already put the previous model elbow in place of an unconfident one.
    problem.preferred_middle = x[1];
    if (previous) {
      const Vec3 previous_root = previous->positions.row(j.root).transpose();
      problem.previous_end_from_root = Vec3(previous->positions.row(j.end).transpose() - previous_root);
      problem.previous_middle_from_root =
          Vec3(previous->positions.row(j.middle).transpose() - previous_root);
    }
    problem.proximal_length_m = l1;
    problem.distal_length_m = l2;
    problem.axes = side_axes.side[l];
    problem.arm = is_arm(limb);
    problem.target_observed = (flags[j.end] & flag_observed) != 0;
    // What the collision predicate reads and writes, behind one reference: a std::function keeps
    // a callable of one pointer in place, where three would cost a heap allocation per limb.
    struct CollisionCheck {
      const CollisionScene* scene;
      Limb limb;
      double distal_length_m;
      bool collided;
    } check{scene, limb, l2, false};
    bool& collided = check.collided;
    ChainPredicate collision_free;
    EndPredicate blocked_end;
    if (scene) {
      if (is_arm(limb)) {
        // Fig. 4c: a hand or elbow the tracker put inside the head or trunk goes back out on the
        // side where it was in the previous valid pose.
        const PositionsMatrix* before = previous ? &previous->positions : nullptr;
        const auto previous_of = [&](int joint) {
          return previous ? std::optional<Vec3>(previous->positions.row(joint).transpose())
                          : std::nullopt;
        };
        collided |= scene->push_out_hand(limb, problem.target, *problem.preferred_middle, before,
                                         previous_of(j.end));
        collided |= scene->push_out(limb_segment(limb, 1), *problem.preferred_middle, before,
                                    previous_of(j.middle));
      }
      // A swivel angle or end-effector position that makes a segment penetrate is invalid.
      collision_free = [&check](const Vec3& root, const Vec3& middle, const Vec3& end) {
        if (!check.scene->limb_collides(check.limb, root, middle, end)) return true;
        check.collided = true;
        return false;
      };
      // An end effector where the hand meets a body for every swivel angle: the search there
      // could only fail, and would only record a collision, so once one is recorded it is
      // skipped (ELK's raised arm, lying down, passes the head on most of its way searches).
      blocked_end = [&check](const Vec3& end) {
        return check.collided && check.scene->end_collides(check.limb, end, check.distal_length_m);
      };
    }
    // Eq. (2): the end effector through the IK; the middle joint read off the model.
    const LimbSolution s = solve_limb(problem, model.body.limits(limb), collision_free, blocked_end);
    if (scene) scene->place_limb(limb, x[0], s.middle, s.end);
    if (collided) {
      flags[j.middle] |= flag_collision;
      flags[j.end] |= flag_collision;
    }
    write(s.middle, s.end, s.angles);
    if (s.out_of_reach || beyond_reach[l]) flags[j.end] |= flag_out_of_reach;
    if (s.limited) {
      flags[j.middle] |= flag_limited;
      flags[j.end] |= flag_limited;
    }
    return !s.rejected;
  };
  std::optional<Limb> hemmed_in;
  for (const Limb limb : kPlacementOrder) {
    if (!place(limb) && !hemmed_in) hemmed_in = limb;
  }
  // A limb that found no pose clear of those before it (a torn trunk: a hip the tracker threw
  // against the other thigh, whose leg, placed first, left this one no room) goes first in a
  // second pass, and the others yield to it instead. The flags are both passes': the frame
  // stays flagged `collision`.
  if (hemmed_in) {
    scene = &scenes.make(model.collision, trunk);
    place(*hemmed_in);
    for (const Limb limb : kPlacementOrder) {
      if (limb != *hemmed_in) place(limb);
    }
  }
}

void stage_placement(const FrameContext& c, StreamState&, FrameWork& w) {
  Keyframe& k = w.keyframe;
  k.positions = w.gated;
  place_limbs(c.profile, c.config, *c.model, c.config.placement, w.gated, w.weight, w.previous, k.positions, k.flags,
              k.angles, w.scenes);
}

}  // namespace kinfilter
