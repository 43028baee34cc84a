#pragma once
/// @file stand_in.hpp
/// What stands in for a joint the confidence gate of Eq. (1) rejects.

#include <Eigen/Core>
#include <array>
#include <utility>

#include "kinfilter/config_fields.hpp"

namespace kinfilter {

/// How a joint below the confidence threshold is replaced.
enum class StandInMode {
  /// Eq. (1) as published: an end effector keeps its last observed position relative to the
  /// torso root, any other joint the model's previous one.
  hold,
  /// The model's previous position moving on with its recent velocity, which decays to rest;
  /// when the joint is observed again, the difference is blended away instead of jumped.
  predict,
};

template <>
struct enum_names<StandInMode> {
  static constexpr std::array<std::pair<const char*, StandInMode>, 2> values{
      {{"hold", StandInMode::hold}, {"predict", StandInMode::predict}}};
};

/// Settings of the stand-in; defaults are here and nowhere else.
struct StandInConfig {
  /// `hold` by default: on the KERAAL trials `predict` did worse (docs/evaluation.md, the ablation table).
  StandInMode mode = StandInMode::hold;
  double decay_s = 0.1;

  static auto fields() {
    using C = StandInConfig;
    return std::make_tuple(
        config_field("mode", &C::mode,
                     "\"hold\" (Eq. (1) as published) or \"predict\" (the model's recent motion, "
                     "decaying to rest, blended back to the observation)"),
        config_field("decay_s", &C::decay_s,
                     "time constant of a predicted joint's velocity decay and of the blend back "
                     "to the observation",
                     Range{0.01, 5.0, "seconds"}));
  }
  /// Throws std::invalid_argument naming the field, its value and the allowed range.
  void validate() const { validate_fields(*this, "config.stand_in"); }
};

/// Where a joint's stand-in starts: the model's last position of it before the gate rejected
/// it, relative to the torso root, that position's velocity, and its time.
struct StandInStart {
  Eigen::Vector3d from_root = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();
  double t_s = 0.0;
};

/// The stand-in's position relative to the torso root at `t_s`: the start's velocity decays as
/// exp(-t / decay_s), so the joint travels at most |velocity| * decay_s from the start, however
/// long the gate rejects it.
Eigen::Vector3d predict_from_root(const StandInStart& start, double t_s, double decay_s);

/// The share of a blend offset left after `dt_s`: exp(-dt_s / decay_s).
double blend_remaining(double dt_s, double decay_s);

}  // namespace kinfilter
