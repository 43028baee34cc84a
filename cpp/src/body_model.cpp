#include "kinfilter/body_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace kinfilter {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double deg(double d) { return d * kPi / 180.0; }

std::string describe(const char* owner, const char* field, double value, const char* range) {
  std::ostringstream s;
  s << owner << "." << field << " = " << value << ", expected " << range;
  return s.str();
}

}  // namespace

// Normal active ranges of motion of adults, American Academy of Orthopaedic Surgeons,
// "Joint Motion: Method of Measuring and Recording" (1965), reproduced in Greene & Heckman,
// "The Clinical Measurement of Joint Motion", AAOS 1994:
//   shoulder flexion 180, extension 60, abduction 180, adduction 50 (across the front),
//   horizontal adduction 135 and horizontal abduction (extension) 45 from the abducted position,
//   internal rotation 70, external rotation 90; elbow flexion 150.
//   hip flexion 120, extension 30, abduction 45, adduction 30, internal and external rotation 45;
//   knee flexion 135.
// The planes between the cardinal ones come from the horizontal ranges, which are measured at
// 90 degrees of elevation: the arm sweeps from plane -45 (horizontal extension) to plane 135
// (horizontal adduction) there.
LimbLimits default_arm_limits() {
  LimbLimits l;
  l.set_max_elevation_rad({
      {deg(-135), deg(50)},  // behind and across: as adduction behind the back
      {deg(-90), deg(60)},   // extension
      {deg(-45), deg(90)},   // horizontal extension 45, measured at 90 of elevation
      {deg(0), deg(180)},    // abduction
      {deg(90), deg(180)},   // flexion
      {deg(135), deg(90)},   // horizontal adduction 135, measured at 90 of elevation
      {deg(180), deg(50)},   // adduction across the front
  });
  l.max_internal_rotation_rad = deg(70);
  l.max_external_rotation_rad = deg(90);
  l.rotation_min_flexion_rad = deg(20);
  l.rotation_max_elevation_rad = deg(120);
  l.rotation_taper_rad = deg(20);
  l.max_flexion_rad = deg(150);
  l.margin_rad = deg(20);
  return l;
}

LimbLimits default_leg_limits() {
  LimbLimits l;
  l.set_max_elevation_rad({
      {deg(-90), deg(30)},  // extension
      {deg(0), deg(45)},    // abduction
      {deg(90), deg(120)},  // flexion
      {deg(180), deg(30)},  // adduction
  });
  l.max_internal_rotation_rad = deg(45);
  l.max_external_rotation_rad = deg(45);
  l.rotation_min_flexion_rad = deg(20);
  l.rotation_max_elevation_rad = deg(120);
  l.rotation_taper_rad = deg(20);
  l.max_flexion_rad = deg(135);
  l.margin_rad = deg(20);
  return l;
}

double LimbLimits::max_rotation_at(double elevation_rad, double flexion_rad, bool internal) const {
  const double limit = (internal ? max_internal_rotation_rad : max_external_rotation_rad) + margin_rad;
  const auto ramp = [this](double x) {
    return rotation_taper_rad > 0.0 ? std::clamp(x / rotation_taper_rad, 0.0, 1.0) : (x > 0.0 ? 1.0 : 0.0);
  };
  const double widening = std::max(ramp(rotation_min_flexion_rad + rotation_taper_rad - flexion_rad),
                                   ramp(elevation_rad - rotation_max_elevation_rad + rotation_taper_rad));
  return limit + widening * (kPi - limit);
}

void LimbLimits::set_max_elevation_rad(std::vector<std::pair<double, double>> nodes) {
  max_elevation_rad_ = std::move(nodes);
  whole_meridians_.clear();
  for (const auto& [plane, elevation] : max_elevation_rad_) {
    if (!(elevation < kPi - 1e-12)) whole_meridians_.emplace_back(std::cos(plane), std::sin(plane));
  }
}

double LimbLimits::max_elevation_at(double plane_rad) const {
  const auto& nodes = max_elevation_rad_;
  const std::size_t n = nodes.size();
  // Periodic linear interpolation between the node pair around the plane: the first node past
  // it and the one before, the last and the first (2 pi on) around +-pi. The IK asks this of
  // every candidate, so the pair is found by one pass over the planes, in increasing order.
  std::size_t next = 0;
  while (next < n && nodes[next].first <= plane_rad) ++next;
  const auto& a = nodes[(next + n - 1) % n];
  const auto& b = nodes[next % n];
  double lo = a.first, hi = b.first;
  if (next == 0) lo -= 2.0 * kPi;
  if (next == n) hi += 2.0 * kPi;
  const double s = hi > lo ? std::clamp((plane_rad - lo) / (hi - lo), 0.0, 1.0) : 0.0;
  return a.second + s * (b.second - a.second) + margin_rad;
}

bool LimbLimits::elevation_allowed(double plane_rad, double elevation_rad) const {
  if (elevation_rad <= max_elevation_at(plane_rad)) return true;
  if (whole_meridians_.empty()) return false;
  const double lift = std::sin(elevation_rad);
  return near_whole_meridian(lift * std::cos(plane_rad), lift * std::sin(plane_rad));
}

bool LimbLimits::elevation_allowed(double plane_rad, double elevation_rad, double out, double forward) const {
  return elevation_rad <= max_elevation_at(plane_rad) || near_whole_meridian(out, forward);
}

bool LimbLimits::near_whole_meridian(double out, double forward) const {
  // The margin in elevation alone fails near the pole overhead, where the plane of elevation is
  // ill-conditioned: an arm raised overhead and tilted 23 degrees toward the other shoulder (plane
  // 122, elevation 157: KERAAL ELK's left arm, lying down) is 12 degrees from the flexion
  // meridian the table allows whole, yet 22 degrees above the table's elevation in its own plane.
  // With h = (out, forward) = sin(elevation) (cos p, sin p), the direction's part across the
  // meridian's plane q, sin d = sin(elevation) |sin(p - q)| = |h x (cos q, sin q)|, is its
  // distance d on the sphere from the half great circle, where it projects onto that half
  // (h . (cos q, sin q) >= 0; beyond the pole lies the other half's).
  bool found_limit = false;
  double limit = 0.0;
  for (const auto& [c, s] : whole_meridians_) {
    if (out * c + forward * s < 0.0) continue;
    if (!found_limit) {
      limit = std::sin(margin_rad);
      found_limit = true;
    }
    if (std::abs(forward * c - out * s) <= limit) return true;
  }
  return false;
}

void LimbLimits::validate(const char* name) const {
  if (max_elevation_rad_.size() < 2) {
    throw std::invalid_argument(std::string(name) +
                                ".max_elevation_rad: expected at least 2 nodes, got " +
                                std::to_string(max_elevation_rad_.size()));
  }
  double previous = -kPi;
  for (std::size_t i = 0; i < max_elevation_rad_.size(); ++i) {
    const auto& [plane, elevation] = max_elevation_rad_[i];
    if (!(plane > previous) || !(plane <= kPi)) {
      throw std::invalid_argument(describe(name, "max_elevation_rad plane", plane,
                                           "strictly increasing planes in (-pi, pi]"));
    }
    if (!(elevation > 0.0 && elevation <= kPi)) {
      throw std::invalid_argument(
          describe(name, "max_elevation_rad elevation", elevation, "a value in (0, pi]"));
    }
    previous = plane;
  }
  const auto check = [name](const char* field, double v, double lo, double hi) {
    if (!(v >= lo && v <= hi)) {
      std::ostringstream range;
      range << "a value in [" << lo << ", " << hi << "]";
      throw std::invalid_argument(describe(name, field, v, range.str().c_str()));
    }
  };
  check("max_internal_rotation_rad", max_internal_rotation_rad, 0.0, kPi);
  check("max_external_rotation_rad", max_external_rotation_rad, 0.0, kPi);
  check("rotation_min_flexion_rad", rotation_min_flexion_rad, 0.0, kPi);
  check("rotation_max_elevation_rad", rotation_max_elevation_rad, 0.0, kPi);
  check("rotation_taper_rad", rotation_taper_rad, 0.0, kPi / 2);
  check("max_flexion_rad", max_flexion_rad, 0.0, kPi - 1e-3);
  check("margin_rad", margin_rad, 0.0, kPi / 2);
}

BodyModel BodyModel::from_lengths(const std::array<double, kBoneCount>& bone_lengths_m) {
  BodyModel m;
  m.bone_lengths_m = bone_lengths_m;
  m.arm_limits = default_arm_limits();
  m.leg_limits = default_leg_limits();
  m.validate();
  return m;
}

BodyModel BodyModel::from_height(double height_m) {
  if (!(height_m >= kMinHeight_m && height_m <= kMaxHeight_m)) {
    std::ostringstream range;
    range << "metres in [" << kMinHeight_m << ", " << kMaxHeight_m << "]";
    throw std::invalid_argument(describe("BodyModel", "height_m", height_m, range.str().c_str()));
  }
  std::array<double, kBoneCount> lengths{};
  for (int b = 0; b < kBoneCount; ++b) lengths[b] = height_m * ContiniRatios::of_bone(b);
  return from_lengths(lengths);
}

const LimbLimits& BodyModel::limits(Limb limb) const {
  // A Limb made from a number (Python's Limb(7), a cast) may name no limb.
  if (index_of(limb) < 0 || index_of(limb) >= kLimbCount) {
    throw std::out_of_range("limb = " + std::to_string(index_of(limb)) + ", expected an index in [0, " +
                            std::to_string(kLimbCount) + ")");
  }
  return is_arm(limb) ? arm_limits : leg_limits;
}

void BodyModel::check_bone_lengths(const std::array<double, kBoneCount>& bone_lengths_m) {
  for (int b = 0; b < kBoneCount; ++b) {
    const double v = bone_lengths_m[b];
    if (!(v >= min_bone_length_m && v <= max_bone_length_m)) {
      throw std::invalid_argument("bone_lengths_m['" + bone_names()[b] + "'] = " +
                                  std::to_string(v) + ", expected metres in [" +
                                  std::to_string(min_bone_length_m) + ", " +
                                  std::to_string(max_bone_length_m) + "]");
    }
  }
}

void TrunkReferences::validate() const {
  const auto check = [](const char* field, double value, double high) {
    if (!(value >= 0.0 && value <= high)) {
      std::ostringstream range;
      range << "a finite value in [0, " << high << "]";
      throw std::invalid_argument(describe("trunk_references", field, value, range.str().c_str()));
    }
  };
  const double unbounded = std::numeric_limits<double>::max();
  const char* const names[2][2] = {{"clavicle_left.offset_m (length)", "clavicle_left.weight"},
                                   {"clavicle_right.offset_m (length)", "clavicle_right.weight"}};
  for (int arm = 0; arm < 2; ++arm) {
    check(names[arm][1], clavicles[arm].weight, unbounded);
    check(names[arm][0], clavicles[arm].offset_m.norm(), kMaxTrunkReference_m);
  }
  check("girdle.weight", girdle.weight, unbounded);
  check("girdle.shoulders_from_pelvis_m", girdle.shoulders_from_pelvis_m, kMaxTrunkReference_m);
}

void BodyModel::validate() const {
  check_bone_lengths(bone_lengths_m);
  arm_limits.validate("arm_limits");
  leg_limits.validate("leg_limits");
  trunk_references.validate();
}

}  // namespace kinfilter
