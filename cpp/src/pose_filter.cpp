#include "kinfilter/pose_filter.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace kinfilter {

// Millimetres given as metres (a common mistake) make a body of 1700 "m" that the filter would
// quietly squeeze to the model's size; the median of the limb bones it can measure tells, and a
// single garbage joint (which spoils at most two of the eight) does not move it.
void check_units(const SkeletonProfile& profile, const Eigen::Ref<const PositionsMatrix>& p) {
  std::vector<double> lengths;
  const auto measure = [&](int a, int b) {
    // Finite is enough here, even beyond kMaxCoordinate_m: a body in millimetres lies there.
    if (p.row(a).allFinite() && p.row(b).allFinite()) lengths.push_back((p.row(a) - p.row(b)).norm());
  };
  for (const LimbJoints& limb : profile.limbs) {
    measure(limb.root, limb.middle);
    measure(limb.middle, limb.end);
  }
  // Fewer bones than half of them seen: too little to tell units from a few wild joints.
  if (lengths.size() < 4) return;
  const auto middle = lengths.begin() + static_cast<long>(lengths.size() / 2);
  std::nth_element(lengths.begin(), middle, lengths.end());
  if (*middle > kImplausibleBone_m) {
    std::ostringstream s;
    s << "positions: the first frame's limb bones measure " << *middle
      << " m (median), beyond any human's (a bone is at most " << BodyModel::max_bone_length_m
      << " m); positions are in metres: millimetres?";
    throw std::invalid_argument(s.str());
  }
}

Eigen::Matrix<double, Eigen::Dynamic, kBoneCount, Eigen::RowMajor> observed_bone_lengths(
    const SkeletonProfile& profile, const Eigen::Ref<const PositionsMatrix>& positions,
    const Eigen::Ref<const Eigen::VectorXd>& confidence, double confidence_threshold) {
  const Eigen::Index joints = profile.joint_count();
  if (confidence.size() != positions.rows()) {
    throw std::invalid_argument("confidence: expected " + std::to_string(positions.rows()) +
                                " values, one per joint of each frame, got " +
                                std::to_string(confidence.size()));
  }
  if (positions.rows() % joints != 0) {
    throw std::invalid_argument("positions: expected a multiple of " + std::to_string(joints) +
                                " joints (frames of profile '" + profile.name + "'), got " +
                                std::to_string(positions.rows()));
  }
  const Eigen::Index frames = positions.rows() / joints;
  const auto bones = profile.modelled_bones();
  Eigen::Matrix<double, Eigen::Dynamic, kBoneCount, Eigen::RowMajor> out(frames, kBoneCount);
  for (Eigen::Index t = 0; t < frames; ++t) {
    const Eigen::Index first = t * joints;
    const auto usable = [&](int j) {
      const auto row = static_cast<int>(first + j);
      return confidence[row] >= confidence_threshold && joint_present(positions, row);
    };
    for (int b = 0; b < kBoneCount; ++b) {
      const int root = bones[b][0], tip = bones[b][1];
      double length = std::numeric_limits<double>::quiet_NaN();
      if (usable(root) && usable(tip)) {
        const double dx = positions(first + tip, 0) - positions(first + root, 0);
        const double dy = positions(first + tip, 1) - positions(first + root, 1);
        const double dz = positions(first + tip, 2) - positions(first + root, 2);
        const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
        if (d >= BodyModel::min_bone_length_m && d <= BodyModel::max_bone_length_m) length = d;
      }
      out(t, b) = length;
    }
  }
  return out;
}

const std::array<std::string, kLimbCount * kAnglesPerLimb>& joint_angle_names() {
  static const auto names = [] {
    std::array<std::string, kLimbCount * kAnglesPerLimb> n;
    for (const Limb limb : kLimbs) {
      const int l = index_of(limb);
      const std::string side = is_left(limb) ? "left" : "right";
      const std::string root = (is_arm(limb) ? "shoulder_" : "hip_") + side;
      const std::string middle = (is_arm(limb) ? "elbow_" : "knee_") + side;
      n[kAnglesPerLimb * l + 0] = root + "_elevation_plane";
      n[kAnglesPerLimb * l + 1] = root + "_elevation";
      n[kAnglesPerLimb * l + 2] = root + "_rotation";
      n[kAnglesPerLimb * l + 3] = middle + "_flexion";
    }
    return n;
  }();
  return names;
}

PoseFilter::PoseFilter(const SkeletonProfile& profile, const BodyModel& model,
                       const FilterConfig& config)
    : profile_(profile),
      config_(config),
      model_(std::make_shared<const FilterModel>(profile, model, config.collision)),
      unit_weights_(Eigen::VectorXd::Ones(profile.joint_count())),
      head_joints_(head_joints(profile)),
      end_joints_(profile.joint_count(), 0) {
  for (const auto& limb : profile_.limbs) end_joints_[limb.end] = 1;
  config_.validate();
  reset();
}

FilterModel::FilterModel(const SkeletonProfile& profile, const BodyModel& body_model, const CollisionConfig& config)
    : body(body_model), collision(profile, body_model, config) {}  // the collision model validates both

std::shared_ptr<const FilterModel> FilterModel::with_bone_lengths(
    const std::shared_ptr<const FilterModel>& model, const std::array<double, kBoneCount>& bone_lengths_m) {
  // filter_sequence gives the learner's lengths every frame, and they mostly stand still.
  if (bone_lengths_m == model->body.bone_lengths_m) return model;
  auto next = std::make_shared<FilterModel>(*model);
  next->collision.set_bone_lengths(bone_lengths_m);  // checks them first, naming the bone
  next->body.bone_lengths_m = bone_lengths_m;
  return next;
}

void StreamState::reset(int joints) {
  keyframes.clear();
  smoothed.clear();
  keyframe_count = 0;
  smoothed_count = 0;
  emitted_keyframes = 0;
  output_samples = 0;
  first_t_s.reset();
  last_input_t_s.reset();
  clock_base_s = 0.0;
  clock_steps = 0;
  last_observed_from_root.assign(joints, std::nullopt);
  blend_from_root.assign(joints, Vec3::Zero());
  rejected.assign(joints, false);
  stand_in_start.assign(joints, StandInStart{});
  clavicles = {};
  girdle = {};
}

void PoseFilter::reset() { state_.reset(profile_.joint_count()); }

void PoseFilter::set_bone_lengths(const std::array<double, kBoneCount>& bone_lengths_m) {
  model_ = FilterModel::with_bone_lengths(model_, bone_lengths_m);
}

void PoseFilter::set_segment_mesh(Segment segment, const Eigen::Ref<const PositionsMatrix>& vertices_m,
                                  const Eigen::Ref<const TrianglesMatrix>& triangles) {
  auto next = std::make_shared<FilterModel>(*model_);
  next->collision.set_segment_mesh(segment, vertices_m, triangles);
  model_ = std::move(next);
}

void PoseFilter::check_frame(const Eigen::Ref<const PositionsMatrix>& positions,
                             const Eigen::Ref<const ConfidenceVector>& confidence,
                             std::optional<double> t_s, const DepthFrame* depth) const {
  check_observation(profile_, positions, confidence);
  // Without t_s, the default clock: one period after the previous frame.
  if (t_s) check_frame_time(*t_s, state_.last_input_t_s);
  if (starts_stream(frame_time(t_s))) check_units(profile_, positions);
  if (depth) depth->validate("depth");
}

double PoseFilter::frame_time(std::optional<double> t_s) const {
  // The default clock counts periods from the last given timestamp (or 0) instead of adding them,
  // so a stream without timestamps gets exactly filter_sequence's k / default_rate_hz.
  if (t_s) return *t_s;
  const long steps = state_.last_input_t_s ? state_.clock_steps + 1 : 0;
  return state_.clock_base_s + static_cast<double>(steps) / config_.default_rate_hz;
}

bool PoseFilter::starts_stream(double t_s) const {
  return !state_.last_input_t_s || (config_.output_rate_hz > 0.0 && t_s - *state_.last_input_t_s > config_.max_gap_s);
}

std::vector<Pose> PoseFilter::update(const Eigen::Ref<const PositionsMatrix>& positions,
                                     const Eigen::Ref<const ConfidenceVector>& confidence,
                                     std::optional<double> t_s, const DepthFrame* depth) {
  // The clock as frame_time() reads it.
  const long steps = t_s ? 0 : (state_.last_input_t_s ? state_.clock_steps + 1 : 0);
  const double base = t_s ? *t_s : state_.clock_base_s;
  const double time = frame_time(t_s);
  check_frame(positions, confidence, time, depth);
  // Nothing below throws: the state changes only for an accepted frame.
  // A gap filled at the output rate would cost one pose per tick (10^5 for 1000 s at 100 Hz):
  // the stream before it ends instead, and this frame begins the next.
  std::vector<Pose> out;
  if (state_.last_input_t_s && starts_stream(time)) out = flush();
  state_.keyframes.push_back(solve_keyframe(positions, confidence, time, depth));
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

std::vector<Pose> PoseFilter::update(const Eigen::Ref<const PositionsMatrix>& positions) {
  return update(positions, ConfidenceVector::Ones(profile_.joint_count()));
}

std::vector<Pose> PoseFilter::flush() {
  std::vector<Pose> out = emit(true);
  reset();
  return out;
}

Keyframe PoseFilter::solve_keyframe(const Eigen::Ref<const PositionsMatrix>& given,
                                                const Eigen::Ref<const ConfidenceVector>& given_confidence,
                                                double t_s, const DepthFrame* depth) {
  const int joints = profile_.joint_count();
  const Keyframe* previous = state_.keyframes.empty() ? nullptr : &state_.keyframes.back();
  const Keyframe* before = state_.keyframes.size() >= 2 ? &state_.keyframes[state_.keyframes.size() - 2] : nullptr;
  const double dt_s = previous ? t_s - previous->t_s : 0.0;
  Keyframe k = std::move(work_.solved);
  k.t_s = t_s;
  k.flags.assign(joints, 0);
  k.input = given;
  k.model = model_;
  // The frame's working copies, in storage the filter keeps from frame to frame.
  PositionsMatrix& positions = work_.positions;
  positions = given;
  ConfidenceVector& confidence = work_.confidence;
  confidence = given_confidence;
  JointMask& usable = work_.usable;
  usable.resize(joints);
  for (int j = 0; j < joints; ++j) usable[j] = joint_present(positions, j);

  // A left/right swap of the tracker's is undone before anything reads the observation.
  if (config_.trust.enabled && previous) {
    JointMask& swapped = work_.swapped;
    repair_side_swaps(profile_, config_.trust, previous->positions, positions, confidence, usable, swapped);
    for (int j = 0; j < joints; ++j) {
      if (swapped[j]) k.flags[j] |= flag_swap_repaired;
    }
  }

  // A joint in front of the surface the camera saw goes back along its ray before the model's
  // tests and Eq. (1) read it (after the swap repair: a repaired side is checked where it now is).
  if (depth) {
    const JointMask moved = depth_check(profile_, model_->collision, *depth, positions, usable);
    for (int j = 0; j < joints; ++j) {
      if (moved[j]) k.flags[j] |= flag_depth_repaired;
    }
  }

  // The torso root O: positions are taken relative to it (Sec. 3). The model's tests do not
  // judge the trunk, so the tracker's confidence alone decides here.
  JointMask& tracked = work_.tracked;
  tracked.resize(joints);
  for (int j = 0; j < joints; ++j) tracked[j] = usable[j] && confidence[j] >= config_.confidence_threshold;
  Vec3 root = Vec3::Zero();
  if (tracked[profile_.pelvis]) {
    root = positions.row(profile_.pelvis).transpose();
  } else if (previous) {
    root = previous->positions.row(profile_.pelvis).transpose();
  } else {
    int count = 0;
    for (int j = 0; j < joints; ++j) {
      if (tracked[j]) {
        root += positions.row(j).transpose();
        ++count;
      }
    }
    if (count > 0) root /= count;
  }

  // A neck the tracker threw aside goes back between the shoulders before they are judged by it.
  const double neck_trust = repair_neck(profile_, config_.trust, head_joints_, positions, tracked, state_.clavicles, state_.girdle);
  if (tracked[profile_.neck] && confidence[profile_.neck] * neck_trust < config_.confidence_threshold) {
    k.flags[profile_.neck] |= flag_distrusted;
    if (tracked[profile_.head]) k.flags[profile_.head] |= flag_distrusted;
  }
  // A shoulder the tracker lost goes toward its learned place before its arm is judged or placed.
  const std::array<double, 2> shoulder_trust =
      repair_shoulders(profile_, config_.trust, positions, tracked, state_.clavicles);
  for (const Limb arm : kArms) {
    const int shoulder = profile_.limb(arm).root;
    if (tracked[shoulder] && confidence[shoulder] * shoulder_trust[index_of(arm)] < config_.confidence_threshold) {
      k.flags[shoulder] |= flag_distrusted;
    }
  }

  // The model's trust in each observation multiplies the tracker's confidence, in the gate of
  // Eq. (1) and in the `fit` weights.
  std::vector<double>& trust = work_.trust;
  if (!config_.trust.enabled) {
    trust.assign(joints, 1.0);
  } else {
    bool trunk_seen = usable[profile_.pelvis] && usable[profile_.neck];
    for (const auto& limb : profile_.limbs) trunk_seen = trunk_seen && usable[limb.root];
    const std::optional<Frames> frames =
        trunk_seen ? std::optional<Frames>(side_frames(positions)) : std::nullopt;
    std::vector<std::optional<Vec3>>& previous_from_root = work_.previous_from_root;
    previous_from_root.clear();
    if (previous) {
      for (int j = 0; j < joints; ++j) {
        previous_from_root.push_back(state_.rejected[j] ? std::nullopt : state_.last_observed_from_root[j]);
      }
    }
    observation_trust(profile_, model_->body, config_.trust, positions, usable, frames ? frames->side : nullptr,
                      previous_from_root, root, dt_s, trust);
  }
  JointMask& confident = work_.confident;
  confident.resize(joints);
  Eigen::VectorXd& weight = work_.weight;
  weight.resize(joints);
  for (int j = 0; j < joints; ++j) {
    const double c = confidence[j] * trust[j];
    confident[j] = tracked[j] && c >= config_.confidence_threshold;
    if (tracked[j] && !confident[j]) k.flags[j] |= flag_distrusted;
    weight[j] = confident[j] ? std::max(c, config_.held_weight) : config_.held_weight;
  }
  const auto from_root = [&](const Keyframe& f, int j) {
    return Vec3(f.positions.row(j).transpose() - f.positions.row(profile_.pelvis).transpose());
  };
  const bool predict = config_.stand_in.mode == StandInMode::predict;
  // A stand-in starts where the model last had the joint, moving as it moved then (at most as
  // fast as a limb moves).
  const auto start_stand_in = [&](int j) {
    StandInStart start{from_root(*previous, j), Vec3::Zero(), previous->t_s};
    if (before && previous->t_s > before->t_s) {
      start.velocity_m_s = (start.from_root - from_root(*before, j)) / (previous->t_s - before->t_s);
      const double speed = start.velocity_m_s.norm();
      if (speed > config_.trust.max_speed_m_s) start.velocity_m_s *= config_.trust.max_speed_m_s / speed;
    }
    state_.stand_in_start[j] = start;
  };
  const auto predicted_from_root = [&](int j) {
    return predict_from_root(state_.stand_in_start[j], t_s, config_.stand_in.decay_s);
  };

  // Eq. (1): below the threshold a stand-in takes the joint's place, relative to the torso root:
  // `hold` as published (an end effector its previous observed value, any other joint the
  // model's previous value), or `predict` (the model's recent motion, decaying to rest).
  PositionsMatrix& gated = work_.gated;
  gated.resize(joints, 3);
  for (int j = 0; j < joints; ++j) {
    if (confident[j]) {
      Vec3 seen = positions.row(j).transpose();
      if (predict && previous) {
        // Back from a stand-in, the observation is reached through a decaying offset, not a jump.
        // (A joint never observed before had no stand-in worth blending from.)
        const bool returning = state_.rejected[j] && !(previous->flags[j] & flag_no_data);
        state_.blend_from_root[j] = returning ? Vec3(predicted_from_root(j) - (seen - root))
                                        : Vec3(state_.blend_from_root[j] * blend_remaining(dt_s, config_.stand_in.decay_s));
        seen += state_.blend_from_root[j];
      }
      gated.row(j) = seen.transpose();
      k.flags[j] |= flag_observed;
      continue;
    }
    state_.blend_from_root[j] = Vec3::Zero();
    const std::uint16_t kept = k.flags[j] & (flag_distrusted | flag_swap_repaired | flag_depth_repaired);
    if (!previous) {
      gated.row(j) = root.transpose();
      k.flags[j] = kept | flag_no_data;
      continue;
    }
    k.flags[j] = kept | ((previous->flags[j] & flag_no_data) ? flag_no_data : flag_held);
    if (predict) {
      if (!state_.rejected[j]) start_stand_in(j);
      gated.row(j) = (root + predicted_from_root(j)).transpose();
    } else if (end_joints_[j] && state_.last_observed_from_root[j]) {
      k.flags[j] = kept | flag_held;
      gated.row(j) = (root + *state_.last_observed_from_root[j]).transpose();
    } else {
      gated.row(j) = (root + from_root(*previous, j)).transpose();
    }
  }
  for (int j = 0; j < joints; ++j) {
    if (confident[j]) state_.last_observed_from_root[j] = Vec3(positions.row(j).transpose() - root);
    state_.rejected[j] = !confident[j];
  }

  k.positions = gated;
  place_limbs(k.positions, k.flags, k.angles, gated, weight, *model_, config_.placement, previous, work_.scenes);
  place_followers(k.positions, gated);
  // A keyframe the smoother takes is flagged `corrected` as smoothed, not as solved.
  if (!config_.smoother.enabled()) mark_corrected(k.input, k.positions, k.flags);
  return k;
}

void PoseFilter::mark_corrected(const PositionsMatrix& input, const PositionsMatrix& positions,
                                std::vector<std::uint16_t>& flags) const {
  for (int j = 0; j < profile_.joint_count(); ++j) {
    if (joint_present(input, j) &&
        (positions.row(j) - input.row(j)).squaredNorm() > kMovedTolerance_m * kMovedTolerance_m) {
      flags[j] |= flag_corrected;
    }
  }
}

}  // namespace kinfilter
