#include "kinfilter/limb_ik.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>

namespace kinfilter {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTiny = 1e-12;
constexpr double kInf = std::numeric_limits<double>::infinity();

// arc_tangent's nodes: atan(k / 8), k = 0..8. Between nodes, atan(a) = atan(c) + atan(t) with
// t = (a - c) / (1 + a c) and |t| <= 1/16, where atan's series to t^13 / 13 leaves out less than
// 1e-18 of t.
constexpr int kArcNodes = 8;
const std::array<double, kArcNodes + 1> kArcNodeAngles = [] {
  std::array<double, kArcNodes + 1> a{};
  for (int k = 0; k <= kArcNodes; ++k) a[k] = std::atan(static_cast<double>(k) / kArcNodes);
  return a;
}();

Vec3 any_perpendicular(const Vec3& n) {
  const Vec3 helper = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return n.cross(helper).normalized();
}

// limb_angles in steps, each as much as one test of within_limits needs: a swivel candidate that
// fails a limit skips the remaining atan2s. The elevation's test comes first, before the distal
// bone is read: on ELK about half the candidates fail a limit, nearly all of them that one.
struct AngleSteps {
  Vec3 u, f;  // proximal and distal bone directions in the side axes (f from with_distal)
  AngleSteps(const SideAxes& axes, const Vec3& root, const Vec3& middle)
      : u(axes.local(middle - root).normalized()) {}
  AngleSteps(const SideAxes& axes, const Vec3& root, const Vec3& middle, const Vec3& end)
      : AngleSteps(axes, root, middle) {
    with_distal(axes, middle, end);
  }
  void with_distal(const SideAxes& axes, const Vec3& middle, const Vec3& end) {
    f = axes.local(end - middle).normalized();
  }
  // atan2 forms keep full precision near 0 and pi, where acos loses half the digits.
  double flexion() const { return arc_tangent(u.cross(f).norm(), u.dot(f)); }
  // u is a unit vector: its components cannot overflow the sum of squares that hypot guards.
  double elevation() const { return arc_tangent(std::sqrt(u.x() * u.x() + u.z() * u.z()), -u.y()); }
  double elevation_plane() const { return arc_tangent(u.z(), u.x()); }
  // Axial rotation: the distal bone's direction about the proximal bone, measured from where the
  // neutral bend (forearm forward, shank backward) is carried by the shortest swing from
  // hanging (-up) to the bone's direction.
  double rotation(bool arm) const {
    const Vec3 down(0.0, -1.0, 0.0);
    const Vec3 neutral(0.0, 0.0, arm ? 1.0 : -1.0);
    Vec3 axis = down.cross(u);
    const double s = axis.norm();
    const double c = down.dot(u);
    Vec3 reference;
    if (s > kTiny) {
      axis /= s;
      reference = neutral * c + axis.cross(neutral) * s + axis * axis.dot(neutral) * (1.0 - c);
    } else {
      reference = c > 0 ? neutral : Vec3(-neutral);
    }
    const Vec3 f_perp = f - f.dot(u) * u;
    return arc_tangent(u.dot(reference.cross(f_perp)), reference.dot(f_perp));
  }
};

bool rotation_within(const LimbLimits& limits, const LimbAngles& a) {
  return a.rotation_rad <= limits.max_rotation_at(a.elevation_rad, a.flexion_rad, true) &&
         -a.rotation_rad <= limits.max_rotation_at(a.elevation_rad, a.flexion_rad, false);
}

// The angles of the chain when within_limits holds for them, else empty: within_limits' tests,
// the elevation's first, each angle computed when its test comes (the answer is the same in any
// order).
std::optional<LimbAngles> angles_within_limits(const LimbLimits& limits, const SideAxes& axes,
                                               bool arm, const Vec3& root, const Vec3& middle,
                                               const Vec3& end) {
  AngleSteps steps(axes, root, middle);
  LimbAngles a;
  a.elevation_rad = steps.elevation();
  a.elevation_plane_rad = steps.elevation_plane();
  if (!std::isfinite(a.elevation_rad) || !std::isfinite(a.elevation_plane_rad) ||
      !limits.elevation_allowed(a.elevation_plane_rad, a.elevation_rad, steps.u.x(), steps.u.z())) {
    return std::nullopt;
  }
  steps.with_distal(axes, middle, end);
  a.flexion_rad = steps.flexion();
  if (!std::isfinite(a.flexion_rad) || a.flexion_rad > limits.max_flexion_rad + 1e-9) return std::nullopt;
  a.rotation_rad = steps.rotation(arm);
  if (!std::isfinite(a.rotation_rad) || !rotation_within(limits, a)) return std::nullopt;
  return a;
}

// The swivel search: candidates every 5 degrees on each side of the preferred angle, then a
// bisection between the last rejected and the first accepted one, so the chosen elbow sits
// within 5 / 2^10 degrees of the nearest valid swivel angle.
constexpr int kSwivelSteps = 36;
constexpr double kSwivelStep = kPi / kSwivelSteps;
constexpr int kBisections = 10;
constexpr int kWayBisections = 8;

struct Circle {
  Vec3 center, b1, b2;
  double radius;
  Vec3 at(double phi) const { return at(std::cos(phi), std::sin(phi)); }
  // The point of swivel angle phi given as its cosine and sine.
  Vec3 at(double cos_phi, double sin_phi) const { return center + radius * (cos_phi * b1 + sin_phi * b2); }
};

struct Candidate {
  Vec3 middle;
  LimbAngles angles;
  bool limited;
};

class ChainSearch {
 public:
  ChainSearch(const LimbProblem& p, const LimbLimits& limits, const ChainPredicate& extra,
              const EndPredicate& blocked)
      : p_(p), limits_(limits), extra_(extra), blocked_(blocked) {}

  // The valid middle joint nearest the preferred one for an end effector at `end`, which must lie
  // within reach; empty when no swivel angle is valid.
  std::optional<Candidate> at(const Vec3& end, const std::optional<Vec3>& preferred) const {
    // Every candidate would fail the extra check: the answer is known without the scan, which
    // fails through all 73 candidates.
    if (blocked_ && blocked_(end)) return std::nullopt;
    const double l1 = p_.proximal_length_m;
    const double l2 = p_.distal_length_m;
    const Vec3 axis = end - p_.root;
    const double d = axis.norm();
    if (!(d > kTiny)) return std::nullopt;
    const Vec3 n = axis / d;
    // Law of cosines: the elbow lies on the circle of points at l1 from the root and l2 from
    // the end effector (the analytic two-bone solution, the paper's ref. [21]).
    const double along = (l1 * l1 - l2 * l2 + d * d) / (2.0 * d);
    Circle c{p_.root + along * n, any_perpendicular(n), Vec3::Zero(),
             std::sqrt(std::max(0.0, l1 * l1 - along * along))};
    c.b2 = n.cross(c.b1);

    // The preferred swivel direction on the circle: its candidate without the angle, which the
    // scan needs only when that candidate fails.
    const auto [cos_phi, sin_phi] = swivel_of(c, n, preferred);
    if (auto first = evaluate_at(c.at(cos_phi, sin_phi), end)) {
      return Candidate{first->middle, first->angles, false};
    }
    if (c.radius < 1e-9) return std::nullopt;  // a stretched limb has one configuration
    const double preferred_phi = arc_tangent(sin_phi, cos_phi);
    for (int k = 1; k <= kSwivelSteps; ++k) {
      for (const double sign : {1.0, -1.0}) {
        const double phi = preferred_phi + sign * k * kSwivelStep;
        if (auto found = evaluate(c, phi, end)) {
          double rejected = preferred_phi + sign * (k - 1) * kSwivelStep;
          double accepted = phi;
          Candidate best{found->middle, found->angles, true};
          for (int i = 0; i < kBisections; ++i) {
            const double mid = 0.5 * (rejected + accepted);
            if (auto m = evaluate(c, mid, end)) {
              accepted = mid;
              best = {m->middle, m->angles, true};
            } else {
              rejected = mid;
            }
          }
          return best;
        }
      }
    }
    return std::nullopt;
  }

 private:
  struct Evaluated {
    Vec3 middle;
    LimbAngles angles;
  };

  std::optional<Evaluated> evaluate(const Circle& c, double phi, const Vec3& end) const {
    return evaluate_at(c.at(phi), end);
  }

  std::optional<Evaluated> evaluate_at(const Vec3& middle, const Vec3& end) const {
    const std::optional<LimbAngles> a = angles_within_limits(limits_, p_.axes, p_.arm, p_.root, middle, end);
    if (!a) return std::nullopt;
    if (extra_ && !extra_(p_.root, middle, end)) return std::nullopt;
    return Evaluated{middle, *a};
  }

  // The preferred swivel angle as its (cosine, sine).
  std::pair<double, double> swivel_of(const Circle& c, const Vec3& n, const std::optional<Vec3>& preferred) const {
    // Candidate directions for the middle joint, best first: the preferred point, the previous
    // model middle joint, and the limb's neutral bend (elbow down, knee forward).
    const Vec3 neutral = -p_.axes.up + (p_.arm ? -0.3 : 0.3) * p_.axes.fwd;
    for (const Vec3& v : {preferred ? Vec3(*preferred - c.center) : Vec3::Zero(),
                          p_.previous_middle_from_root
                              ? Vec3(p_.root + *p_.previous_middle_from_root - c.center)
                              : Vec3::Zero(),
                          neutral}) {
      const Vec3 in_plane = v - v.dot(n) * n;
      if (in_plane.squaredNorm() > 1e-12) {
        const double x = in_plane.dot(c.b1), y = in_plane.dot(c.b2);
        const double r = std::sqrt(x * x + y * y);
        return {x / r, y / r};
      }
    }
    return {1.0, 0.0};
  }

  const LimbProblem& p_;
  const LimbLimits& limits_;
  const ChainPredicate& extra_;
  const EndPredicate& blocked_;
};

// The shell of end effectors solve_limb's last search tries: kShellDirections directions on a
// Fibonacci sphere (an even spread, whatever the limb's axes), each at kShellReaches reaches
// evenly spaced in [reach_min, reach_max]. Where a first leg placed hemmed the second in (the
// fuzz run's two such frames), about one end in ten of this shell had a valid swivel angle, and
// a shell of a sixth as many ends still found several.
constexpr int kShellDirections = 100;
constexpr int kShellReaches = 3;
constexpr int kShellEnds = kShellDirections * kShellReaches;

// `toward(goal_end, no middle)` to the ends of the shell around `root`, nearest `end` first: its
// answer for the first end where it has one.
template <typename Toward>
auto nearest_valid_on_shell(const Vec3& root, const Vec3& end, double reach_min, double reach_max,
                            const Toward& toward) -> decltype(toward(end, std::nullopt)) {
  std::array<std::pair<double, Vec3>, kShellEnds> ends;
  const double golden_angle = kPi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < kShellDirections; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / kShellDirections;
    const double r = std::sqrt(1.0 - z * z);
    const Vec3 direction(r * std::cos(i * golden_angle), r * std::sin(i * golden_angle), z);
    for (int k = 0; k < kShellReaches; ++k) {
      const double reach = reach_min + (reach_max - reach_min) * (k + 0.5) / kShellReaches;
      const Vec3 e = root + reach * direction;
      ends[kShellReaches * i + k] = {(e - end).squaredNorm(), e};
    }
  }
  std::sort(ends.begin(), ends.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [distance_sq, e] : ends) {
    if (auto found = toward(e, std::nullopt)) return found;
  }
  return std::nullopt;
}

}  // namespace

double arc_tangent(double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  // Zeros, infinities and NaNs keep std::atan2's conventions (signed zeros, +-pi, quadrants).
  if (!(ax < kInf && ay < kInf) || (ax == 0.0 && ay == 0.0)) return std::atan2(y, x);
  // The octant's ratio a in [0, 1], then its nearest node.
  const bool steep = ay > ax;
  const double a = steep ? ax / ay : ay / ax;
  const int k = static_cast<int>(a * kArcNodes + 0.5);
  const double c = static_cast<double>(k) / kArcNodes;
  const double t = (a - c) / (1.0 + a * c);
  const double s = t * t;
  const double series =
      t * (1.0 + s * (-1.0 / 3 + s * (1.0 / 5 + s * (-1.0 / 7 + s * (1.0 / 9 + s * (-1.0 / 11 + s / 13))))));
  double angle = kArcNodeAngles[k] + series;
  if (steep) angle = 0.5 * kPi - angle;
  if (x < 0.0) angle = kPi - angle;
  return std::copysign(angle, y);
}

TrunkAxes trunk_axes(const SkeletonProfile& k,
                     const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& p) {
  TrunkAxes t;
  t.up = unit_or(p.row(k.neck).transpose() - p.row(k.pelvis).transpose(), Vec3::UnitY());
  const auto lateral = [&](int left, int right) {
    const Vec3 r = p.row(right).transpose() - p.row(left).transpose();
    return Vec3(r - r.dot(t.up) * t.up);
  };
  const Vec3 chest = lateral(k.limb(Limb::arm_left).root, k.limb(Limb::arm_right).root);
  const Vec3 hips = lateral(k.limb(Limb::leg_left).root, k.limb(Limb::leg_right).root);
  // Each fallback made only when it is taken: the filter asks for these axes some ten times a
  // axes.
  const auto across_up = [&] {
    return unit_or_else(t.up.cross(Vec3::UnitZ()), [&] { return Vec3(t.up.cross(Vec3::UnitX()).normalized()); });
  };
  t.chest_right = unit_or_else(chest, [&] { return unit_or_else(hips, across_up); });
  t.hips_right = unit_or(hips, t.chest_right);
  t.hips_apart = hips.norm() >= kMinHipWidth_m;
  return t;
}

LimbAngles limb_angles(const SideAxes& axes, bool arm, const Vec3& root, const Vec3& middle,
                       const Vec3& end) {
  const AngleSteps steps(axes, root, middle, end);
  LimbAngles a;
  a.elevation_rad = steps.elevation();
  a.elevation_plane_rad = steps.elevation_plane();
  a.flexion_rad = steps.flexion();
  a.rotation_rad = steps.rotation(arm);
  return a;
}

bool within_limits(const LimbLimits& limits, const LimbAngles& a) {
  if (!(std::isfinite(a.elevation_plane_rad) && std::isfinite(a.elevation_rad) &&
        std::isfinite(a.rotation_rad) && std::isfinite(a.flexion_rad))) {
    return false;
  }
  if (a.flexion_rad > limits.max_flexion_rad + 1e-9) return false;
  if (!limits.elevation_allowed(a.elevation_plane_rad, a.elevation_rad)) return false;
  return rotation_within(limits, a);
}

LimbSolution solve_limb(const LimbProblem& p, const LimbLimits& limits,
                        const ChainPredicate& extra_check, const EndPredicate& blocked_end) {
  const double l1 = p.proximal_length_m;
  const double l2 = p.distal_length_m;
  LimbSolution out;

  // Reach: stretched at most, and no tighter than the middle joint's flexion limit allows.
  const double reach_max = l1 + l2;
  const double reach_min =
      std::sqrt(std::max(0.0, l1 * l1 + l2 * l2 - 2.0 * l1 * l2 * std::cos(kPi - limits.max_flexion_rad)));
  Vec3 to_target = p.target - p.root;
  double distance = to_target.norm();
  Vec3 direction;
  if (distance > kTiny) {
    direction = to_target / distance;
  } else if (p.previous_end_from_root && p.previous_end_from_root->norm() > kTiny) {
    direction = p.previous_end_from_root->normalized();
  } else {
    direction = -p.axes.up;
  }
  if (distance > reach_max) {
    // Fig. 4d: an unreachable target is approached with the limb stretched along the line to it.
    distance = reach_max;
    out.out_of_reach = true;
  } else if (distance < reach_min) {
    distance = reach_min;
    out.limited = true;
  }
  const Vec3 end = p.root + distance * direction;

  const ChainSearch search(p, limits, extra_check, blocked_end);
  if (auto found = search.at(end, p.preferred_middle)) {
    out.middle = found->middle;
    out.end = end;
    out.angles = found->angles;
    out.limited = out.limited || found->limited;
    return out;
  }

  // No swivel angle is valid here: move the end effector toward a valid pose, to the nearest point
  // of the way there where a valid configuration exists (Sec. 3). The way turns the direction
  // and scales the reach, so it never passes through the root. First toward the previous valid
  // pose; then toward the valid end effector nearest the target; then toward the limb hanging
  // stretched along the trunk (inside every limit table).
  out.limited = true;
  const auto toward = [&](const Vec3& goal_end, const std::optional<Vec3>& goal_middle)
      -> std::optional<std::pair<Candidate, Vec3>> {
    const Vec3 from = end - p.root;
    const Vec3 to = goal_end - p.root;
    if (to.norm() < kTiny) return std::nullopt;
    const Eigen::Quaterniond turn = Eigen::Quaterniond::FromTwoVectors(from, to);
    const auto point = [&](double s) {
      const Vec3 direction = Eigen::Quaterniond::Identity().slerp(s, turn) * from.normalized();
      const double reach = std::clamp((1.0 - s) * from.norm() + s * to.norm(), reach_min, reach_max);
      std::optional<Vec3> middle = p.preferred_middle;
      if (middle && goal_middle) middle = (1.0 - s) * *middle + s * *goal_middle;
      return std::make_pair(Vec3(p.root + reach * direction), middle);
    };
    const auto [last_end, last_middle] = point(1.0);
    auto valid = search.at(last_end, last_middle);
    if (!valid) return std::nullopt;
    double rejected = 0.0;
    double accepted = 1.0;
    std::pair<Candidate, Vec3> best{*valid, last_end};
    // Each step may scan every swivel candidate; 8 steps put the end effector within 1/256 of
    // the way from the boundary of the valid region.
    for (int i = 0; i < kWayBisections; ++i) {
      const double s = 0.5 * (rejected + accepted);
      const auto [e, m] = point(s);
      if (auto c = search.at(e, m)) {
        accepted = s;
        best = {*c, e};
      } else {
        rejected = s;
      }
    }
    return best;
  };
  std::optional<std::pair<Candidate, Vec3>> moved;
  if (p.previous_end_from_root) {
    const std::optional<Vec3> previous_middle =
        p.previous_middle_from_root ? std::optional<Vec3>(p.root + *p.previous_middle_from_root)
                                    : std::nullopt;
    moved = toward(p.root + *p.previous_end_from_root, previous_middle);
  }
  // Where the way back fails too, Eq. (2) still asks for the end effector as near its target as
  // the model allows: the ends spread over the limb's whole reach, nearest the target first, each
  // with its swivel scan, until one is valid, then the way toward it. Hanging comes after: the
  // boundary on its way can lie far from the target, below whatever blocks the way down. Up to
  // kShellEnds scans, only in frames with no way back.
  if (!moved && p.target_observed) moved = nearest_valid_on_shell(p.root, end, reach_min, reach_max, toward);
  if (!moved) moved = toward(p.root - reach_max * p.axes.up, p.root - l1 * p.axes.up);
  const auto moved_to = [&](const std::pair<Candidate, Vec3>& found) {
    out.middle = found.first.middle;
    out.end = found.second;
    out.angles = found.first.angles;
    return out;
  };
  if (moved) return moved_to(*moved);
  // Last resort: the limb hangs stretched along the trunk, elevation 0, flexion 0 (inside every
  // limit table). Where the extra check rejects that: of the stretched poses raised sideways,
  // forward, backward or across in 30 degree steps, the one inside the limits that passes and
  // comes nearest the target.
  const auto stretched = [&](double elevation_rad, const Vec3& plane) {
    const Vec3 direction = -std::cos(elevation_rad) * p.axes.up + std::sin(elevation_rad) * plane;
    out.middle = p.root + l1 * direction;
    out.end = out.middle + l2 * direction;
    out.angles = limb_angles(p.axes, p.arm, p.root, out.middle, out.end);
  };
  stretched(0.0, p.axes.out);
  if (!extra_check || extra_check(p.root, out.middle, out.end)) return out;
  std::optional<LimbSolution> nearest;
  for (const Vec3& plane : {p.axes.out, p.axes.fwd, Vec3(-p.axes.fwd), Vec3(-p.axes.out)}) {
    for (int step = 1; step <= 6; ++step) {
      stretched(step * kPi / 6.0, plane);
      if (within_limits(limits, out.angles) && extra_check(p.root, out.middle, out.end) &&
          (!nearest || (out.end - end).norm() < (nearest->end - end).norm())) {
        nearest = out;
      }
    }
  }
  if (nearest) return *nearest;
  // None of those is valid either (a knee crossed behind the other leg, or a torn trunk whose
  // first leg placed fills the second's way down), yet valid poses may remain elsewhere.
  if (!p.target_observed) {
    if (const auto found = nearest_valid_on_shell(p.root, end, reach_min, reach_max, toward)) return moved_to(*found);
  }
  stretched(0.0, p.axes.out);
  out.rejected = true;
  return out;
}

}  // namespace kinfilter
