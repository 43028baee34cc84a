// The output side of Algorithm 1 (lines 7-11): joints with no role placed on their segment, each
// solved keyframe smoothed inside the interpolation's delay, the poses released at the input rate
// or at a requested one, and whole sequences.
#include <Eigen/Geometry>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "frame_stages.hpp"

namespace kinfilter {

namespace {

// Two times this close are one instant: a frame time a span away is found by subtraction, which
// rounds, so a keyframe exactly at the span's edge is kept by the smoother either way.
constexpr double kSameTime_s = 1e-9;

}  // namespace

void place_followers(const SkeletonProfile& profile, PositionsMatrix& out, const PositionsMatrix& seen) {
  // Joints with no role turn rigidly with their segment. Followers of one segment come in a row
  // (a hand's three): its turn is made once for them, while none of them moves its ends.
  const FollowerJoint* turned = nullptr;
  Eigen::Quaterniond turn;
  for (const auto& f : profile.followers) {
    if (!turned || f.base != turned->base || f.anchor != turned->anchor || turned->joint == f.base ||
        turned->joint == f.anchor) {
      const Vec3 before = seen.row(f.anchor).transpose() - seen.row(f.base).transpose();
      const Vec3 after = out.row(f.anchor).transpose() - out.row(f.base).transpose();
      turn = Eigen::Quaterniond::FromTwoVectors(before, after);
    }
    turned = &f;
    const Vec3 offset = seen.row(f.joint).transpose() - seen.row(f.anchor).transpose();
    out.row(f.joint) = (out.row(f.anchor).transpose() + turn * offset).transpose();
  }
}

void stage_followers(const FrameContext& c, StreamState&, FrameWork& w) {
  place_followers(c.profile, w.keyframe.positions, w.gated);
}

void mark_corrected(const SkeletonProfile& profile, const PositionsMatrix& input, const PositionsMatrix& positions,
                    std::vector<std::uint16_t>& flags) {
  for (int j = 0; j < profile.joint_count(); ++j) {
    if (joint_present(input, j) &&
        (positions.row(j) - input.row(j)).squaredNorm() > kMovedTolerance_m * kMovedTolerance_m) {
      flags[j] |= flag_corrected;
    }
  }
}

void stage_corrected(const FrameContext& c, StreamState&, FrameWork& w) {
  mark_corrected(c.profile, w.keyframe.input, w.keyframe.positions, w.keyframe.flags);
}

Keyframe PoseFilter::smoothed_keyframe(long index) {
  const long start = state_.keyframe_count - static_cast<long>(state_.keyframes.size());
  const Keyframe& centre = state_.keyframes[index - start];
  if (!config_.smoother.enabled()) return centre;
  // The local quadratic fit through the keyframes of the span and the look-ahead (smoother.hpp).
  const long lookahead = interpolation_delay_frames(config_.interpolation);
  std::vector<double>& times = work_.smoother_times;
  std::vector<const Keyframe*>& used = work_.smoother_keyframes;
  times.clear();
  used.clear();
  for (long i = start; i < state_.keyframe_count && i <= index + lookahead; ++i) {
    const Keyframe& f = state_.keyframes[i - start];
    if (f.t_s < centre.t_s - config_.smoother.span_s - kSameTime_s) continue;
    times.push_back(f.t_s);
    used.push_back(&f);
  }
  std::vector<double>& w = work_.smoother_weights;
  local_quadratic_weights(times, centre.t_s, w);
  PositionsMatrix& fitted = work_.smoother_fitted;
  fitted = w[0] * used[0]->positions;
  for (std::size_t i = 1; i < used.size(); ++i) fitted += w[i] * used[i]->positions;
  // In the model's coordinates: the trunk's joints as positions, and each limb bone as its
  // direction, fitted with the same weights and laid from the fitted root with the keyframe's
  // bone length, so no fit can shorten a bone. The directions are the camera frame's: taken in
  // the trunk's own frame, the tracker's shake of the shoulders would swing the hands with it.
  Keyframe out = std::move(work_.smoothed);
  out.t_s = centre.t_s;
  out.positions = fitted;
  out.angles = centre.angles;
  out.flags = centre.flags;
  out.input.resize(0, 3);
  out.model = centre.model;
  PositionsMatrix& chained = out.positions;
  // Once the learner is done the window's keyframes share their bone lengths, and each bone's
  // fitted direction is the fitted joints' difference, with no sum of its own.
  const std::array<double, kBoneCount>& lengths = centre.model->body.bone_lengths_m;
  bool one_length = true;
  for (const Keyframe* f : used) one_length = one_length && f->model->body.bone_lengths_m == lengths;
  for (const Limb limb : kLimbs) {
    const LimbJoints& j = profile_.limb(limb);
    const int upper = 2 * index_of(limb);
    const auto fitted_bone = [&](int from, int to, int bone) {
      Vec3 direction = Vec3::Zero();
      if (one_length) {
        direction = (fitted.row(to) - fitted.row(from)).transpose() / lengths[bone];
      } else {
        for (std::size_t i = 0; i < used.size(); ++i) {
          const PositionsMatrix& p = used[i]->positions;
          direction += (w[i] / used[i]->model->body.bone_lengths_m[bone]) * (p.row(to) - p.row(from)).transpose();
        }
      }
      return Vec3(lengths[bone] * unit_or_else(direction, [&] {
                    return Vec3((centre.positions.row(to) - centre.positions.row(from)).transpose().normalized());
                  }));
    };
    chained.row(j.middle) = chained.row(j.root) + fitted_bone(j.root, j.middle, upper).transpose();
    chained.row(j.end) = chained.row(j.middle) + fitted_bone(j.middle, j.end, upper + 1).transpose();
  }
  // The chains go through the model again (their limits and self-collision), so the output
  // stays exactly valid, with the model the keyframe was solved with: while the learner still
  // learns, the filter's lengths have moved on by the look-ahead. place_limbs reads the chains
  // from a copy, since it writes the pose as it places each limb.
  work_.smoother_laid = chained;
  place_limbs(profile_, config_, *centre.model, Placement::angles, work_.smoother_laid, unit_weights_,
              state_.smoothed.empty() ? nullptr : &state_.smoothed.back(), out.positions, out.flags, out.angles,
              work_.scenes);
  place_followers(profile_, out.positions, fitted);
  mark_corrected(profile_, centre.input, out.positions, out.flags);
  return out;
}

Pose PoseFilter::interpolated_pose(double t_s) {
  // The output keyframes around t_s: k1.t_s < t_s < k2.t_s.
  std::size_t i2 = 1;
  while (i2 + 1 < state_.smoothed.size() && state_.smoothed[i2].t_s < t_s) ++i2;
  const Keyframe& k1 = state_.smoothed[i2 - 1];
  const Keyframe& k2 = state_.smoothed[i2];
  const KeyframeView v1{k1.t_s, &k1.positions};
  const KeyframeView v2{k2.t_s, &k2.positions};
  std::optional<KeyframeView> v0, v3;
  if (i2 >= 2) v0 = KeyframeView{state_.smoothed[i2 - 2].t_s, &state_.smoothed[i2 - 2].positions};
  if (i2 + 1 < state_.smoothed.size()) v3 = KeyframeView{state_.smoothed[i2 + 1].t_s, &state_.smoothed[i2 + 1].positions};
  const PositionsMatrix spline = interpolate(config_.interpolation, v0 ? &*v0 : nullptr, v1, v2,
                                             v3 ? &*v3 : nullptr, t_s);
  // Algorithm 1, line 9: the interpolated pose goes through the model again (IK, joint limits
  // and self-collision, in place_limbs).
  Pose pose;
  pose.t_s = t_s;
  pose.positions = spline;
  const Keyframe& nearest = (t_s - k1.t_s) <= (k2.t_s - t_s) ? k1 : k2;
  pose.flags.resize(nearest.flags.size());
  for (std::size_t j = 0; j < pose.flags.size(); ++j) {
    pose.flags[j] = flag_interpolated |
                    (nearest.flags[j] & (flag_observed | flag_held | flag_no_data | flag_corrected |
                                     flag_distrusted | flag_swap_repaired | flag_depth_repaired));
  }
  place_limbs(profile_, config_, *model_, Placement::paper, spline, unit_weights_, &k1, pose.positions, pose.flags,
              pose.joint_angles_rad, work_.scenes);
  return pose;
}

std::vector<Pose> PoseFilter::emit(bool final) {
  std::vector<Pose> out;
  const long delay = final ? 0 : interpolation_delay_frames(config_.interpolation);
  // Each keyframe is smoothed once its look-ahead has come (at the end of the stream, with what
  // came); without the smoother it is final as solved.
  const long lookahead = config_.smoother.enabled() ? delay : 0;
  for (; state_.smoothed_count <= state_.keyframe_count - 1 - lookahead; ++state_.smoothed_count) {
    state_.smoothed.push_back(smoothed_keyframe(state_.smoothed_count));
    if (state_.smoothed.size() > kKeyframeHistory) {
      work_.smoothed = std::move(state_.smoothed.front());
      state_.smoothed.pop_front();
    }
  }
  // The solved keyframes the smoother's span still needs, and the two the gate reads.
  while (state_.keyframes.size() > kKeyframeHistory) {
    const long front = state_.keyframe_count - static_cast<long>(state_.keyframes.size());
    if (front >= state_.smoothed_count) break;
    const double next_t_s = state_.smoothed_count < state_.keyframe_count
                                ? state_.keyframes[state_.smoothed_count - front].t_s
                                : state_.keyframes.back().t_s;
    if (state_.keyframes.front().t_s >= next_t_s - config_.smoother.span_s - kSameTime_s) break;
    work_.solved = std::move(state_.keyframes.front());
    state_.keyframes.pop_front();
  }
  const long newest_final = state_.keyframe_count - 1 - delay;  // index of the last keyframe to emit
  if (newest_final < 0) return out;
  const long buffer_start = state_.smoothed_count - static_cast<long>(state_.smoothed.size());
  if (config_.output_rate_hz <= 0.0) {
    for (; state_.emitted_keyframes <= newest_final; ++state_.emitted_keyframes) {
      const Keyframe& k = state_.smoothed[state_.emitted_keyframes - buffer_start];
      out.push_back(Pose{k.t_s, k.positions, k.angles, k.flags});
    }
    return out;
  }
  const double horizon = state_.smoothed[newest_final - buffer_start].t_s;
  while (true) {
    // Sample times from the first frame's clock, without accumulating rounding.
    const double t = *state_.first_t_s + static_cast<double>(state_.output_samples) / config_.output_rate_hz;
    if (t > horizon + 1e-9) break;
    const Keyframe* exact = nullptr;
    for (const Keyframe& k : state_.smoothed) {
      if (std::abs(k.t_s - t) <= 1e-9) exact = &k;
    }
    out.push_back(exact ? Pose{t, exact->positions, exact->angles, exact->flags} : interpolated_pose(t));
    ++state_.output_samples;
  }
  return out;
}

void PoseFilter::check_sequence(
    const Eigen::Ref<const PositionsMatrix>& positions,
    const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>&
        confidence,
    const Eigen::Ref<const Eigen::VectorXd>& timestamps_s,
    const Eigen::Ref<const BoneLengthsMatrix>& bone_lengths_m) const {
  const long joints = profile_.joint_count();
  if (positions.rows() % joints != 0) {
    throw std::invalid_argument("positions: expected (T * " + std::to_string(joints) +
                                ", 3) rows for profile '" + profile_.name + "', got " +
                                std::to_string(positions.rows()));
  }
  const long frames = positions.rows() / joints;
  if (confidence.size() != 0 && (confidence.rows() != frames || confidence.cols() != joints)) {
    throw std::invalid_argument("confidence: expected shape (" + std::to_string(frames) + ", " +
                                std::to_string(joints) + "), got (" +
                                std::to_string(confidence.rows()) + ", " +
                                std::to_string(confidence.cols()) + ")");
  }
  if (timestamps_s.size() != 0 && timestamps_s.size() != frames) {
    throw std::invalid_argument("timestamps: expected shape (" + std::to_string(frames) +
                                ",), got (" + std::to_string(timestamps_s.size()) + ",)");
  }
  if (bone_lengths_m.rows() != 0 && bone_lengths_m.rows() != frames) {
    throw std::invalid_argument("bone_lengths_m: expected shape (" + std::to_string(frames) +
                                ", " + std::to_string(kBoneCount) + "), got (" +
                                std::to_string(bone_lengths_m.rows()) + ", " +
                                std::to_string(kBoneCount) + ")");
  }
  check_timestamps(timestamps_s);
}

void check_timestamps(const Eigen::Ref<const Eigen::VectorXd>& timestamps_s) {
  for (long k = 0; k < timestamps_s.size(); ++k) {
    if (!std::isfinite(timestamps_s[k]) || (k > 0 && !(timestamps_s[k] > timestamps_s[k - 1]))) {
      std::ostringstream s;
      s << "timestamps[" << k << "] = " << timestamps_s[k] << ", expected a finite time in seconds";
      if (k > 0) s << " after timestamps[" << k - 1 << "] = " << timestamps_s[k - 1];
      throw std::invalid_argument(s.str());
    }
  }
}

Trajectory PoseFilter::filter_sequence(
    const Eigen::Ref<const PositionsMatrix>& positions,
    const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>&
        confidence,
    const Eigen::Ref<const Eigen::VectorXd>& timestamps_s,
    const Eigen::Ref<const BoneLengthsMatrix>& bone_lengths_m) const {
  check_sequence(positions, confidence, timestamps_s, bone_lengths_m);
  const long joints = profile_.joint_count();
  const long frames = positions.rows() / joints;
  PoseFilter run(profile_, model_->body, config_);
  run.model_ = model_;  // the user's meshes
  std::vector<Pose> poses;
  poses.reserve(config_.output_rate_hz > 0.0 ? 0 : frames);
  const ConfidenceVector all_tracked = ConfidenceVector::Ones(joints);
  for (long t = 0; t < frames; ++t) {
    try {
      if (bone_lengths_m.rows() != 0) {
        std::array<double, kBoneCount> lengths;
        for (int b = 0; b < kBoneCount; ++b) lengths[b] = bone_lengths_m(t, b);
        run.set_bone_lengths(lengths);
      }
      const double t_s = timestamps_s.size() != 0 ? timestamps_s[t]
                                                  : static_cast<double>(t) / config_.default_rate_hz;
      const auto frame = positions.middleRows(t * joints, joints);
      std::vector<Pose> ready =
          confidence.size() != 0
              ? run.update(frame, confidence.row(t).transpose(), t_s)
              : run.update(frame, all_tracked, t_s);
      for (auto& p : ready) poses.push_back(std::move(p));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("frame " + std::to_string(t) + ": " + e.what());
    }
  }
  Trajectory traj;
  traj.trunk_references = run.trunk_references();  // before flush() goes back to the model's
  for (auto& p : run.flush()) poses.push_back(std::move(p));

  const long count = static_cast<long>(poses.size());
  traj.timestamps_s.resize(count);
  traj.positions.resize(count * joints, 3);
  traj.joint_angles_rad.resize(count, kLimbCount * kAnglesPerLimb);
  traj.flags.resize(count, joints);
  for (long i = 0; i < count; ++i) {
    traj.timestamps_s[i] = poses[i].t_s;
    traj.positions.middleRows(i * joints, joints) = poses[i].positions;
    for (int a = 0; a < kLimbCount * kAnglesPerLimb; ++a) {
      traj.joint_angles_rad(i, a) = poses[i].joint_angles_rad[a];
    }
    for (long j = 0; j < joints; ++j) traj.flags(i, j) = poses[i].flags[j];
  }
  return traj;
}

}  // namespace kinfilter
