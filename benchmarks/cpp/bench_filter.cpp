// Per-stage and full-frame cost of the pose filter on real Kinect v2 recordings (KERAAL CTK, and
// ELK, lying down: the slowest).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "kinfilter/keraal.hpp"
#include "kinfilter/peers.hpp"
#include "kinfilter/pose_filter.hpp"

using namespace kinfilter;

namespace {

const std::vector<PositionsMatrix>& recording(const std::string& trial = "CTK") {
  static std::map<std::string, std::vector<PositionsMatrix>> frames;
  auto found = frames.find(trial);
  if (found == frames.end()) {
    found = frames.emplace(trial, read_keraal_kinect(std::string(KINFILTER_DATA_DIR) + "/keraal/G3-Kinect-" +
                                                     trial + "-P1T1-Unknown-C-0.txt")).first;
  }
  return found->second;
}

FilterConfig config_for(Placement placement, Interpolation interpolation, bool collision = true) {
  FilterConfig c;
  c.placement = placement;
  c.interpolation = interpolation;
  c.collision.enabled = collision;
  return c;
}

// A Kinect v2-sized depth map (512 x 424, its 70.6 x 60 degree field of view) that sees something
// 0.5 m from the camera everywhere: in front of every joint, so the depth check reads every
// joint's patch and moves none, and the pose is the one without depth.
const DepthMatrix& near_wall_mm() {
  static const DepthMatrix d = DepthMatrix::Constant(424, 512, 500);
  return d;
}
DepthImage near_wall() {
  return DepthImage{DepthIntrinsics::from_field_of_view(512, 424, 70.6 * M_PI / 180.0, 60.0 * M_PI / 180.0),
                    near_wall_mm()};
}

// `published`: Algorithm 1's stages alone, without the observation tests and the smoother.
// `with_depth`: each frame comes with near_wall()'s depth map.
void full_frame(benchmark::State& state, const char* trial, Placement placement, bool collision,
                bool published, bool with_depth = false) {
  const auto& frames = recording(trial);
  const SkeletonProfile& k = profile("kinect_v2");
  FilterConfig config = config_for(placement, Interpolation::cubic, collision);
  if (published) {
    config.trust.enabled = false;
    config.smoother.span_s = 0.0;
  }
  PoseFilter f(k, BodyModel::from_height(1.70), config);
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(25);
  const DepthImage depth = near_wall();
  std::size_t i = 0;
  double t = 0.0;
  // Each frame's own time too: the mean hides that a few frames (collision searches) cost far
  // more than the typical one, so the median and the 90th percentile go beside it.
  std::vector<double> frame_ns;
  frame_ns.reserve(state.max_iterations);
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    auto out = f.update(frames[i], ones, t, with_depth ? &depth : nullptr);
    benchmark::DoNotOptimize(out);
    frame_ns.push_back(std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count());
    t += 1.0 / 30.0;
    if (++i == frames.size()) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
  std::sort(frame_ns.begin(), frame_ns.end());
  state.counters["frame_median_ns"] = frame_ns[frame_ns.size() / 2];
  state.counters["frame_p90_ns"] = frame_ns[frame_ns.size() * 9 / 10];
}

// One arm through the IK (Eq. (2)) with the swivel choice and limits.
void arm_ik(benchmark::State& state) {
  const auto& frames = recording();
  const SkeletonProfile& k = profile("kinect_v2");
  const LimbLimits limits = default_arm_limits();
  const LimbJoints arm = k.limbs[1];
  std::size_t i = 0;
  for (auto _ : state) {
    const PositionsMatrix& f = frames[i];
    LimbProblem p;
    p.root = f.row(arm.root).transpose();
    p.target = f.row(arm.end).transpose();
    p.preferred_middle = Vec3(f.row(arm.middle).transpose());
    p.proximal_length_m = 0.30;
    p.distal_length_m = 0.24;
    p.axes.out = -Vec3::UnitX();
    p.axes.fwd = -Vec3::UnitZ();
    benchmark::DoNotOptimize(solve_limb(p, limits));
    if (++i == frames.size()) i = 0;
  }
}

void spline_sample(benchmark::State& state) {
  const auto& frames = recording();
  const KeyframeView k0{0.0, &frames[0]}, k1{1 / 30.0, &frames[1]}, k2{2 / 30.0, &frames[2]},
      k3{3 / 30.0, &frames[3]};
  for (auto _ : state) {
    benchmark::DoNotOptimize(interpolate(Interpolation::cubic, &k0, k1, k2, &k3, 1.5 / 30.0));
  }
}

void filter_sequence(benchmark::State& state) {
  const auto& frames = recording();
  const SkeletonProfile& k = profile("kinect_v2");
  PositionsMatrix all(25 * frames.size(), 3);
  for (std::size_t i = 0; i < frames.size(); ++i) all.middleRows(25 * i, 25) = frames[i];
  const PoseFilter f(k, BodyModel::from_height(1.70), FilterConfig{});
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> no_confidence(0, 0);
  const Eigen::VectorXd no_t(0);
  const PoseFilter::BoneLengthsMatrix no_lengths(0, kBoneCount);
  for (auto _ : state) benchmark::DoNotOptimize(f.filter_sequence(all, no_confidence, no_t, no_lengths));
  state.SetItemsProcessed(state.iterations() * frames.size());
}

// Self-collision stages (Sec. 3, Fig. 3). The scene of one recorded pose: trunk shapes, limb-root
// balls and their bounding boxes.
void collision_scene(benchmark::State& state) {
  const auto& frames = recording();
  const SelfCollision c(profile("kinect_v2"), BodyModel::from_height(1.70), CollisionConfig{});
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.scene(frames[i]));
    if (++i == frames.size()) i = 0;
  }
}

// One arm against everything it is checked against, on a pose where no bounding boxes overlap:
// the broad phase alone (the IK's usual case).
void collision_broad_phase(benchmark::State& state) {
  const SkeletonProfile& k = profile("kinect_v2");
  const SelfCollision c(k, BodyModel::from_height(1.70), CollisionConfig{});
  PositionsMatrix p = recording()[0];
  CollisionScene scene = c.scene(p);
  // The limbs placed before the right arm, in the filter's order (legs first).
  for (const Limb l : {Limb::leg_left, Limb::leg_right, Limb::arm_left}) {
    const LimbJoints& j = k.limb(l);
    scene.place_limb(l, p.row(j.root).transpose(), p.row(j.middle).transpose(), p.row(j.end).transpose());
  }
  // The right arm raised sideways, clear of everything.
  const Vec3 shoulder = p.row(k.limb(Limb::arm_right).root).transpose();
  const Vec3 out = (shoulder - Vec3(p.row(k.limb(Limb::arm_left).root).transpose())).normalized();
  const Vec3 elbow = shoulder + 0.3 * out, wrist = elbow + 0.25 * out;
  for (auto _ : state) benchmark::DoNotOptimize(scene.limb_collides(Limb::arm_right, shoulder, elbow, wrist));
  state.counters["narrow_per_call"] =
      static_cast<double>(scene.stats().narrow_tests) / static_cast<double>(state.iterations());
}

// One arm whose forearm crosses the chest: its box overlaps the torso's, so FCL decides.
void collision_narrow_phase(benchmark::State& state) {
  const SkeletonProfile& k = profile("kinect_v2");
  const SelfCollision c(k, BodyModel::from_height(1.70), CollisionConfig{});
  const PositionsMatrix p = recording()[0];
  const CollisionScene scene = c.scene(p);
  const Vec3 shoulder = p.row(k.limb(Limb::arm_right).root).transpose();
  const Vec3 chest = 0.5 * (Vec3(p.row(k.pelvis).transpose()) + Vec3(p.row(k.neck).transpose()));
  const Vec3 wrist = chest;
  const Vec3 elbow = shoulder + 0.3 * (Vec3(shoulder - chest).normalized() + Vec3(0, -1, 0)).normalized();
  for (auto _ : state) benchmark::DoNotOptimize(scene.limb_collides(Limb::arm_right, shoulder, elbow, wrist));
  state.counters["narrow_per_call"] =
      static_cast<double>(scene.stats().narrow_tests) / static_cast<double>(state.iterations());
}

// Every checked pair of a whole recorded pose, with FCL penetration depths where boxes overlap.
void collision_whole_pose(benchmark::State& state) {
  const auto& frames = recording();
  const SelfCollision c(profile("kinect_v2"), BodyModel::from_height(1.70), CollisionConfig{});
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.max_penetration_m(frames[i]));
    if (++i == frames.size()) i = 0;
  }
}

// The depth check alone on one recorded pose (depth_check.hpp): the patches of its 15 joints
// with a role, near_wall()'s map.
void depth_check_pose(benchmark::State& state) {
  const auto& frames = recording();
  const SkeletonProfile& k = profile("kinect_v2");
  const SelfCollision shapes(k, BodyModel::from_height(1.70), CollisionConfig{});
  const DepthImage depth = near_wall();
  const JointMask usable(25, 1);
  std::size_t i = 0;
  for (auto _ : state) {
    PositionsMatrix p = frames[i];
    benchmark::DoNotOptimize(depth_check(k, shapes, depth, p, usable));
    if (++i == frames.size()) i = 0;
  }
}

// The peers a user would run instead (peers.hpp), on the same full-body frames: what the model
// costs over a plain smoother.
void one_euro_frame(benchmark::State& state) {
  const auto& frames = recording();
  OneEuroFilter f(OneEuroConfig{}, 25);
  std::size_t i = 0;
  double t = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.update(frames[i], t));
    t += 1.0 / 30.0;
    if (++i == frames.size()) i = 0;
  }
}

void holt_frame(benchmark::State& state) {
  const auto& frames = recording();
  HoltFilter f(HoltConfig{}, 25);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.update(frames[i]));
    if (++i == frames.size()) i = 0;
  }
}

}  // namespace

BENCHMARK_CAPTURE(full_frame, fit, "CTK", Placement::fit, true, false);
BENCHMARK_CAPTURE(full_frame, fit_ELK, "ELK", Placement::fit, true, false);
BENCHMARK_CAPTURE(full_frame, fit_published, "CTK", Placement::fit, true, true);
BENCHMARK_CAPTURE(full_frame, fit_published_ELK, "ELK", Placement::fit, true, true);
BENCHMARK_CAPTURE(full_frame, fit_no_collision, "CTK", Placement::fit, false, false);
BENCHMARK_CAPTURE(full_frame, fit_depth, "CTK", Placement::fit, true, false, true);
BENCHMARK_CAPTURE(full_frame, paper, "CTK", Placement::paper, true, false);
BENCHMARK_CAPTURE(full_frame, paper_no_collision, "CTK", Placement::paper, false, false);
BENCHMARK(collision_scene);
BENCHMARK(collision_broad_phase);
BENCHMARK(collision_narrow_phase);
BENCHMARK(collision_whole_pose);
BENCHMARK(depth_check_pose);
BENCHMARK(arm_ik);
BENCHMARK(spline_sample);
BENCHMARK(filter_sequence);
BENCHMARK(one_euro_frame);
BENCHMARK(holt_frame);
BENCHMARK_MAIN();
