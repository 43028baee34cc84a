// A frame's path through the filter, in one place: the stages that solve it, in order
// (frame_stages), and PoseFilter::update, which checks the frame, runs them and releases the
// poses the interpolation's delay lets go (pose_output.cpp: the smoother and the spline).
//
// Algorithm 1 of the paper, with the stages beyond it in their places (the learner of Sec. 4,
// when the caller gives one, sets the model's lengths before them):
//   observe ─> swap repair ─> depth check ─> torso root ─> neck ─> clavicles ─> trust
//           ─> Eq. (1) gate / stand-in ─> placement (Eq. (2), limits, self-collision)
//           ─> followers ─> [smoother] ─> spline (lines 7-11) ─> release
#include <iterator>

#include "frame_stages.hpp"

namespace kinfilter {

std::vector<Stage> frame_stages(const FilterConfig& config) {
  // The model's tests of the observation (observation_trust.hpp), which the ablation's
  // stage_tracker_confidence stream turns off to leave the tracker's confidence alone.
  const bool model_confidence = config.trust.enabled;
  std::vector<Stage> stages;
  // Algorithm 1, line 1: the frame's observation and the previous keyframes.
  stages.push_back({"observe", "", stage_observe});
  if (model_confidence) stages.push_back({"swap_repair", "stage_model_confidence", stage_swap_repair});
  stages.push_back({"depth_check", "", stage_depth_check});
  // Sec. 3: every position relative to the torso root O.
  stages.push_back({"torso_root", "", stage_torso_root});
  if (model_confidence) {
    stages.push_back({"neck", "stage_model_confidence", stage_neck});
    stages.push_back({"clavicles", "stage_model_confidence", stage_clavicles});
    stages.push_back({"trust", "stage_model_confidence", stage_trust});
  }
  // Algorithm 1, line 2: Eq. (1), the confidence gate, with its stand-in.
  if (config.stand_in.mode == StandInMode::predict) {
    stages.push_back({"stand_in_predict", "stage_stand_in_predict", stage_stand_in_predict});
  } else {
    stages.push_back({"gate_hold", "", stage_gate_hold});
  }
  // Algorithm 1, lines 3-6: the end effectors through the IK, Eq. (2), the middle joints read
  // off the model, the joint limits and self-collision (Sec. 3), by the configured placement
  // (stage_placement_angles: "angles").
  stages.push_back({"placement", "", stage_placement});
  stages.push_back({"followers", "", stage_followers});
  // With the smoother on (stage_smoother), a keyframe is flagged `corrected` once smoothed.
  if (!config.smoother.enabled()) stages.push_back({"corrected", "", stage_corrected});
  return stages;
}

std::vector<Pose> PoseFilter::update(const Eigen::Ref<const PositionsMatrix>& positions,
                                     const Eigen::Ref<const ConfidenceVector>& confidence,
                                     std::optional<double> t_s, const DepthImage* depth) {
  return update(positions, confidence, t_s, depth, nullptr);
}

std::vector<Pose> PoseFilter::update(const Eigen::Ref<const PositionsMatrix>& positions,
                                     const Eigen::Ref<const ConfidenceVector>& confidence,
                                     std::optional<double> t_s, const DepthImage* depth,
                                     const BoneLearner& learner) {
  // The clock as frame_time() reads it.
  const long steps = t_s ? 0 : (state_.last_input_t_s ? state_.clock_steps + 1 : 0);
  const double base = t_s ? *t_s : state_.clock_base_s;
  const double time = frame_time(t_s);
  check_frame(positions, confidence, time, depth);
  // Sec. 4: the learner reads the accepted frame, and its lengths make the model that solves it
  // (set_bone_lengths checks them before it replaces the model).
  if (learner) {
    if (const auto lengths = learner(positions, confidence)) set_bone_lengths(*lengths);
  }
  // Nothing below throws: the state changes only for an accepted frame.
  // A gap filled at the output rate would cost one pose per tick (10^5 for 1000 s at 100 Hz):
  // the stream before it ends instead, and this frame begins the next.
  std::vector<Pose> out;
  if (state_.last_input_t_s && starts_stream(time)) out = flush();
  work_.t_s = time;
  work_.depth = depth;
  work_.positions = positions;
  work_.confidence = confidence;
  const FrameContext context{profile_, config_, model_, head_joints_, end_joints_, mirror_};
  for (const Stage& stage : stages_) stage.run(context, state_, work_);
  state_.keyframes.push_back(std::move(work_.keyframe));
  ++state_.keyframe_count;
  state_.last_input_t_s = time;
  state_.clock_base_s = base;
  state_.clock_steps = steps;
  if (!state_.first_t_s) state_.first_t_s = time;
  std::vector<Pose> released = emit(false);
  if (out.empty()) return released;
  out.insert(out.end(), std::make_move_iterator(released.begin()), std::make_move_iterator(released.end()));
  return out;
}

}  // namespace kinfilter
