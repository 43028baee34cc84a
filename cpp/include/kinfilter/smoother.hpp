#pragma once
/// @file smoother.hpp
/// Fixed-lag smoothing of keyframes inside the delay the cubic spline already costs.
///
/// At the input rate the spline of Algorithm 1 (lines 7-11) only delays each pose by two frames.
/// Those two frames of look-ahead, with the frames before, give a local quadratic fit through
/// the keyframes (a Savitzky-Golay filter for uneven timestamps), evaluated at the keyframe's own
/// time: zero lag for motion up to constant acceleration, and no delay beyond the spline's. The
/// fit is of the model's coordinates (the trunk's joints, and each limb bone's direction laid at
/// its length), and the fitted pose goes through the limits and self-collision again, so the
/// output stays exactly valid.

#include <vector>

#include "kinfilter/config_fields.hpp"

namespace kinfilter {

/// Settings of the fixed-lag smoother; defaults are here and nowhere else.
struct SmootherConfig {
  double span_s = 0.3;

  static auto fields() {
    using C = SmootherConfig;
    return std::make_tuple(config_field(
        "span_s", &C::span_s,
        "past span of the local quadratic fit through the keyframes, whose look-ahead is the "
        "interpolation's delay (0: off, keyframes output as solved)",
        Range{0.0, 2.0, "seconds", false, " (0: off)"}));
  }
  bool enabled() const { return span_s > 0.0; }
  /// Throws std::invalid_argument naming the field, its value and the allowed range.
  void validate() const { validate_fields(*this, "config.smoother"); }
};

/// Weights w (one per sample) such that sum_i w_i x(t_i) is the value at `t_eval_s` of the
/// local quadratic fit through samples at `t_s` (any order), each weighted by the tricube kernel
/// of its distance from `t_eval_s` over the farthest sample's. Falls to a line or a constant
/// when there are too few samples. The weights sum to 1. `t_s` must not be empty. Written to
/// `weights` (the caller's storage: the smoother asks for them every frame).
void local_quadratic_weights(const std::vector<double>& t_s, double t_eval_s, std::vector<double>& weights);

}  // namespace kinfilter
