#pragma once
/// @file multi_filter.hpp
/// Several tracked people in one stream: one PoseFilter per body id, made when the id first
/// appears, kept while it is seen, retired when it has been gone a while.

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include "kinfilter/body_model.hpp"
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

/// A body's frames under one filter in a whole recording: from the frame its id started in
/// (first seen, back after being retired, or restarted) to the last frame it was seen in before
/// it was retired or restarted, or the recording ended.
struct BodySpan {
  BodyId id = 0;
  /// The index in the recording of each frame the body is in, ascending.
  std::vector<std::size_t> frames;
  /// The body's place in each of those frames' lists of bodies.
  std::vector<std::size_t> slots;
};

/// The bookkeeping of MultiFilter on its own: which bodies each frame starts, keeps and retires.
/// Apart from the filters so that a filter per body made elsewhere (the Python Filter with its
/// limb learner) follows the same rules.
class BodyRoster {
 public:
  /// What a frame changed. The caller drops the filters of `retired` first, then makes a fresh
  /// filter for each of `started` (a new id, a retired id back, or an id restarted by
  /// restart_distance_m), replacing any it had.
  struct Changes {
    std::vector<BodyId> retired;
    std::vector<BodyId> started;
  };

  /// `confidence_threshold` (Eq. (1)) decides when a body's torso root is known. Throws
  /// std::invalid_argument if the config is invalid.
  BodyRoster(const SkeletonProfile& profile, const MultiFilterConfig& config,
             double confidence_threshold);

  /// One tracker frame at `t_s` seconds (strictly after the previous frame's). Checks every
  /// body as PoseFilter::update would (shapes, confidence in [0, 1], and check_units on the
  /// first frame of a body it starts) and that no id appears twice, before anything changes: a frame it accepts, each body's filter accepts too. Throws
  /// std::invalid_argument naming the bad argument; the roster is then unchanged.
  Changes observe(const std::vector<BodyFrame>& bodies, double t_s);

  /// The spans into which a fresh roster of these settings splits a whole recording,
  /// `frames[k]` the bodies of the frame at `timestamps_s[k]`, in the order they start (a
  /// frame's in the order of its list); this roster is not changed. Throws
  /// std::invalid_argument naming the bad argument ("timestamps[k] = ...",
  /// "frames[k]: bodies[b]...").
  std::vector<BodySpan> spans(const std::vector<std::vector<BodyFrame>>& frames,
                              const std::vector<double>& timestamps_s) const;

  /// The live ids, ascending.
  std::vector<BodyId> ids() const;
  std::size_t size() const { return tracks_.size(); }
  const MultiFilterConfig& config() const { return config_; }
  const SkeletonProfile& profile() const { return profile_; }

 private:
  struct Track {
    double last_seen_s = 0.0;
    /// The torso root where it was last confidently seen, if ever.
    std::optional<Vec3> last_root;
  };
  void check(const std::vector<BodyFrame>& bodies, double t_s) const;
  std::optional<Vec3> root_of(const BodyFrame& body) const;

  SkeletonProfile profile_;
  MultiFilterConfig config_;
  double confidence_threshold_;
  std::map<BodyId, Track> tracks_;
  std::optional<double> last_t_s_;
};

/// Algorithm 1 for every tracked person of a stream: one PoseFilter per body id, by the rules
/// of BodyRoster. Each body's poses are exactly those a PoseFilter of its own would give on
/// that body's frames. Not thread-safe; one instance per stream.
class MultiFilter {
 public:
  /// Every body's filter starts with `model` and `config`; `config.output_rate_hz` must be 0
  /// (one pose per input frame). Throws std::invalid_argument if a config or the model is
  /// invalid.
  MultiFilter(const SkeletonProfile& profile, const BodyModel& model, const FilterConfig& config,
              const MultiFilterConfig& multi_config = {});

  /// Filters one tracker frame at `t_s` seconds. `depth`, when not null, is the depth map that
  /// came with it, which every body's filter checks its observation against (PoseFilter::update).
  /// Returns, by body id, the poses its filter released, oldest first: the one pose of this frame's update once the interpolation's delay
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
