#pragma once
/// @file pose_filter.hpp
/// Algorithm 1: the per-frame model-based pose filter, streaming and over whole sequences.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "kinfilter/body_model.hpp"
#include "kinfilter/collision.hpp"
#include "kinfilter/depth_check.hpp"
#include "kinfilter/limb_ik.hpp"
#include "kinfilter/observation_trust.hpp"
#include "kinfilter/skeleton.hpp"
#include "kinfilter/smoother.hpp"
#include "kinfilter/spline.hpp"
#include "kinfilter/stand_in.hpp"
#include "kinfilter/stream_state.hpp"

namespace kinfilter {

/// How a chain is placed on the observation.
enum class Placement {
  /// Algorithm 1 as published: the chain's root stays where the tracker put it and the end
  /// effector goes to its target through the IK.
  paper,
  /// The valid pose nearest all of the chain's joints at once, weighted by their confidence, so
  /// a length correction is shared along the chain instead of pinned at the root.
  fit,
  /// The tracker's joint angles on the model's bones: from the root, each bone along the
  /// tracker's direction of that bone, at the model's length. A tracker that places its joints
  /// inside the limb reports short bones with fair directions; moving the joints to the model's
  /// lengths along them, not across the chain, keeps the elbow's bend the tracker saw.
  angles,
};

template <>
struct enum_names<Placement> {
  static constexpr std::array<std::pair<const char*, Placement>, 3> values{
      {{"paper", Placement::paper}, {"fit", Placement::fit}, {"angles", Placement::angles}}};
};

/// Input coordinates beyond this magnitude (metres) are a missing joint, like non-finite ones.
constexpr double kMaxCoordinate_m = 1000.0;

/// True unless joint row `j` of `p` is missing: a tracker's garbage (1e30, or a sentinel) must
/// not reach the squares of the IK, where it overflows. Every coordinate is compared on its own,
/// so a NaN anywhere compares false (Eigen's maxCoeff skips a NaN that is not the first element).
inline bool joint_present(const Eigen::Ref<const PositionsMatrix>& p, int j) {
  return (p.row(j).array().abs() <= kMaxCoordinate_m).all();
}

/// A first frame whose median limb bone is longer than this (metres) is refused: no human bone
/// exceeds BodyModel::max_bone_length_m (1.5 m), so such a body is in other units (millimetres
/// or centimetres given as metres), not tracker noise, and filtering it would hide the mistake.
constexpr double kImplausibleBone_m = 5.0;

/// Throws std::invalid_argument ("positions: the first frame's limb bones measure ...") when the
/// median of the limb bones measurable in a stream's first frame, `positions` (J, 3) of
/// `profile`, is beyond kImplausibleBone_m; PoseFilter::update judges a first frame by it.
void check_units(const SkeletonProfile& profile, const Eigen::Ref<const PositionsMatrix>& positions);

/// The checks of one observation that every filter of a stream makes (PoseFilter::update, and
/// BodyRoster::observe for each body): throws std::invalid_argument naming the argument
/// ("positions: expected shape (J, 3) ...", "confidence: ...", "confidence[j] (joint) = ...")
/// unless `positions` is (J, 3) and `confidence` (J,) for `profile`'s J joints, with every
/// confidence in [0, 1].
void check_observation(const SkeletonProfile& profile, const Eigen::Ref<const PositionsMatrix>& positions,
                       const Eigen::Ref<const Eigen::VectorXd>& confidence);

/// Throws std::invalid_argument ("t_s = ...") unless the frame time `t_s` is finite and later
/// than `previous_t_s`, the time of the stream's previous frame (none at its start).
void check_frame_time(double t_s, std::optional<double> previous_t_s);

/// (frames, kBoneCount): what each modelled bone (bone_names()) measures in each of `frames`
/// tracker frames, the samples that Eq. (3) averages (the Python learner, Algorithm 2): the
/// distance in metres between the bone's end joints (SkeletonProfile::modelled_bones), NaN where
/// either joint is missing (a coordinate non-finite or beyond kMaxCoordinate_m), less confident
/// than `confidence_threshold` (or NaN), or where the distance lies outside
/// [BodyModel::min_bone_length_m, BodyModel::max_bone_length_m]. `positions` (frames * J, 3)
/// metres and `confidence` (frames * J) are frame after frame, J the profile's joint count.
/// Throws std::invalid_argument naming the argument if the sizes do not match.
Eigen::Matrix<double, Eigen::Dynamic, kBoneCount, Eigen::RowMajor> observed_bone_lengths(
    const SkeletonProfile& profile, const Eigen::Ref<const PositionsMatrix>& positions,
    const Eigen::Ref<const Eigen::VectorXd>& confidence, double confidence_threshold);

/// Per-joint flags of an output pose (bit mask).
enum JointFlag : std::uint16_t {
  /// The input joint was confident and used.
  flag_observed = 1u << 0,
  /// Below the confidence threshold: the previous value stood in for it (Eq. (1)).
  flag_held = 1u << 1,
  /// The output differs from the input joint (the model moved it).
  flag_corrected = 1u << 2,
  /// The end effector's target was out of reach: the limb is stretched toward it (Fig. 4d).
  flag_out_of_reach = 1u << 3,
  /// A joint limit changed the swivel angle or the end-effector position.
  flag_limited = 1u << 4,
  /// Self-collision moved it (Sec. 3, Fig. 4c).
  flag_collision = 1u << 5,
  /// The pose lies between keyframes (output at a requested rate).
  flag_interpolated = 1u << 6,
  /// Never observed with confidence yet: placed from the model alone.
  flag_no_data = 1u << 7,
  /// The tracker was confident, but the model distrusted the observation (observation_trust.hpp)
  /// below the confidence threshold: a stand-in took its place (a shoulder: it went more than
  /// halfway to its learned place, `repair_shoulders`; the neck and head: the neck did,
  /// `repair_neck`).
  flag_distrusted = 1u << 8,
  /// The observation took the other side's joint: a left/right swap, repaired.
  flag_swap_repaired = 1u << 9,
  /// The observation lay nearer the camera than the surface the depth map saw at its pixel, by
  /// more than its part's radius: moved back along its camera ray (depth_check.hpp).
  flag_depth_repaired = 1u << 10,
};

/// The filter's settings; defaults are here and nowhere else.
///
/// Each field is listed once, in fields(): its name (the same in C++, Python's Config and
/// TOML), its documentation with the unit, and a number's range, which validate() checks. The
/// bindings (bind_filter.cpp) and Python's kinfilter.Config are made from that list, so:
/// - a knob is its member with its default here plus its line in fields() (the documentation's
///   configuration reference is made from that list);
/// - a stage's settings are a nested struct like CollisionConfig (collision.hpp): its members,
///   its own fields() and validate(), a member of FilterConfig with its line in fields()
///   (config_field("name", &C::name, "doc")), and one bind_config<NewConfig>() call in
///   bind_filter.cpp before FilterConfig's. Python's Config then has its knobs as
///   `<name>_<field>` and TOML as a `[<name>]` table.
struct FilterConfig {
  double confidence_threshold = 0.5;
  Placement placement = Placement::fit;
  Interpolation interpolation = Interpolation::cubic;
  double output_rate_hz = 0.0;
  double default_rate_hz = 30.0;
  double max_gap_s = 0.2;
  int fit_iterations = 10;
  double held_weight = 0.25;
  double fit_max_root_shift_m = 0.03;
  CollisionConfig collision;
  TrustConfig trust;
  StandInConfig stand_in;
  SmootherConfig smoother;

  static auto fields() {
    using C = FilterConfig;
    return std::make_tuple(
        config_field("confidence_threshold", &C::confidence_threshold,
                     "Eq. (1): joints below this confidence are replaced by previous values",
                     Range{0.0, 1.0}),
        config_field("placement", &C::placement,
                     "\"paper\" (chain root pinned, Algorithm 1), \"fit\" (correction shared along the chain) or "
                     "\"angles\" (the tracker's bone directions at the model's lengths, from the root)"),
        config_field("interpolation", &C::interpolation,
                     "\"cubic\" (2 frames of delay), \"linear\" (1) or \"none\" (0)"),
        config_field("output_rate_hz", &C::output_rate_hz,
                     "output rate of filter_sequence and of the C++ update; 0 outputs one pose "
                     "per input frame, at its timestamp",
                     Range{0.0, 1000.0, "Hz", false, " (0: one pose per input frame)"}),
        config_field("default_rate_hz", &C::default_rate_hz,
                     "clock assumed when frames come without timestamps",
                     Range{0.0, 1000.0, "Hz", true}),
        config_field("max_gap_s", &C::max_gap_s,
                     "with output_rate_hz, a longer gap between frames ends the stream (as flush) "
                     "instead of being filled with interpolated poses, so the work per frame is bounded",
                     Range{0.0, 3600.0, "seconds", true}),
        config_field("fit_iterations", &C::fit_iterations,
                     "projection sweeps of the \"fit\" placement", Range{1, 100, "an integer"}),
        config_field("held_weight", &C::held_weight,
                     "weight in \"fit\" of a held joint (below the threshold), relative to a "
                     "confidence of 1",
                     Range{0.0, 1.0, "a value", true}),
        config_field("fit_max_root_shift_m", &C::fit_max_root_shift_m,
                     "farthest the \"fit\" placement moves a shoulder or hip from the tracker's "
                     "(the root is part of the trunk as well as of the limb)",
                     Range{0.0, 0.2, "metres"}),
        config_field("collision", &C::collision, "self-collision (Sec. 3, Fig. 3, Fig. 4c)"),
        config_field("trust", &C::trust,
                     "the model's own confidence in each observation, multiplied with the "
                     "tracker's before Eq. (1)"),
        config_field("stand_in", &C::stand_in, "what replaces a joint that Eq. (1) rejects"),
        config_field("smoother", &C::smoother,
                     "fixed-lag smoothing inside the interpolation's delay"));
  }
  /// Throws std::invalid_argument naming the field ("config.held_weight = ...",
  /// "config.collision.clearance_m = ..."), its value and the allowed range.
  void validate() const { validate_fields(*this, "config"); }
};

/// One output pose.
struct Pose {
  double t_s = 0.0;
  /// (J, 3) metres, the input's layout.
  PositionsMatrix positions;
  /// kLimbCount * kAnglesPerLimb radians, named by joint_angle_names().
  std::array<double, kLimbCount * kAnglesPerLimb> joint_angles_rad{};
  /// (J,) JointFlag bits.
  std::vector<std::uint16_t> flags;
};

/// Names of the joint angles of a Pose ("shoulder_left_elevation_plane", ...).
const std::array<std::string, kLimbCount * kAnglesPerLimb>& joint_angle_names();

/// A filtered sequence, one row per output pose.
struct Trajectory {
  std::vector<double> timestamps_s;
  /// (T * J, 3): pose t occupies rows [t * J, (t + 1) * J).
  PositionsMatrix positions;
  /// (T, kLimbCount * kAnglesPerLimb).
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> joint_angles_rad;
  /// (T, J).
  Eigen::Matrix<std::uint16_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> flags;
  /// The trunk's references as the recording's last stream ended with them (a performer's, as
  /// its bone lengths are).
  TrunkReferences trunk_references;
};

/// Throws std::invalid_argument ("timestamps[k] = ...") unless a recording's timestamps, in
/// seconds, are finite and strictly increasing.
void check_timestamps(const Eigen::Ref<const Eigen::VectorXd>& timestamps_s);

/// Algorithm 1 for one tracked person. Not thread-safe; one instance per stream.
class PoseFilter {
 public:
  using ConfidenceVector = Eigen::VectorXd;
  using BoneLengthsMatrix = Eigen::Matrix<double, Eigen::Dynamic, kBoneCount, Eigen::RowMajor>;

  /// Throws std::invalid_argument if the config or the model is invalid.
  PoseFilter(const SkeletonProfile& profile, const BodyModel& model, const FilterConfig& config);

  /// Filters one frame. `positions` (J, 3) in metres; a joint with a non-finite coordinate, or
  /// one beyond kMaxCoordinate_m, is missing; the first frame of a stream is refused when its
  /// median limb bone is beyond kImplausibleBone_m (other units). `confidence` (J,) in [0, 1].
  /// `t_s` strictly after the previous frame's, or empty for the default clock (one period
  /// after the previous frame, 0 for the first). With an output rate, a frame more than
  /// config.max_gap_s after the previous one first ends the stream as flush() does (its poses
  /// come first in the result) and then starts a new one.
  /// `depth`, when not null, is the depth map that came with the frame, in the camera frame of
  /// `positions`: the depth check (depth_check.hpp) runs on the observation before the model
  /// solves it; it is read during this call only.
  /// Returns the poses that became available: at the input rate one per frame once the
  /// interpolation's delay has filled. Throws std::invalid_argument naming the bad argument;
  /// the filter's state is then unchanged.
  std::vector<Pose> update(const Eigen::Ref<const PositionsMatrix>& positions,
                           const Eigen::Ref<const ConfidenceVector>& confidence,
                           std::optional<double> t_s = std::nullopt, const DepthImage* depth = nullptr);
  /// The learner of the performer's bones (Sec. 4, Algorithm 2) as update() runs it: called
  /// with a frame once update() has accepted it and before the frame is solved, so the model
  /// solves the frame with lengths that include it; returns the lengths to solve it with
  /// (metres, by bone index), or nothing to keep the model's. What it throws update() throws,
  /// the filter's state unchanged.
  using BoneLearner = std::function<std::optional<std::array<double, kBoneCount>>(
      const Eigen::Ref<const PositionsMatrix>& positions, const Eigen::Ref<const ConfidenceVector>& confidence)>;
  /// As update() above, with the learner's stage: a streaming caller (the Python filter) makes
  /// one call a frame, the learner included.
  std::vector<Pose> update(const Eigen::Ref<const PositionsMatrix>& positions,
                           const Eigen::Ref<const ConfidenceVector>& confidence, std::optional<double> t_s,
                           const DepthImage* depth, const BoneLearner& learner);
  /// As update(), with the confidence of every joint 1 and the default clock.
  std::vector<Pose> update(const Eigen::Ref<const PositionsMatrix>& positions);
  /// Throws what update() would for these arguments (std::invalid_argument naming the bad one)
  /// and does nothing else.
  void check_frame(const Eigen::Ref<const PositionsMatrix>& positions,
                   const Eigen::Ref<const ConfidenceVector>& confidence,
                   std::optional<double> t_s = std::nullopt, const DepthImage* depth = nullptr) const;
  /// The poses still held back by the interpolation's delay; the stream then ends.
  std::vector<Pose> flush();

  /// Filters a whole recording from a fresh state (the filter's own state is kept apart).
  /// `positions` (T * J, 3), `confidence` (T, J) or empty for all tracked, `timestamps_s` (T,)
  /// or empty for the default clock, `bone_lengths_m` (T, kBoneCount) per-frame lengths or
  /// empty for the model's.
  Trajectory filter_sequence(
      const Eigen::Ref<const PositionsMatrix>& positions,
      const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic,
                                           Eigen::RowMajor>>& confidence,
      const Eigen::Ref<const Eigen::VectorXd>& timestamps_s,
      const Eigen::Ref<const BoneLengthsMatrix>& bone_lengths_m) const;

  /// Throws what filter_sequence() would for the shapes of these arguments and for timestamps
  /// that are not finite and increasing ("timestamps[k] = ..."); per-frame values (confidence)
  /// are checked as the frames are filtered.
  void check_sequence(
      const Eigen::Ref<const PositionsMatrix>& positions,
      const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic,
                                           Eigen::RowMajor>>& confidence,
      const Eigen::Ref<const Eigen::VectorXd>& timestamps_s,
      const Eigen::Ref<const BoneLengthsMatrix>& bone_lengths_m) const;

  /// Forgets the stream: the next frame starts afresh. The model and config stay.
  void reset();

  /// Replaces the bone lengths (metres, by bone index); throws std::invalid_argument if invalid.
  /// The one place the model changes: the lengths make a new FilterModel (the default collision
  /// shapes resized with them) that the next frame is solved with; keyframes solved before keep
  /// theirs, which their smoothing reads.
  void set_bone_lengths(const std::array<double, kBoneCount>& bone_lengths_m);
  /// Gives a segment a triangle mesh as its detailed collision shape (see
  /// SelfCollision::set_segment_mesh for the frame) from the next frame on; filter_sequence uses
  /// it too.
  void set_segment_mesh(Segment segment, const Eigen::Ref<const PositionsMatrix>& vertices_m,
                        const Eigen::Ref<const TrianglesMatrix>& triangles);

  const BodyModel& model() const { return model_->body; }
  /// The trunk's references as the stream has learned them so far, from the model's at its
  /// start (BodyModel::trunk_references; reset() goes back to those).
  const TrunkReferences& trunk_references() const { return state_.trunk_references; }
  const FilterConfig& config() const { return config_; }
  const SkeletonProfile& profile() const { return profile_; }
  const SelfCollision& collision() const { return model_->collision; }

 private:
  // Keyframes kept for interpolation: a cubic segment needs two on each side, plus the delay.
  // The smoother keeps more, as many as its span covers.
  static constexpr std::size_t kKeyframeHistory = 6;

  // The time of a frame given `t_s`: itself, or the default clock's next tick.
  double frame_time(std::optional<double> t_s) const;
  // True when a frame at `t_s` begins a stream: the first one, or one after a gap that ends the
  // resampled stream (config.max_gap_s).
  bool starts_stream(double t_s) const;
  Keyframe smoothed_keyframe(long index);
  Pose interpolated_pose(double t_s);
  std::vector<Pose> emit(bool final);

  SkeletonProfile profile_;
  FilterConfig config_;
  // The model the next frame is solved with: replaced, never changed, by set_bone_lengths and
  // set_segment_mesh.
  std::shared_ptr<const FilterModel> model_;
  // The models set_bone_lengths made, for it to take again once nothing else holds one: new
  // lengths then resize that one's shapes in place instead of copying model_, which would make
  // them anew (the learner gives new lengths most frames). A model changes only while this list
  // alone holds it, so none changes under a keyframe. Scratch: a copy of the filter starts with
  // none, and set_segment_mesh empties it (its models would lack the mesh).
  struct SpareModels {
    std::vector<std::shared_ptr<FilterModel>> models;
    SpareModels() = default;
    SpareModels(const SpareModels&) {}
    SpareModels& operator=(const SpareModels&) {
      models.clear();
      return *this;
    }
    SpareModels(SpareModels&&) noexcept = default;
    SpareModels& operator=(SpareModels&&) noexcept = default;
  };
  SpareModels spare_models_;
  // Every joint's weight 1, for the placements that read none (the smoother's, interpolation's).
  Eigen::VectorXd unit_weights_;
  // The joints the neck test moves with the head (head_joints), and the limbs' end joints.
  std::vector<int> head_joints_;
  JointMask end_joints_;
  // The profile's left/right namesakes, by group (mirror_groups).
  MirrorGroups mirror_;
  // The stages that solve a frame, in order (frame_stages, pipeline.cpp).
  std::vector<Stage> stages_;
  StreamState state_;
  FrameWork work_;
};

}  // namespace kinfilter
