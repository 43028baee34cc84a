#include "kinfilter/pose_filter.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "frame_stages.hpp"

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
      end_joints_(profile.joint_count(), 0),
      mirror_(mirror_groups(profile)),
      stages_(frame_stages(config)) {
  for (const auto& limb : profile_.limbs) end_joints_[limb.end] = 1;
  config_.validate();
  reset();
}

FilterModel::FilterModel(const SkeletonProfile& profile, const BodyModel& body_model, const CollisionConfig& config)
    : body(body_model), collision(profile, body_model, config) {}  // the collision model validates both


void StreamState::reset(int joints, const TrunkReferences& start) {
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
  trunk_references = start;
}

void PoseFilter::reset() { state_.reset(profile_.joint_count(), model_->body.trunk_references); }

void PoseFilter::set_bone_lengths(const std::array<double, kBoneCount>& bone_lengths_m) {
  // filter_sequence gives the learner's lengths every frame, and they mostly stand still.
  if (bone_lengths_m == model_->body.bone_lengths_m) return;
  std::shared_ptr<FilterModel> next;
  for (const auto& spare : spare_models_.models) {
    if (spare.use_count() == 1) {  // no keyframe, and not model_, holds it any more
      next = spare;
      break;
    }
  }
  if (!next) next = spare_models_.models.emplace_back(std::make_shared<FilterModel>(*model_));
  next->collision.set_bone_lengths(bone_lengths_m);  // checks them first, naming the bone
  next->body = model_->body;
  next->body.bone_lengths_m = bone_lengths_m;
  model_ = std::move(next);
}

void PoseFilter::set_segment_mesh(Segment segment, const Eigen::Ref<const PositionsMatrix>& vertices_m,
                                  const Eigen::Ref<const TrianglesMatrix>& triangles) {
  auto next = std::make_shared<FilterModel>(*model_);
  next->collision.set_segment_mesh(segment, vertices_m, triangles);
  model_ = std::move(next);
  spare_models_.models.clear();
}

void PoseFilter::check_frame(const Eigen::Ref<const PositionsMatrix>& positions,
                             const Eigen::Ref<const ConfidenceVector>& confidence,
                             std::optional<double> t_s, const DepthImage* depth) const {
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

std::vector<Pose> PoseFilter::update(const Eigen::Ref<const PositionsMatrix>& positions) {
  return update(positions, ConfidenceVector::Ones(profile_.joint_count()));
}

std::vector<Pose> PoseFilter::flush() {
  std::vector<Pose> out = emit(true);
  reset();
  return out;
}

}  // namespace kinfilter
