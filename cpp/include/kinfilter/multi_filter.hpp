#pragma once
/// @file multi_filter.hpp
/// Several tracked people in one stream: one PoseFilter per body id, made when the id first
/// appears, kept while it is seen, retired when it has been gone a while.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <vector>

#include "kinfilter/body_model.hpp"
#include "kinfilter/config_fields.hpp"
#include "kinfilter/pose_filter.hpp"
#include "kinfilter/skeleton.hpp"

namespace kinfilter {

/// A tracker's id of one body: Kinect v2 tracking ids are 64-bit, Azure Kinect body ids 32-bit,
/// NiTE user ids 16-bit.
using BodyId = std::uint64_t;

/// How bodies come and go; defaults are here and nowhere else.
struct MultiFilterConfig {
  /// A body unseen for at least this long, in seconds, is retired: its filter is dropped, and
  /// the id starts afresh if it comes back. In (0, 3600]. Trackers give a new id to a person
  /// they lost and found again; an id missing for a few seconds is a person who stepped out of
  /// view or behind another, and keeps what the filter learned of them.
  double retire_after_s = 5.0;
  /// A body seen again after at least one frame unseen whose torso root lies farther than this,
  /// in metres, from where it was last seen is another person under the same id (trackers reuse
  /// slots): its filter starts over. In (0, 100].
  double restart_distance_m = 0.5;
  /// A new id may take over a body lost at most this long ago, in seconds, in [0, 3600] (0:
  /// never; a body retired sooner, by retire_after_s, has no filter left to take over).
  /// Trackers that lose two people give them new ids within a few frames; a second covers that
  /// with room, and the longer a body is away the less its constant-velocity prediction holds.
  double takeover_window_s = 1.0;
  /// A new id's torso root must lie within this, in metres, of where the lost body's root was
  /// heading (its last root plus its velocity over the last 0.3 s times the time away). Half
  /// a metre: a walker's error after a second of constant-velocity prediction, and less than
  /// two people standing side by side are apart (shoulder width, about 0.4-0.5 m, plus room).
  double takeover_distance_m = 0.5;
  /// The RMS, over the bones the new id shows confidently, of its observed length minus the
  /// lost body's learned one must be at most this, in metres, in (0, 1]. The tracker's
  /// per-frame length noise is 8-36 mm a bone (SD, KERAAL Kinect v2 CTK, ELK, RTK), so the same
  /// person's RMS is about 15-22 mm (median) and at most 34-45 mm in 99 % of frames (one trial
  /// each); 45 mm keeps those and refuses a person whose limbs are 20 % shorter (53-81 mm).
  /// Adults of similar size (within 10 %) are not told apart by their bones: the position test
  /// does that. docs/guide/multi.md has the measurement.
  double takeover_bone_tolerance_m = 0.045;

  static auto fields() {
    using C = MultiFilterConfig;
    return std::make_tuple(
        config_field("retire_after_s", &C::retire_after_s,
                     "a body unseen this long is retired; its id starts afresh if it returns",
                     Range{0.0, 3600.0, "seconds", true}),
        config_field("restart_distance_m", &C::restart_distance_m,
                     "a body back after a frame or more unseen whose torso root moved farther than "
                     "this starts over",
                     Range{0.0, 100.0, "metres", true}),
        config_field("takeover_window_s", &C::takeover_window_s,
                     "a new id may take over a body lost at most this long ago (and not yet "
                     "retired)",
                     Range{0.0, 3600.0, "seconds", false, " (0: never)"}),
        config_field("takeover_distance_m", &C::takeover_distance_m,
                     "a new id's torso root must lie this close to where the lost body was heading",
                     Range{0.0, 100.0, "metres", true}),
        config_field("takeover_bone_tolerance_m", &C::takeover_bone_tolerance_m,
                     "the RMS of the new id's observed bone lengths minus the lost body's learned "
                     "ones must be at most this",
                     Range{0.0, 1.0, "metres", true}));
  }
  /// Throws std::invalid_argument naming the field, its value and the allowed range.
  void validate() const;
};

/// One body of a tracker frame: (J, 3) positions in metres and (J,) confidences in [0, 1], as
/// PoseFilter::update takes them.
struct BodyFrame {
  BodyId id = 0;
  PositionsMatrix positions;
  Eigen::VectorXd confidence;
};

/// A performer's frames under one filter in a whole recording: from the frame it started in
/// (its first id first seen, back after being retired, or restarted) to the last frame it was
/// seen in, under its first id or any id that took it over, before it was retired or restarted,
/// or the recording ended.
struct BodySpan {
  /// The performer: the first tracker id it had.
  BodyId id = 0;
  /// The index in the recording of each frame the body is in, ascending.
  std::vector<std::size_t> frames;
  /// The body's place in each of those frames' lists of bodies.
  std::vector<std::size_t> slots;
};

/// The eight modelled bones' lengths (bone_names()), metres.
using BoneLengths = std::array<double, kBoneCount>;

/// The bookkeeping of MultiFilter on its own: which performers each frame starts, keeps,
/// retires and hands to a new tracker id. Apart from the filters so that a filter per body made
/// elsewhere (the Python Filter with its limb learner) follows the same rules.
///
/// A performer is keyed by the first tracker id it had. A new id takes over a performer lost
/// (unseen this frame) at most `takeover_window_s` ago, and keeps its filter, when all hold:
/// - the new id's torso root lies within `takeover_distance_m` of where the lost one's was
///   heading (its last root plus its root's velocity over its last 0.3 s times the time away);
/// - the RMS over the bones the new id shows (at least 4 of the 8, confident by Eq. (1)) of its
///   observed length minus the performer's learned one (set_bone_lengths) is at most
///   `takeover_bone_tolerance_m`;
/// - no other such pair with the same id or the same performer is as good, by the cost
///   distance / takeover_distance_m + RMS / takeover_bone_tolerance_m.
/// Otherwise a new id starts a performer of its own. A tracker that reuses an id which is still
/// a live performer's key (NiTE reuses its slots) ends that performer, and its body, if seen
/// under its later id, starts afresh under that id: keys stay unique.
class BodyRoster {
 public:
  /// What a frame changed. The caller drops the filters of `retired` first, then makes a fresh
  /// filter for each of `started` (a new performer, a retired id back, or an id restarted by
  /// restart_distance_m), replacing any it had, and feeds each body of the frame to the filter
  /// of its performer.
  struct Changes {
    std::vector<BodyId> retired;
    std::vector<BodyId> started;
    /// The performer of each body of the frame, in the frame's order.
    std::vector<BodyId> performers;
    /// (tracker id, performer) of each body that took over a lost performer in this frame.
    std::vector<std::pair<BodyId, BodyId>> taken_over;
  };

  /// The learned lengths of a performer after a body's frame, for spans(): called after each
  /// frame for each of its bodies with its performer, whether the performer's filter started in
  /// that frame, the frame's index and the body's slot in it.
  using Learner = std::function<BoneLengths(BodyId performer, bool started, std::size_t frame, std::size_t slot)>;

  /// `confidence_threshold` (Eq. (1)) decides when a body's torso root and bones are known.
  /// Throws std::invalid_argument if the config is invalid.
  BodyRoster(const SkeletonProfile& profile, const MultiFilterConfig& config,
             double confidence_threshold);

  /// One tracker frame at `t_s` seconds (strictly after the previous frame's). Checks every
  /// body as PoseFilter::update would (shapes, confidence in [0, 1], and check_units on the
  /// first frame of a body it starts) and that no id appears twice, before anything changes: a
  /// frame it accepts, each body's filter accepts too. Throws std::invalid_argument naming the
  /// bad argument; the roster is then unchanged.
  Changes observe(const std::vector<BodyFrame>& bodies, double t_s);

  /// The lengths a live performer's filter has learned, which a new id's observed ones must
  /// match to take it over; a performer whose lengths were never set is not taken over. Throws
  /// std::out_of_range for an id that is not a live performer, std::invalid_argument for a
  /// length that is not finite and positive.
  void set_bone_lengths(BodyId performer, const BoneLengths& bone_lengths_m);

  /// The spans into which a fresh roster of these settings splits a whole recording,
  /// `frames[k]` the bodies of the frame at `timestamps_s[k]`, in the order they start (a
  /// frame's in the order of its list), `learn` giving each performer's lengths as its filter
  /// would have learned them by then (none: nothing is taken over); this roster is not changed.
  /// Throws std::invalid_argument naming the bad argument ("timestamps[k] = ...",
  /// "frames[k]: bodies[b]...").
  std::vector<BodySpan> spans(const std::vector<std::vector<BodyFrame>>& frames,
                              const std::vector<double>& timestamps_s, const Learner& learn = {}) const;

  /// The live performers, ascending.
  std::vector<BodyId> ids() const;
  /// The tracker id a live performer has now; std::out_of_range otherwise.
  BodyId tracker_id(BodyId performer) const;
  std::size_t size() const { return tracks_.size(); }
  const MultiFilterConfig& config() const { return config_; }
  const SkeletonProfile& profile() const { return profile_; }

 private:
  struct Track {
    BodyId tracker_id = 0;
    double last_seen_s = 0.0;
    /// The torso root's confident places over the last 0.3 s seen, oldest first (the last one
    /// kept however old): where it was and where it was heading.
    std::deque<std::pair<double, Vec3>> roots;
    std::optional<BoneLengths> bone_lengths_m;
  };
  void check(const std::vector<BodyFrame>& bodies, double t_s) const;
  std::optional<Vec3> root_of(const BodyFrame& body) const;
  /// The cost of body `body` taking over `track` at `t_s`, or none if a test fails.
  std::optional<double> takeover_cost(const BodyFrame& body, const std::optional<Vec3>& root,
                                      const Track& track, double t_s) const;

  SkeletonProfile profile_;
  MultiFilterConfig config_;
  double confidence_threshold_;
  std::map<BodyId, Track> tracks_;  // by performer
  std::map<BodyId, BodyId> performer_of_;  // a live tracker id's performer
  std::optional<double> last_t_s_;
};

/// Algorithm 1 for every tracked person of a stream: one PoseFilter per performer, by the rules
/// of BodyRoster (a new id may take over a lost performer's filter, matched against the model's
/// bone lengths), keyed by the performer's first id. Each performer's poses are exactly those a
/// PoseFilter of its own would give on that performer's frames. Not thread-safe; one instance
/// per stream.
class MultiFilter {
 public:
  /// Every body's filter starts with `model` and `config`; `config.output_rate_hz` must be 0
  /// (one pose per input frame). Throws std::invalid_argument if a config or the model is
  /// invalid.
  MultiFilter(const SkeletonProfile& profile, const BodyModel& model, const FilterConfig& config,
              const MultiFilterConfig& multi_config = {});

  /// Filters one tracker frame at `t_s` seconds. `depth`, when not null, is the depth map that
  /// came with it, which every body's filter checks its observation against (PoseFilter::update).
  /// Returns, by performer (first id), the poses its filter released, oldest first: the one pose of this frame's update once the interpolation's delay
  /// has filled (a body is absent while it fills), and before it, for a body retired or
  /// restarted by this frame, the poses its old filter still held back (flushed). Throws
  /// std::invalid_argument naming the bad argument; nothing changes then.
  std::map<BodyId, std::vector<Pose>> update(const std::vector<BodyFrame>& bodies, double t_s,
                                             const DepthImage* depth = nullptr);

  /// Every live body's poses still held back by its filter's delay, by id; the stream then
  /// ends and every body is forgotten.
  std::map<BodyId, std::vector<Pose>> flush();

  /// Filters a whole recording, `frames[k]` the bodies of the frame at `timestamps_s[k]`, from
  /// a fresh state (this filter's stream is kept apart). Returns by body id what update() over
  /// the recording and then flush() release for it: each of its BodyRoster::spans through a
  /// fresh PoseFilter's filter_sequence, one after another. Throws std::invalid_argument naming
  /// the bad argument ("timestamps[k] = ...", "frames[k]: bodies[b]...").
  std::map<BodyId, Trajectory> filter_sequence(const std::vector<std::vector<BodyFrame>>& frames,
                                               const std::vector<double>& timestamps_s) const;

  /// The live ids, ascending.
  std::vector<BodyId> ids() const { return roster_.ids(); }
  /// Number of live filters.
  std::size_t size() const { return filters_.size(); }
  /// The filter of a live body; throws std::out_of_range naming the id otherwise.
  const PoseFilter& filter(BodyId id) const;
  const SkeletonProfile& profile() const { return profile_; }

 private:
  SkeletonProfile profile_;
  BodyModel model_;
  FilterConfig config_;
  BodyRoster roster_;
  std::map<BodyId, PoseFilter> filters_;
};

}  // namespace kinfilter
