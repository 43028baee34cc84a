#include "kinfilter/multi_filter.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>

namespace kinfilter {

namespace {

std::string body_name(std::size_t index) { return "bodies[" + std::to_string(index) + "]"; }

// The span of a body's last confident roots whose displacement is its velocity: long enough
// that the tracker's root jitter (about 1 cm a frame) gives a few cm/s, short enough that a
// walker's velocity is about constant over it.
constexpr double kVelocitySpan_s = 0.3;
// A new id must show at least this many of the eight bones to be matched against a lost body.
constexpr int kMinTakeoverBones = 4;

// Appends the rows of `more` to `to`, both of `more`'s width.
template <typename Matrix>
void append_rows(Matrix& to, const Matrix& more) {
  const Eigen::Index rows = to.rows();
  to.conservativeResize(rows + more.rows(), more.cols());
  to.bottomRows(more.rows()) = more;
}

// Moves `poses` to the end of `out[id]`, making the entry only when there are poses.
void append_poses(std::map<BodyId, std::vector<Pose>>& out, BodyId id, std::vector<Pose> poses) {
  if (poses.empty()) return;
  std::vector<Pose>& to = out[id];
  to.insert(to.end(), std::make_move_iterator(poses.begin()), std::make_move_iterator(poses.end()));
}

}  // namespace

void MultiFilterConfig::validate() const { validate_fields(*this, "multi_config"); }

BodyRoster::BodyRoster(const SkeletonProfile& profile, const MultiFilterConfig& config,
                       double confidence_threshold)
    : profile_(profile), config_(config), confidence_threshold_(confidence_threshold) {
  config_.validate();
  if (!(confidence_threshold >= 0.0 && confidence_threshold <= 1.0)) {
    std::ostringstream s;
    s << "confidence_threshold = " << confidence_threshold << ", expected a value in [0, 1]";
    throw std::invalid_argument(s.str());
  }
}

void BodyRoster::check(const std::vector<BodyFrame>& bodies, double t_s) const {
  // The frame's time and each body as every body's filter checks them (PoseFilter::check_frame).
  check_frame_time(t_s, last_t_s_);
  std::set<BodyId> seen;
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    const BodyFrame& body = bodies[b];
    if (!seen.insert(body.id).second) {
      throw std::invalid_argument(body_name(b) + ": body id " + std::to_string(body.id) +
                                  " appears twice in one frame");
    }
    try {
      check_observation(profile_, body.positions, body.confidence);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(body_name(b) + "." + e.what());
    }
  }
}

std::optional<Vec3> BodyRoster::root_of(const BodyFrame& body) const {
  const Vec3 root = body.positions.row(profile_.pelvis).transpose();
  // The same test of a usable joint as Eq. (1)'s gate: confident, finite and within reach.
  const bool usable = body.confidence[profile_.pelvis] >= confidence_threshold_ &&
                      root.allFinite() && root.cwiseAbs().maxCoeff() <= kMaxCoordinate_m;
  if (!usable) return std::nullopt;
  return root;
}

std::optional<double> BodyRoster::takeover_cost(const BodyFrame& body, const std::optional<Vec3>& root,
                                                const Track& track, double t_s) const {
  if (!root || track.roots.empty() || !track.bone_lengths_m) return std::nullopt;
  // Where the lost root was heading: constant velocity over the last kVelocitySpan_s seen.
  const auto& [last_t, last_root] = track.roots.back();
  Vec3 heading = last_root;
  const auto& [first_t, first_root] = track.roots.front();
  if (last_t > first_t) heading += (last_root - first_root) / (last_t - first_t) * (t_s - last_t);
  const double distance = (*root - heading).norm();
  if (!(distance <= config_.takeover_distance_m)) return std::nullopt;
  const auto observed = observed_bone_lengths(profile_, body.positions, body.confidence, confidence_threshold_);
  double sum = 0.0;
  int bones = 0;
  for (int i = 0; i < kBoneCount; ++i) {
    const double d = observed(0, i) - (*track.bone_lengths_m)[i];
    if (std::isnan(d)) continue;  // not observed confidently in this frame
    sum += d * d;
    ++bones;
  }
  // Fewer bones than half cannot tell two adults apart (one bone's noise is up to 41 mm).
  if (bones < kMinTakeoverBones) return std::nullopt;
  const double rms = std::sqrt(sum / bones);
  if (!(rms <= config_.takeover_bone_tolerance_m)) return std::nullopt;
  return distance / config_.takeover_distance_m + rms / config_.takeover_bone_tolerance_m;
}

BodyRoster::Changes BodyRoster::observe(const std::vector<BodyFrame>& bodies, double t_s) {
  check(bodies, t_s);
  const auto gone = [&](const Track& track) { return t_s - track.last_seen_s >= config_.retire_after_s; };
  Changes changes;
  std::set<BodyId> ending;  // performers whose filter ends in this frame
  const auto end = [&](BodyId performer) {
    if (ending.insert(performer).second) changes.retired.push_back(performer);
  };
  for (const auto& [id, track] : tracks_) {
    if (gone(track)) end(id);
  }
  const std::size_t count = bodies.size();
  std::vector<std::optional<Vec3>> roots(count);
  std::vector<std::optional<BodyId>> performer(count);  // none: starts a performer of its own
  std::set<BodyId> seen;                                 // performers whose tracker id is here
  for (std::size_t b = 0; b < count; ++b) {
    roots[b] = root_of(bodies[b]);
    const auto it = performer_of_.find(bodies[b].id);
    if (it == performer_of_.end() || ending.count(it->second)) continue;
    const BodyId p = it->second;
    const Track& track = tracks_.at(p);
    seen.insert(p);
    // Seen in the previous frame exactly when its last time is that frame's (the same double).
    const bool reappears = track.last_seen_s != *last_t_s_;
    if (reappears && roots[b] && !track.roots.empty() &&
        (*roots[b] - track.roots.back().second).norm() > config_.restart_distance_m) {
      end(p);  // another person under the same id
    } else {
      performer[b] = p;
    }
  }
  // The new ids against the performers lost within the window: a pair is taken when no other
  // pair sharing its id or its performer costs as little (so the order of the list is moot).
  if (config_.takeover_window_s > 0.0) {
    struct Pair {
      std::size_t body;
      BodyId performer;
      double cost;
    };
    std::vector<Pair> pairs;
    for (std::size_t b = 0; b < count; ++b) {
      if (performer[b]) continue;
      for (const auto& [p, track] : tracks_) {
        if (ending.count(p) || seen.count(p) || t_s - track.last_seen_s > config_.takeover_window_s) continue;
        if (const auto cost = takeover_cost(bodies[b], roots[b], track, t_s)) pairs.push_back({b, p, *cost});
      }
    }
    for (const Pair& pair : pairs) {
      bool best = true;
      for (const Pair& other : pairs) {
        if (&other != &pair && (other.body == pair.body || other.performer == pair.performer) &&
            other.cost <= pair.cost) {
          best = false;
        }
      }
      if (!best) continue;
      performer[pair.body] = pair.performer;
      changes.taken_over.emplace_back(bodies[pair.body].id, pair.performer);
    }
  }
  // A new performer under an id that is still a live one's key ends that one; its body, if
  // here under a later id, then starts afresh too (until no key is taken twice).
  for (bool again = true; again;) {
    again = false;
    for (std::size_t b = 0; b < count; ++b) {
      const BodyId key = bodies[b].id;
      if (performer[b] || !tracks_.count(key) || ending.count(key)) continue;
      end(key);
      again = true;
      for (std::size_t other = 0; other < count; ++other) {
        if (performer[other] == key) performer[other].reset();
      }
    }
  }
  changes.taken_over.erase(std::remove_if(changes.taken_over.begin(), changes.taken_over.end(),
                                          [&](const auto& taken) { return ending.count(taken.second) > 0; }),
                           changes.taken_over.end());
  for (std::size_t b = 0; b < count; ++b) {
    if (performer[b]) continue;
    // The first frame of a fresh filter, judged as that filter will judge it.
    try {
      check_units(profile_, bodies[b].positions);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(body_name(b) + "." + e.what());
    }
    changes.started.push_back(bodies[b].id);
  }
  // Every body's filter accepts the frame now: the roster changes.
  for (const BodyId p : ending) {
    const auto it = performer_of_.find(tracks_.at(p).tracker_id);
    if (it != performer_of_.end() && it->second == p) performer_of_.erase(it);
    tracks_.erase(p);
  }
  changes.performers.resize(count);
  for (std::size_t b = 0; b < count; ++b) {
    const BodyId id = bodies[b].id;
    const BodyId p = performer[b].value_or(id);
    changes.performers[b] = p;
    Track& track = tracks_[p];  // made for a fresh performer
    if (!performer[b] || track.tracker_id != id) {  // a fresh performer, or one taken over
      if (performer[b]) performer_of_.erase(track.tracker_id);
      track.tracker_id = id;
      performer_of_[id] = p;
    }
    track.last_seen_s = t_s;
    if (roots[b]) {
      track.roots.emplace_back(t_s, *roots[b]);
      while (track.roots.size() > 1 && t_s - track.roots.front().first > kVelocitySpan_s) track.roots.pop_front();
    }
  }
  last_t_s_ = t_s;
  return changes;
}

void BodyRoster::set_bone_lengths(BodyId performer, const BoneLengths& bone_lengths_m) {
  const auto it = tracks_.find(performer);
  if (it == tracks_.end()) {
    throw std::out_of_range("performer: " + std::to_string(performer) + " is not a live performer");
  }
  for (int i = 0; i < kBoneCount; ++i) {
    if (!(std::isfinite(bone_lengths_m[i]) && bone_lengths_m[i] > 0.0)) {
      std::ostringstream s;
      s << "bone_lengths_m[" << i << "] (" << bone_names()[i] << ") = " << bone_lengths_m[i]
        << ", expected a finite length > 0 in metres";
      throw std::invalid_argument(s.str());
    }
  }
  it->second.bone_lengths_m = bone_lengths_m;
}

BodyId BodyRoster::tracker_id(BodyId performer) const {
  const auto it = tracks_.find(performer);
  if (it == tracks_.end()) {
    throw std::out_of_range("performer: " + std::to_string(performer) + " is not a live performer");
  }
  return it->second.tracker_id;
}

std::vector<BodySpan> BodyRoster::spans(const std::vector<std::vector<BodyFrame>>& frames,
                                        const std::vector<double>& timestamps_s, const Learner& learn) const {
  if (timestamps_s.size() != frames.size()) {
    throw std::invalid_argument("timestamps: expected shape (" + std::to_string(frames.size()) +
                                ",), one per frame, got (" +
                                std::to_string(timestamps_s.size()) + ",)");
  }
  check_timestamps(Eigen::Map<const Eigen::VectorXd>(timestamps_s.data(),
                                                     static_cast<Eigen::Index>(timestamps_s.size())));
  // The same frames through the same rules as a stream: the spans are what update() sees.
  BodyRoster stream(profile_, config_, confidence_threshold_);
  std::vector<BodySpan> out;
  std::map<BodyId, std::size_t> open;  // a live id's span, by its index in `out`
  for (std::size_t k = 0; k < frames.size(); ++k) {
    Changes changes;
    try {
      changes = stream.observe(frames[k], timestamps_s[k]);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("frames[" + std::to_string(k) + "]: " + e.what());
    }
    for (const BodyId id : changes.retired) open.erase(id);
    for (const BodyId id : changes.started) {
      open[id] = out.size();
      out.push_back(BodySpan{id, {}, {}});
    }
    for (std::size_t b = 0; b < frames[k].size(); ++b) {
      const BodyId performer = changes.performers[b];
      BodySpan& span = out[open.at(performer)];
      span.frames.push_back(k);
      span.slots.push_back(b);
      if (learn) {
        const bool started = span.frames.size() == 1;
        stream.set_bone_lengths(performer, learn(performer, started, k, b));
      }
    }
  }
  return out;
}

std::vector<BodyId> BodyRoster::ids() const {
  std::vector<BodyId> out;
  out.reserve(tracks_.size());
  for (const auto& [id, track] : tracks_) out.push_back(id);
  return out;
}

MultiFilter::MultiFilter(const SkeletonProfile& profile, const BodyModel& model,
                         const FilterConfig& config, const MultiFilterConfig& multi_config)
    : profile_(profile),
      model_(model),
      config_(config),
      roster_(profile, multi_config, config.confidence_threshold) {
  // A throwaway filter validates the config and the model as every body's filter will.
  static_cast<void>(PoseFilter(profile_, model_, config_));
  if (config_.output_rate_hz != 0.0) {
    std::ostringstream s;
    s << "config.output_rate_hz = " << config_.output_rate_hz
      << ", expected 0: MultiFilter returns one pose per input frame";
    throw std::invalid_argument(s.str());
  }
}

std::map<BodyId, std::vector<Pose>> MultiFilter::update(const std::vector<BodyFrame>& bodies,
                                                       double t_s, const DepthImage* depth) {
  if (depth) depth->validate("depth");
  const BodyRoster::Changes changes = roster_.observe(bodies, t_s);
  std::map<BodyId, std::vector<Pose>> out;
  // A filter that goes gives up the poses its delay held back, before any of its successor's.
  const auto end = [&](BodyId id) {
    const auto it = filters_.find(id);
    if (it == filters_.end()) return;
    append_poses(out, id, it->second.flush());
    filters_.erase(it);
  };
  for (const BodyId id : changes.retired) end(id);
  for (const BodyId id : changes.started) {
    end(id);
    filters_.emplace(id, PoseFilter(profile_, model_, config_));
  }
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    const BodyId performer = changes.performers[b];
    PoseFilter& filter = filters_.at(performer);
    // The roster checked the frame as the filter does, so this update does not throw.
    append_poses(out, performer, filter.update(bodies[b].positions, bodies[b].confidence, t_s, depth));
    roster_.set_bone_lengths(performer, filter.model().bone_lengths_m);
  }
  return out;
}

std::map<BodyId, std::vector<Pose>> MultiFilter::flush() {
  std::map<BodyId, std::vector<Pose>> out;
  for (auto& [id, filter] : filters_) append_poses(out, id, filter.flush());
  filters_.clear();
  roster_ = BodyRoster(profile_, roster_.config(), config_.confidence_threshold);
  return out;
}

std::map<BodyId, Trajectory> MultiFilter::filter_sequence(
    const std::vector<std::vector<BodyFrame>>& frames,
    const std::vector<double>& timestamps_s) const {
  const long joints = profile_.joint_count();
  const PoseFilter batch(profile_, model_, config_);
  std::map<BodyId, Trajectory> out;
  // Every body's filter keeps the model's lengths: those are what a new id must match.
  const auto lengths = [&](BodyId, bool, std::size_t, std::size_t) { return model_.bone_lengths_m; };
  for (const BodySpan& span : roster_.spans(frames, timestamps_s, lengths)) {
    const long count = static_cast<long>(span.frames.size());
    PositionsMatrix positions(count * joints, 3);
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> confidence(count, joints);
    Eigen::VectorXd times(count);
    for (long i = 0; i < count; ++i) {
      const BodyFrame& body = frames[span.frames[i]][span.slots[i]];
      positions.middleRows(i * joints, joints) = body.positions;
      confidence.row(i) = body.confidence.transpose();
      times[i] = timestamps_s[span.frames[i]];
    }
    // filter_sequence starts from a fresh state each call: one span, one fresh filter.
    const Trajectory part =
        batch.filter_sequence(positions, confidence, times, PoseFilter::BoneLengthsMatrix(0, kBoneCount));
    Trajectory& to = out[span.id];
    to.timestamps_s.insert(to.timestamps_s.end(), part.timestamps_s.begin(), part.timestamps_s.end());
    append_rows(to.positions, part.positions);
    append_rows(to.joint_angles_rad, part.joint_angles_rad);
    append_rows(to.flags, part.flags);
  }
  return out;
}

const PoseFilter& MultiFilter::filter(BodyId id) const {
  const auto it = filters_.find(id);
  if (it == filters_.end()) {
    throw std::out_of_range("filter: body id " + std::to_string(id) + " has no live filter");
  }
  return it->second;
}

}  // namespace kinfilter
