#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "kinfilter/limb_ik.hpp"

using namespace kinfilter;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInfinity = std::numeric_limits<double>::infinity();
// Lengths are produced by two square roots of well-scaled numbers: 1e-9 m is far above their
// rounding and far below anything physical.
constexpr double kLengthTolerance_m = 1e-9;

LimbProblem right_arm(const Vec3& target, std::optional<Vec3> elbow = std::nullopt) {
  LimbProblem p;
  p.root = Vec3(0.2, 1.4, 0.0);
  p.target = target;
  p.preferred_middle = elbow;
  p.proximal_length_m = 0.30;
  p.distal_length_m = 0.25;
  p.arm = true;
  return p;  // side axes: out +x, up +y, forward +z
}

}  // namespace

TEST(ArcTangent, AgreesWithAtan2WithinTwoUlpAndExactlyAtItsSpecialValues) {
  std::mt19937_64 rng(15);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-30, 30);
  // |a - b| in units in the last place of b.
  const auto ulps = [](double a, double b) {
    return std::abs(a - b) / (std::nextafter(std::abs(b), kInfinity) - std::abs(b));
  };
  double worst = 0.0;
  for (int i = 0; i < 1000000; ++i) {
    // Both scales, and ratios from 1e-18 to 1e18: every octant and node of the reduction.
    const double y = std::ldexp(unit(rng), exponent(rng));
    const double x = std::ldexp(unit(rng), exponent(rng));
    worst = std::max(worst, ulps(arc_tangent(y, x), std::atan2(y, x)));
  }
  EXPECT_LE(worst, 2.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const double y : {0.0, -0.0, 1.0, -1.0, kInfinity, -kInfinity}) {
    for (const double x : {0.0, -0.0, 1.0, -1.0, kInfinity, -kInfinity}) {
      EXPECT_EQ(arc_tangent(y, x), std::atan2(y, x)) << "y " << y << " x " << x;
      EXPECT_EQ(std::signbit(arc_tangent(y, x)), std::signbit(std::atan2(y, x))) << "y " << y << " x " << x;
    }
  }
  EXPECT_TRUE(std::isnan(arc_tangent(nan, 1.0)));
  EXPECT_TRUE(std::isnan(arc_tangent(1.0, nan)));
  // The ends of the range are atan2's: pi on the negative x axis, never beyond.
  EXPECT_EQ(arc_tangent(1e-300, -1.0), std::atan2(1e-300, -1.0));
  EXPECT_LE(arc_tangent(1e-17, -1.0), kPi);
}

TEST(LimbLimits, MaxElevationInterpolatesBetweenNodesAndAcrossPlusMinusPi) {
  LimbLimits l;
  l.margin_rad = 0.1;
  l.set_max_elevation_rad({{-2.0, 1.0}, {0.0, 2.0}, {2.5, 3.0}});
  // At the nodes, between them, and on the segment from the last node to the first, 2 pi on,
  // from either side of +-pi.
  EXPECT_NEAR(l.max_elevation_at(-2.0), 1.1, 1e-12);
  EXPECT_NEAR(l.max_elevation_at(0.0), 2.1, 1e-12);
  EXPECT_NEAR(l.max_elevation_at(2.5), 3.1, 1e-12);
  EXPECT_NEAR(l.max_elevation_at(-1.0), 1.6, 1e-12);
  EXPECT_NEAR(l.max_elevation_at(1.25), 2.6, 1e-12);
  const double wrap = 2.0 * kPi - 4.5;  // from 2.5 to -2.0 + 2 pi
  for (const double plane : {2.9, kPi, -kPi, -2.5}) {
    const double from_last = plane >= 2.5 ? plane - 2.5 : plane + 2.0 * kPi - 2.5;
    EXPECT_NEAR(l.max_elevation_at(plane), 3.0 + (from_last / wrap) * (1.0 - 3.0) + 0.1, 1e-12) << plane;
  }
}

TEST(LimbAngles, CardinalPosesHaveTheirTextbookAngles) {
  const SideAxes f;
  const Vec3 s(0, 0, 0);
  struct Case {
    const char* name;
    Vec3 elbow, wrist;
    double plane_deg, elevation_deg, rotation_deg, flexion_deg;
  };
  const Case cases[] = {
      {"hanging, forearm forward", {0, -0.3, 0}, {0, -0.3, 0.25}, 0, 0, 0, 90},
      {"hanging, forearm across the belly", {0, -0.3, 0}, {-0.25, -0.3, 0}, 0, 0, 90, 90},
      {"abducted 90, forearm up (external 90)", {0.3, 0, 0}, {0.3, 0.25, 0}, 0, 90, -90, 90},
      {"flexed 90, straight", {0, 0, 0.3}, {0, 0, 0.55}, 90, 90, 0, 0},
      {"extended 45, straight", {0, -0.3, -0.3}, {0, -0.6, -0.6}, -90, 45, 0, 0},
  };
  for (const Case& c : cases) {
    const LimbAngles a = limb_angles(f, true, s, c.elbow, c.wrist);
    const double tol = 1e-9;
    EXPECT_NEAR(a.elevation_rad * 180 / kPi, c.elevation_deg, tol) << c.name;
    if (c.elevation_deg > 0) EXPECT_NEAR(a.elevation_plane_rad * 180 / kPi, c.plane_deg, tol) << c.name;
    if (c.flexion_deg > 0) EXPECT_NEAR(a.rotation_rad * 180 / kPi, c.rotation_deg, tol) << c.name;
    EXPECT_NEAR(a.flexion_rad * 180 / kPi, c.flexion_deg, tol) << c.name;
  }
}

TEST(SolveLimb, ReachableTargetIsMetWithExactLengthsAndTheNearestElbow) {
  const LimbLimits limits = default_arm_limits();
  const Vec3 target(0.25, 1.0, 0.2);
  const Vec3 observed_elbow(0.3, 1.15, -0.05);
  const LimbSolution s = solve_limb(right_arm(target, observed_elbow), limits);
  EXPECT_FALSE(s.out_of_reach);
  EXPECT_FALSE(s.limited);
  EXPECT_NEAR((s.end - target).norm(), 0.0, kLengthTolerance_m);
  EXPECT_NEAR((s.middle - Vec3(0.2, 1.4, 0.0)).norm(), 0.30, kLengthTolerance_m);
  EXPECT_NEAR((s.end - s.middle).norm(), 0.25, kLengthTolerance_m);
  // No other point of the IK circle is nearer the observed elbow.
  const LimbProblem p = right_arm(target, observed_elbow);
  const Vec3 n = (target - p.root).normalized();
  const double d = (target - p.root).norm();
  const double along = (0.09 - 0.0625 + d * d) / (2 * d);
  const Vec3 centre = p.root + along * n;
  const double radius = std::sqrt(0.09 - along * along);
  Vec3 b1 = n.cross(Vec3::UnitX()).normalized();
  const Vec3 b2 = n.cross(b1);
  for (int i = 0; i < 360; ++i) {
    const Vec3 e = centre + radius * (std::cos(i * kPi / 180) * b1 + std::sin(i * kPi / 180) * b2);
    if (within_limits(limits, limb_angles(p.axes, true, p.root, e, target))) {
      EXPECT_LE((s.middle - observed_elbow).norm(), (e - observed_elbow).norm() + 1e-12);
    }
  }
}

TEST(SolveLimb, UnreachableTargetStretchesTheArmAlongTheLineToIt) {
  const Vec3 target(0.9, 1.0, 0.5);  // Fig. 4d: an object in the hand puts it 1 m away
  const LimbProblem p = right_arm(target);
  const LimbSolution s = solve_limb(p, default_arm_limits());
  EXPECT_TRUE(s.out_of_reach);
  const Vec3 dir = (target - p.root).normalized();
  EXPECT_NEAR((s.end - (p.root + 0.55 * dir)).norm(), 0.0, kLengthTolerance_m);
  EXPECT_NEAR((s.middle - (p.root + 0.30 * dir)).norm(), 0.0, 1e-6);
}

TEST(SolveLimb, BackwardElbowIsReplacedByAnotherSwivelAngle) {
  // Hand in front of the belly with the observed elbow pointing forward and in: the elbow bent
  // backwards (internal rotation far past the limit).
  const Vec3 target(0.05, 1.05, 0.25);
  const Vec3 wrong_elbow(0.05, 1.3, 0.35);
  const LimbLimits limits = default_arm_limits();
  const LimbProblem p = right_arm(target, wrong_elbow);
  const LimbAngles raw = limb_angles(p.axes, true, p.root, wrong_elbow, target);
  ASSERT_FALSE(within_limits(limits, raw));
  const LimbSolution s = solve_limb(p, limits);
  EXPECT_TRUE(s.limited);
  EXPECT_TRUE(within_limits(limits, s.angles));
  EXPECT_NEAR((s.end - target).norm(), 0.0, kLengthTolerance_m);
}

TEST(SolveLimb, RandomProblemsAlwaysGiveValidExactChains) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.8, 0.8);
  const LimbLimits limits = default_arm_limits();
  for (int i = 0; i < 5000; ++i) {
    const Vec3 root(0.2, 1.4, 0.0);
    LimbProblem p = right_arm(root + Vec3(u(rng), u(rng), u(rng)), root + Vec3(u(rng), u(rng), u(rng)) * 0.5);
    if (i % 2) p.previous_end_from_root = Vec3(0.05, -0.5, 0.1);
    const LimbSolution s = solve_limb(p, limits);
    ASSERT_NEAR((s.middle - p.root).norm(), 0.30, kLengthTolerance_m) << i;
    ASSERT_NEAR((s.end - s.middle).norm(), 0.25, kLengthTolerance_m) << i;
    ASSERT_TRUE(within_limits(limits, s.angles)) << i;
  }
}

TEST(WithinLimits, NonFiniteAnglesAreNeverValid) {
  LimbAngles a;
  a.rotation_rad = std::nan("");
  EXPECT_FALSE(within_limits(default_arm_limits(), a));
}

TEST(SolveLimb, WithoutHistoryAnInvalidTargetMovesTheHandNotTheWholeArm) {
  // 0.56 m straight behind the shoulder at its height: pure extension of 90 degrees, past the
  // limit; nothing to fall back to. The hand must end up near the target, not hanging.
  const Vec3 root(0.2, 1.4, 0.0);
  const Vec3 target = root + Vec3(0.0, 0.0, -0.56);
  const LimbSolution s = solve_limb(right_arm(target), default_arm_limits());
  EXPECT_TRUE(s.limited);
  EXPECT_TRUE(within_limits(default_arm_limits(), s.angles));
  const Vec3 hanging = root + Vec3(0.0, -0.55, 0.0);
  EXPECT_LT((s.end - target).norm(), 0.5 * (hanging - target).norm());
  EXPECT_NEAR((s.middle - root).norm(), 0.30, kLengthTolerance_m);
  EXPECT_NEAR((s.end - s.middle).norm(), 0.25, kLengthTolerance_m);
}

TEST(SolveLimb, WhereEveryFallbackPoseIsRejectedAValidPoseElsewhereIsFound) {
  // The extra check (a stand-in for the self-collision) allows only a hand within 10 cm of a
  // point in front of the hip, 41.5 cm from the shoulder: it rejects the target out to the side,
  // the hanging arm and every stretched pose (their hands lie 55 cm from the shoulder), as a
  // first leg placed can hem in the second. The arm must take a valid pose there, nearer the
  // target than that point, and not hang through what the check rejects.
  const Vec3 root(0.2, 1.4, 0.0);
  const Vec3 allowed = root + Vec3(0.1, -0.35, 0.2);
  const Vec3 target = root + Vec3(0.35, -0.3, 0.0);
  const ChainPredicate check = [&](const Vec3&, const Vec3&, const Vec3& end) {
    return (end - allowed).norm() < 0.1;
  };
  const LimbSolution s = solve_limb(right_arm(target), default_arm_limits(), check);
  EXPECT_TRUE(s.limited);
  EXPECT_TRUE(check(root, s.middle, s.end));
  EXPECT_TRUE(within_limits(default_arm_limits(), s.angles));
  EXPECT_LT((s.end - target).norm(), (allowed - target).norm());
  EXPECT_NEAR((s.middle - root).norm(), 0.30, kLengthTolerance_m);
  EXPECT_NEAR((s.end - s.middle).norm(), 0.25, kLengthTolerance_m);
}

TEST(SolveLimb, WithNoWayBackTheValidPoseNearestTheTargetComesBeforeTheWayDown) {
  // The extra check rejects a hand within 4 cm of the target, held out to the side, and a band
  // of elevations below it (15 to 75 degrees), as a body in the arm's way down would: with no
  // previous pose to go back to, the arm must stay near the target, not slide down the band's
  // far side toward hanging, half a metre away.
  const Vec3 root(0.2, 1.4, 0.0);
  const Vec3 target = root + Vec3(0.5, 0.0, 0.0);
  const ChainPredicate check = [&](const Vec3&, const Vec3&, const Vec3& end) {
    const Vec3 d = (end - root).normalized();
    const double elevation = std::acos(std::clamp(-d.y(), -1.0, 1.0));
    const bool in_band = elevation > 15.0 * kPi / 180.0 && elevation < 75.0 * kPi / 180.0;
    return (end - target).norm() > 0.04 && !in_band;
  };
  LimbProblem p = right_arm(target);
  p.target_observed = true;
  const LimbSolution s = solve_limb(p, default_arm_limits(), check);
  EXPECT_TRUE(s.limited);
  EXPECT_TRUE(check(root, s.middle, s.end));
  EXPECT_TRUE(within_limits(default_arm_limits(), s.angles));
  EXPECT_LT((s.end - target).norm(), 0.1);
  EXPECT_NEAR((s.middle - root).norm(), 0.30, kLengthTolerance_m);
  EXPECT_NEAR((s.end - s.middle).norm(), 0.25, kLengthTolerance_m);
}

TEST(SolveLimb, AWristBehindTheShoulderCannotSlipPastTheRotationLimit) {
  // A reviewer's case: the swivel search found an arm raised up and back at 120.0006 degrees of
  // elevation with 96.6 degrees of internal rotation, just past the old hard edge.
  const Vec3 root(0.2, 1.4, 0.0);
  LimbProblem p = right_arm(root + Vec3(0.0, 0.0, -0.30));
  const LimbLimits limits = default_arm_limits();
  const LimbSolution s = solve_limb(p, limits);
  EXPECT_LE(s.angles.rotation_rad, limits.max_rotation_at(s.angles.elevation_rad, s.angles.flexion_rad, true));
  EXPECT_LE(s.angles.elevation_rad, limits.max_elevation_at(s.angles.elevation_plane_rad) + 1e-12);
}

TEST(LimbLimits, RotationLimitWidensContinuously) {
  const LimbLimits l = default_arm_limits();
  const double full = l.max_internal_rotation_rad + l.margin_rad;
  EXPECT_DOUBLE_EQ(l.max_rotation_at(1.0, 1.5, true), full);
  EXPECT_DOUBLE_EQ(l.max_rotation_at(l.rotation_max_elevation_rad, 1.5, true), kPi);
  EXPECT_DOUBLE_EQ(l.max_rotation_at(1.0, l.rotation_min_flexion_rad, true), kPi);
  const double mid = l.max_rotation_at(l.rotation_max_elevation_rad - 0.5 * l.rotation_taper_rad, 1.5, true);
  EXPECT_NEAR(mid, 0.5 * (full + kPi), 1e-12);
}

TEST(LimbLimits, TheMarginNearThePoleIsAnAngleOnTheSphere) {
  const LimbLimits l = default_arm_limits();
  const auto deg = [](double d) { return d * kPi / 180.0; };
  // KERAAL ELK's left arm, lying down: overhead, tilted 23 degrees toward the other shoulder. In
  // its own plane the table allows 135 degrees with the margin; the direction is 12 degrees from
  // the flexion meridian, which the table allows whole.
  EXPECT_GT(deg(157), l.max_elevation_at(deg(122)));
  EXPECT_TRUE(l.elevation_allowed(deg(122), deg(157)));
  LimbAngles a{deg(122), deg(157), 0.0, deg(70)};
  EXPECT_TRUE(within_limits(l, a));
  // Farther from the pole and across, beyond the margin of every allowed direction: plane 150,
  // elevation 130 is 42 degrees from the flexion meridian and 33 above the table in its plane.
  EXPECT_FALSE(l.elevation_allowed(deg(150), deg(130)));
  // Across the front at shoulder height, far from any meridian reaching overhead.
  EXPECT_FALSE(l.elevation_allowed(deg(180), deg(100)));
  // Below the table, as before.
  EXPECT_TRUE(l.elevation_allowed(deg(122), deg(130)));
}

TEST(LimbLimits, ThePoleTestIsTheSphericalDistanceEverywhere) {
  // The definition, sine and cosine of every node's difference: elevation_allowed reads the
  // cosine's sign off the angle where it is clear, and must agree with it on every plane,
  // those beyond +-pi and those a hair from the quarter turns included.
  const LimbLimits l = default_arm_limits();
  const auto reference = [&](double plane, double elevation) {
    if (elevation <= l.max_elevation_at(plane)) return true;
    for (const auto& [q, e] : l.max_elevation_rad()) {
      const double apart = plane - q;
      if (e >= kPi - 1e-12 && std::cos(apart) >= 0.0 &&
          std::sin(elevation) * std::abs(std::sin(apart)) <= std::sin(l.margin_rad)) {
        return true;
      }
    }
    return false;
  };
  std::vector<double> planes;
  for (int i = -1500; i <= 1500; ++i) planes.push_back(i * 3.0 * kPi / 1500.0);
  for (const double quarter : {0.5 * kPi, 1.5 * kPi, 2.5 * kPi}) {
    for (const double sign : {1.0, -1.0}) {
      for (const double off : {0.0, 1e-12, -1e-12, 1e-9, -1e-9, 2e-9, -2e-9}) {
        planes.push_back(sign * (quarter + off));
        planes.push_back(sign * (quarter + off) + 0.5 * kPi);  // the flexion node's quarter turns
      }
    }
  }
  int allowed = 0, checked = 0;
  for (const double plane : planes) {
    for (int j = 0; j <= 90; ++j) {
      const double elevation = j * kPi / 90.0;
      const bool expected = reference(plane, elevation);
      EXPECT_EQ(l.elevation_allowed(plane, elevation), expected) << plane << " " << elevation;
      allowed += expected;
      ++checked;
    }
  }
  // Both answers are common on the grid.
  EXPECT_GT(allowed, checked / 4);
  EXPECT_LT(allowed, 3 * checked / 4);
}

// The meridians allowed whole are the nodes' own: new nodes bring theirs and drop the old ones.
TEST(LimbLimits, NewNodesBringTheirOwnWholeMeridians) {
  const auto deg = [](double d) { return d * kPi / 180.0; };
  LimbLimits l = default_arm_limits();
  ASSERT_TRUE(l.elevation_allowed(deg(122), deg(157)));  // near the flexion meridian, allowed whole
  l.set_max_elevation_rad({{deg(-90), deg(60)}, {deg(0), deg(180)}, {deg(90), deg(120)}, {deg(180), deg(50)}});
  EXPECT_FALSE(l.elevation_allowed(deg(122), deg(157)));  // flexion now stops at 120 + the margin
  EXPECT_TRUE(l.elevation_allowed(deg(60), deg(175)));    // near the abduction meridian, still whole
  l.set_max_elevation_rad({{deg(-90), deg(60)}, {deg(0), deg(120)}, {deg(90), deg(180)}, {deg(180), deg(50)}});
  EXPECT_TRUE(l.elevation_allowed(deg(122), deg(157)));
  EXPECT_FALSE(l.elevation_allowed(deg(-30), deg(170)));
}
