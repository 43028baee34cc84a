// The observation's stages before Eq. (1): the frame as given, the repairs of what the tracker
// got wrong (a left/right swap, a joint in front of the seen surface, a neck or a shoulder thrown
// aside), the torso root, and the model's trust in each joint (observation_trust.hpp).
#include <algorithm>
#include <optional>

#include "frame_stages.hpp"

namespace kinfilter {

void stage_observe(const FrameContext& c, StreamState& state, FrameWork& w) {
  const int joints = c.profile.joint_count();
  w.previous = state.keyframes.empty() ? nullptr : &state.keyframes.back();
  w.before = state.keyframes.size() >= 2 ? &state.keyframes[state.keyframes.size() - 2] : nullptr;
  w.dt_s = w.previous ? w.t_s - w.previous->t_s : 0.0;
  Keyframe& k = w.keyframe;
  k = std::move(w.solved);  // the storage of the keyframe the windows last dropped
  k.t_s = w.t_s;
  k.flags.assign(joints, 0);
  k.input = w.positions;  // the frame as given, which the stages after this one change
  k.model = c.model;
  w.usable.resize(joints);
  for (int j = 0; j < joints; ++j) w.usable[j] = joint_present(w.positions, j);
  // Without the model's tests (stage_trust), the tracker's confidence alone counts.
  w.trust.assign(joints, 1.0);
}

void stage_swap_repair(const FrameContext& c, StreamState&, FrameWork& w) {
  // A left/right swap of the tracker's (the whole body's, the legs', a limb pair's) is undone
  // before anything reads the observation; the first frame has no pose to tell a swap by.
  if (!w.previous) return;
  repair_side_swaps(c.profile, c.mirror, c.config.trust, w.previous->positions, w.positions, w.confidence, w.usable, w.swapped);
  for (int j = 0; j < c.profile.joint_count(); ++j) {
    if (w.swapped[j]) w.keyframe.flags[j] |= flag_swap_repaired;
  }
}

void stage_depth_check(const FrameContext& c, StreamState&, FrameWork& w) {
  // A joint in front of the surface the camera saw goes back along its ray before the model's
  // tests and Eq. (1) read it (after the swap repair: a repaired side is checked where it now
  // is). Only a frame that came with a depth map has a surface to check against.
  if (!w.depth) return;
  const JointMask moved = depth_check(c.profile, c.model->collision, *w.depth, w.positions, w.usable);
  for (int j = 0; j < c.profile.joint_count(); ++j) {
    if (moved[j]) w.keyframe.flags[j] |= flag_depth_repaired;
  }
}

void stage_torso_root(const FrameContext& c, StreamState&, FrameWork& w) {
  // The torso root O: positions are taken relative to it (Sec. 3). The model's tests do not
  // judge the trunk, so the tracker's confidence alone decides here.
  const int joints = c.profile.joint_count();
  w.tracked.resize(joints);
  for (int j = 0; j < joints; ++j) {
    w.tracked[j] = w.usable[j] && w.confidence[j] >= c.config.confidence_threshold;
  }
  Vec3& root = w.root;
  root = Vec3::Zero();
  if (w.tracked[c.profile.pelvis]) {
    root = w.positions.row(c.profile.pelvis).transpose();
  } else if (w.previous) {
    root = w.previous->positions.row(c.profile.pelvis).transpose();
  } else {
    int count = 0;
    for (int j = 0; j < joints; ++j) {
      if (w.tracked[j]) {
        root += w.positions.row(j).transpose();
        ++count;
      }
    }
    if (count > 0) root /= count;
  }
}

void stage_neck(const FrameContext& c, StreamState& state, FrameWork& w) {
  // A neck the tracker threw aside goes back between the shoulders before they are judged by it.
  const int neck = c.profile.neck;
  const double trust = repair_neck(c.profile, c.config.trust, c.head_joints, w.positions, w.tracked,
                                   state.trunk_references.clavicles, state.trunk_references.girdle);
  if (w.tracked[neck] && w.confidence[neck] * trust < c.config.confidence_threshold) {
    w.keyframe.flags[neck] |= flag_distrusted;
    if (w.tracked[c.profile.head]) w.keyframe.flags[c.profile.head] |= flag_distrusted;
  }
}

void stage_clavicles(const FrameContext& c, StreamState& state, FrameWork& w) {
  // A shoulder the tracker lost goes toward its learned place before its arm is judged or placed.
  const std::array<double, 2> trust = repair_shoulders(c.profile, c.config.trust, w.positions, w.tracked,
                                                       state.trunk_references.clavicles);
  for (const Limb arm : kArms) {
    const int shoulder = c.profile.limb(arm).root;
    if (w.tracked[shoulder] && w.confidence[shoulder] * trust[index_of(arm)] < c.config.confidence_threshold) {
      w.keyframe.flags[shoulder] |= flag_distrusted;
    }
  }
}

void stage_trust(const FrameContext& c, StreamState& state, FrameWork& w) {
  // The model's trust in each observation multiplies the tracker's confidence, in the gate of
  // Eq. (1) and in the `fit` weights.
  const SkeletonProfile& p = c.profile;
  bool trunk_seen = w.usable[p.pelvis] && w.usable[p.neck];
  for (const auto& limb : p.limbs) trunk_seen = trunk_seen && w.usable[limb.root];
  const std::optional<LimbSideAxes> side_axes =
      trunk_seen ? std::optional<LimbSideAxes>(limb_side_axes(p, w.positions)) : std::nullopt;
  w.previous_from_root.clear();
  if (w.previous) {
    for (int j = 0; j < p.joint_count(); ++j) {
      w.previous_from_root.push_back(state.rejected[j] ? std::nullopt : state.last_observed_from_root[j]);
    }
  }
  observation_trust(p, c.model->body, c.config.trust, w.positions, w.usable, side_axes ? side_axes->side : nullptr,
                    w.previous_from_root, w.root, w.dt_s, w.trust);
}

}  // namespace kinfilter
