#pragma once
/// @file stream_state.hpp
/// What a PoseFilter keeps apart, as Pinocchio keeps its Model and Data: the model it enforces
/// (FilterModel, never changed while a keyframe holds it; the learner's new lengths make the next
/// one, PoseFilter::set_bone_lengths) and one
/// stream's state (StreamState: keyframes, the trust's memory, the learned references), with the
/// storage a frame works in (FrameWork: scratch, never state). A frame's stages are functions of
/// the three (Stage; the list and its order: cpp/src/pipeline.cpp).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <vector>

#include "kinfilter/body_model.hpp"
#include "kinfilter/collision.hpp"
#include "kinfilter/depth_check.hpp"
#include "kinfilter/limb_ik.hpp"
#include "kinfilter/observation_trust.hpp"
#include "kinfilter/skeleton.hpp"
#include "kinfilter/stand_in.hpp"

namespace kinfilter {

struct FilterConfig;

/// The model a stream's frames are solved with: the body model (bone lengths, joint limits) and
/// the collision model sized from its lengths. Shared by the keyframes solved with it and never
/// changed while they hold it: the IK, the trust and the smoother read the lengths here, from
/// `body`.
struct FilterModel {
  BodyModel body;
  SelfCollision collision;

  /// Throws std::invalid_argument if the model or the config is invalid.
  FilterModel(const SkeletonProfile& profile, const BodyModel& body_model, const CollisionConfig& config);
};

/// One solved (or smoothed) frame.
struct Keyframe {
  double t_s = 0.0;
  PositionsMatrix positions;
  std::array<double, kLimbCount * kAnglesPerLimb> angles{};
  std::vector<std::uint16_t> flags;
  /// The frame as given, for the `corrected` flag of the smoothed pose (solved keyframes only:
  /// the smoothed ones leave it empty).
  PositionsMatrix input;
  /// The model it was solved with, whose lengths the smoothed pose keeps.
  std::shared_ptr<const FilterModel> model;
};

/// The collision scene of each pose, made in the same storage each time so that making one
/// allocates nothing: scratch, never state, so a copy of it starts empty.
struct SceneStorage {
  std::optional<CollisionScene> scene;
  /// The trunk a `fit` scene is made of: the pose with its limb roots where the fit put them.
  PositionsMatrix rooted;
  SceneStorage() = default;
  SceneStorage(const SceneStorage&) {}
  SceneStorage& operator=(const SceneStorage&) { return *this; }
  SceneStorage(SceneStorage&&) noexcept = default;
  SceneStorage& operator=(SceneStorage&&) noexcept = default;
  CollisionScene& make(const SelfCollision& collision, const PositionsMatrix& pose) {
    if (scene) {
      collision.scene(pose, *scene);
    } else {
      scene.emplace(collision.scene(pose));
    }
    return *scene;
  }
};

/// One stream's state: what a frame leaves for the next ones. reset() clears it.
struct StreamState {
  /// The last valid keyframes, as solved.
  std::deque<Keyframe> keyframes;
  /// The last output keyframes (smoothed, when the smoother is on).
  std::deque<Keyframe> smoothed;
  long keyframe_count = 0;
  long smoothed_count = 0;
  long emitted_keyframes = 0;
  long output_samples = 0;
  std::optional<double> first_t_s;
  std::optional<double> last_input_t_s;
  /// The default clock: periods counted from the last given timestamp.
  double clock_base_s = 0.0;
  long clock_steps = 0;
  /// Eq. (1): the last confident observation of each joint, relative to the torso root.
  std::vector<std::optional<Vec3>> last_observed_from_root;
  /// The stand-in's blend back to the observation: offset from the observed position, relative
  /// to the torso root, decaying; and which joints the gate rejected in the last frame.
  std::vector<Vec3> blend_from_root;
  JointMask rejected;
  std::vector<StandInStart> stand_in_start;
  /// The trunk's references as learned so far (the clavicle and neck tests, observation_trust.hpp),
  /// from the model's at the stream's start.
  TrunkReferences trunk_references;

  /// Back to a stream's start, for a skeleton of `joints` joints and a model's references.
  void reset(int joints, const TrunkReferences& start);
};

/// The storage one frame's stages work in, kept from frame to frame so that a frame allocates
/// nothing: scratch, never state (nothing in it outlives the frame that wrote it, but the
/// recycled keyframes' storage).
struct FrameWork {
  /// The frame: its time, the depth map that came with it (or null), and the keyframes before
  /// it (null at a stream's start) with the time since the last.
  double t_s = 0.0;
  const DepthImage* depth = nullptr;
  const Keyframe* previous = nullptr;
  const Keyframe* before = nullptr;
  double dt_s = 0.0;
  /// The keyframe the stages solve.
  Keyframe keyframe;
  /// The torso root O of Sec. 3, which the stand-ins are relative to.
  Vec3 root = Vec3::Zero();
  /// The frame's working copies of the observation (positions and confidence as given, then
  /// repaired), and the gate's positions.
  PositionsMatrix positions, gated;
  Eigen::VectorXd confidence;
  Eigen::VectorXd weight;
  std::vector<double> trust;
  JointMask usable, tracked, confident, swapped;
  std::vector<std::optional<Vec3>> previous_from_root;
  /// The keyframes last dropped from StreamState's windows, whose storage the next solved and
  /// smoothed ones take over.
  Keyframe solved, smoothed;
  /// The smoother's window (times, keyframes and their weights) and its fitted and laid poses.
  std::vector<double> smoother_times, smoother_weights;
  std::vector<const Keyframe*> smoother_keyframes;
  PositionsMatrix smoother_fitted, smoother_laid;
  SceneStorage scenes;
};

/// What every stage of a frame reads and none changes.
struct FrameContext {
  const SkeletonProfile& profile;
  const FilterConfig& config;
  /// The model the frame is solved with, which its keyframe keeps.
  const std::shared_ptr<const FilterModel>& model;
  /// The joints the neck test moves with the head (head_joints()), and the limbs' end joints.
  const std::vector<int>& head_joints;
  const JointMask& end_joints;
  /// The profile's left/right namesakes, in the groups the swap repair exchanges (mirror_groups()).
  const MirrorGroups& mirror;
};

/// One stage: reads the context, the stream's state and what the stages before it left in the
/// frame's work; writes the work and, where it says so, the state.
using StageFunction = void (*)(const FrameContext&, StreamState&, FrameWork&);

/// A stage as the pipeline lists it: its name, the ablation stream of
/// kinfilter.evaluation.ablation that first runs it ("" where every stream does),
/// and the function.
struct Stage {
  const char* name;
  const char* ablation;
  StageFunction run;
};

}  // namespace kinfilter
