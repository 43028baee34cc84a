// Eq. (1), the confidence gate: a joint whose confidence (the tracker's times the model's trust)
// is below the threshold is replaced, relative to the torso root, by a stand-in: `hold` as
// published (an end effector its previous observed value, any other joint the model's previous
// value), or `predict` (the model's recent motion, decaying to rest, blended back to the
// observation without a jump).
#include <algorithm>

#include "frame_stages.hpp"

namespace kinfilter {
namespace {

Vec3 from_root(const SkeletonProfile& profile, const Keyframe& f, int j) {
  return Vec3(f.positions.row(j).transpose() - f.positions.row(profile.pelvis).transpose());
}

// The gate with the stand-in `rule`: rule.observed(j, seen) may move a confident observation
// (the blend back from a stand-in), rule.stand_in(j) gives an unconfident joint's position and
// flag once a previous keyframe exists. Writes the frame's confident joints, fit weights,
// gated positions and flags; the state's last observations and rejections.
template <typename Rule>
void gate(const FrameContext& c, StreamState& state, FrameWork& w, Rule rule) {
  const int joints = c.profile.joint_count();
  std::vector<std::uint16_t>& flags = w.keyframe.flags;
  w.confident.resize(joints);
  w.weight.resize(joints);
  for (int j = 0; j < joints; ++j) {
    const double confidence = w.confidence[j] * w.trust[j];
    w.confident[j] = w.tracked[j] && confidence >= c.config.confidence_threshold;
    if (w.tracked[j] && !w.confident[j]) flags[j] |= flag_distrusted;
    w.weight[j] = w.confident[j] ? std::max(confidence, c.config.held_weight) : c.config.held_weight;
  }
  w.gated.resize(joints, 3);
  for (int j = 0; j < joints; ++j) {
    if (w.confident[j]) {
      Vec3 seen = w.positions.row(j).transpose();
      rule.observed(j, seen);
      w.gated.row(j) = seen.transpose();
      flags[j] |= flag_observed;
      continue;
    }
    state.blend_from_root[j] = Vec3::Zero();
    const std::uint16_t kept = flags[j] & (flag_distrusted | flag_swap_repaired | flag_depth_repaired);
    if (!w.previous) {
      w.gated.row(j) = w.root.transpose();
      flags[j] = kept | flag_no_data;
      continue;
    }
    flags[j] = kept | ((w.previous->flags[j] & flag_no_data) ? flag_no_data : flag_held);
    w.gated.row(j) = (w.root + rule.stand_in(j, kept)).transpose();
  }
  for (int j = 0; j < joints; ++j) {
    if (w.confident[j]) state.last_observed_from_root[j] = Vec3(w.positions.row(j).transpose() - w.root);
    state.rejected[j] = !w.confident[j];
  }
}

}  // namespace

void stage_gate_hold(const FrameContext& c, StreamState& state, FrameWork& w) {
  struct Hold {
    const FrameContext& c;
    StreamState& state;
    FrameWork& w;
    void observed(int, Vec3&) const {}
    Vec3 stand_in(int j, std::uint16_t kept) const {
      if (c.end_joints[j] && state.last_observed_from_root[j]) {
        w.keyframe.flags[j] = kept | flag_held;
        return *state.last_observed_from_root[j];
      }
      return from_root(c.profile, *w.previous, j);
    }
  };
  gate(c, state, w, Hold{c, state, w});
}

void stage_stand_in_predict(const FrameContext& c, StreamState& state, FrameWork& w) {
  struct Predict {
    const FrameContext& c;
    StreamState& state;
    FrameWork& w;
    Vec3 predicted_from_root(int j) const {
      return predict_from_root(state.stand_in_start[j], w.t_s, c.config.stand_in.decay_s);
    }
    void observed(int j, Vec3& seen) const {
      if (!w.previous) return;
      // Back from a stand-in, the observation is reached through a decaying offset, not a jump.
      // (A joint never observed before had no stand-in worth blending from.)
      Vec3& blend = state.blend_from_root[j];
      const bool returning = state.rejected[j] && !(w.previous->flags[j] & flag_no_data);
      blend = returning ? Vec3(predicted_from_root(j) - (seen - w.root))
                        : Vec3(blend * blend_remaining(w.dt_s, c.config.stand_in.decay_s));
      seen += blend;
    }
    Vec3 stand_in(int j, std::uint16_t) const {
      // A stand-in starts where the model last had the joint, moving as it moved then (at most
      // as fast as a limb moves).
      if (!state.rejected[j]) {
        const Keyframe& previous = *w.previous;
        StandInStart start{from_root(c.profile, previous, j), Vec3::Zero(), previous.t_s};
        if (w.before && previous.t_s > w.before->t_s) {
          start.velocity_m_s = (start.from_root - from_root(c.profile, *w.before, j)) / (previous.t_s - w.before->t_s);
          const double speed = start.velocity_m_s.norm();
          const double max_speed = c.config.trust.max_speed_m_s;
          if (speed > max_speed) start.velocity_m_s *= max_speed / speed;
        }
        state.stand_in_start[j] = start;
      }
      return predicted_from_root(j);
    }
  };
  gate(c, state, w, Predict{c, state, w});
}

}  // namespace kinfilter
