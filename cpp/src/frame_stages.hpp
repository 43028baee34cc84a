#pragma once
// The stages of a frame (pipeline.cpp lists them in order), each a function of the frame's fixed
// inputs (FrameContext), the stream's state and the frame's work. Internal to the core.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "kinfilter/pose_filter.hpp"

namespace kinfilter {

/// The stages that solve one frame into a keyframe, in order, for `config` (pipeline.cpp); a
/// stage the config turns off is not in the list.
std::vector<Stage> frame_stages(const FilterConfig& config);

// stages_observe.cpp: the observation, its repairs and the model's trust in it.
void stage_observe(const FrameContext&, StreamState&, FrameWork&);
void stage_swap_repair(const FrameContext&, StreamState&, FrameWork&);
void stage_depth_check(const FrameContext&, StreamState&, FrameWork&);
void stage_torso_root(const FrameContext&, StreamState&, FrameWork&);
void stage_neck(const FrameContext&, StreamState&, FrameWork&);
void stage_clavicles(const FrameContext&, StreamState&, FrameWork&);
void stage_trust(const FrameContext&, StreamState&, FrameWork&);
// stages_gate.cpp: Eq. (1), with its stand-ins.
void stage_gate_hold(const FrameContext&, StreamState&, FrameWork&);
void stage_stand_in_predict(const FrameContext&, StreamState&, FrameWork&);
// place_limbs.cpp: the model stage, Eq. (2) and Sec. 3, in each placement.
void stage_placement(const FrameContext&, StreamState&, FrameWork&);
// pose_output.cpp: the joints with no role, and the `corrected` flag of an unsmoothed keyframe.
void stage_followers(const FrameContext&, StreamState&, FrameWork&);
void stage_corrected(const FrameContext&, StreamState&, FrameWork&);

/// Each limb's side axes (up, forward, out) of a pose's trunk, by limb index.
struct LimbSideAxes {
  SideAxes side[kLimbCount];
};
LimbSideAxes limb_side_axes(const SkeletonProfile& profile, const PositionsMatrix& positions);

/// The model stage of one pose (a solved keyframe, a smoothed one, an interpolated one): the
/// limbs of `gated`, weighted by `weight` in `fit`, placed by `placement` with the lengths,
/// limits and shapes of `model`, into `out`, `flags` and `angles`; `previous` the pose before.
void place_limbs(const SkeletonProfile& profile, const FilterConfig& config, const FilterModel& model,
                 Placement placement, const PositionsMatrix& gated, const Eigen::VectorXd& weight,
                 const Keyframe* previous, PositionsMatrix& out, std::vector<std::uint16_t>& flags,
                 std::array<double, kLimbCount * kAnglesPerLimb>& angles, SceneStorage& scenes);
/// Joints with no role, turned rigidly with their segment from where `seen` had them.
void place_followers(const SkeletonProfile& profile, PositionsMatrix& out, const PositionsMatrix& seen);
/// An output joint farther than this from its input joint counts as moved by the model.
constexpr double kMovedTolerance_m = 1e-9;
/// Flags `corrected` the joints of `positions` moved from where `input` had them.
void mark_corrected(const SkeletonProfile& profile, const PositionsMatrix& input, const PositionsMatrix& positions,
                    std::vector<std::uint16_t>& flags);

}  // namespace kinfilter
