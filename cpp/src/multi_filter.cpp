#include "kinfilter/multi_filter.hpp"

#include <iterator>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>

namespace kinfilter {

namespace {

std::string body_name(std::size_t index) { return "bodies[" + std::to_string(index) + "]"; }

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

void MultiFilterConfig::validate() const {
  const auto check = [](const char* field, double value, bool ok, const char* range) {
    if (ok) return;
    std::ostringstream s;
    s << "multi_config." << field << " = " << value << ", expected " << range;
    throw std::invalid_argument(s.str());
  };
  check("retire_after_s", retire_after_s, retire_after_s > 0.0 && retire_after_s <= 3600.0,
        "seconds in (0, 3600]");
  check("restart_distance_m", restart_distance_m,
        restart_distance_m > 0.0 && restart_distance_m <= 100.0, "metres in (0, 100]");
}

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

BodyRoster::Changes BodyRoster::observe(const std::vector<BodyFrame>& bodies, double t_s) {
  check(bodies, t_s);
  const auto gone = [&](const Track& track) { return t_s - track.last_seen_s >= config_.retire_after_s; };
  Changes changes;
  for (const auto& [id, track] : tracks_) {
    if (gone(track)) changes.retired.push_back(id);
  }
  std::vector<std::optional<Vec3>> roots;
  roots.reserve(bodies.size());
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    const BodyFrame& body = bodies[b];
    roots.push_back(root_of(body));
    const auto it = tracks_.find(body.id);
    bool starts = it == tracks_.end() || gone(it->second);
    if (!starts) {
      const Track& track = it->second;
      // Seen in the previous frame exactly when its last time is that frame's (the same double).
      const bool reappears = track.last_seen_s != *last_t_s_;
      starts = reappears && roots.back() && track.last_root &&
               (*roots.back() - *track.last_root).norm() > config_.restart_distance_m;
    }
    if (!starts) continue;
    // The first frame of a fresh filter, judged as that filter will judge it.
    try {
      check_units(profile_, body.positions);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(body_name(b) + "." + e.what());
    }
    changes.started.push_back(body.id);
  }
  // Every body's filter accepts the frame now: the roster changes.
  for (const BodyId id : changes.retired) tracks_.erase(id);
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    Track& track = tracks_[bodies[b].id];
    track.last_seen_s = t_s;
    if (roots[b]) track.last_root = roots[b];
  }
  last_t_s_ = t_s;
  return changes;
}

std::vector<BodySpan> BodyRoster::spans(const std::vector<std::vector<BodyFrame>>& frames,
                                        const std::vector<double>& timestamps_s) const {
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
      BodySpan& span = out[open.at(frames[k][b].id)];
      span.frames.push_back(k);
      span.slots.push_back(b);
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
  for (const BodyFrame& body : bodies) {
    // The roster checked the frame as the filter does, so this update does not throw.
    append_poses(out, body.id, filters_.at(body.id).update(body.positions, body.confidence, t_s, depth));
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
  for (const BodySpan& span : roster_.spans(frames, timestamps_s)) {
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
