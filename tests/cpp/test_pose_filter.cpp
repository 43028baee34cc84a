#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "kinfilter/pose_filter.hpp"
#include "standing_pose.hpp"

using namespace kinfilter;

namespace {

// The standing pose with the right wrist lowered by `wrist_drop` metres.
PositionsMatrix standing(const SkeletonProfile& k, double wrist_drop) {
  PositionsMatrix f = standing(k);
  f(k.joint_index("WristRight"), 1) -= wrist_drop;
  return f;
}

}  // namespace

TEST(PoseFilter, DelayReleasesOnePosePerFrameAndFlushReleasesTheRest) {
  const SkeletonProfile& k = profile("kinect_v2");
  for (auto [mode, delay] : {std::pair{Interpolation::cubic, 2}, {Interpolation::linear, 1},
                             {Interpolation::none, 0}}) {
    FilterConfig c;
    c.interpolation = mode;
    PoseFilter f(k, BodyModel::from_height(1.7), c);
    int released = 0;
    for (int i = 0; i < 10; ++i) {
      const auto out = f.update(standing(k, 0.01 * i), Eigen::VectorXd::Ones(k.joint_count()), 0.1 * i);
      ASSERT_EQ(out.size(), i >= delay ? 1u : 0u);
      if (!out.empty()) EXPECT_DOUBLE_EQ(out[0].t_s, 0.1 * (i - delay));
      released += static_cast<int>(out.size());
    }
    released += static_cast<int>(f.flush().size());
    EXPECT_EQ(released, 10);
  }
}

TEST(PoseFilter, RejectedFrameLeavesTheStateUnchanged) {
  const SkeletonProfile& k = profile("kinect_v2");
  FilterConfig c;
  c.interpolation = Interpolation::none;
  PoseFilter a(k, BodyModel::from_height(1.7), c);
  PoseFilter b(k, BodyModel::from_height(1.7), c);
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(k.joint_count());
  a.update(standing(k, 0), ones, 0.0);
  b.update(standing(k, 0), ones, 0.0);
  Eigen::VectorXd bad = ones;
  bad[3] = 1.5;
  EXPECT_THROW(a.update(standing(k, 0.3), bad, 0.1), std::invalid_argument);
  EXPECT_THROW(a.update(standing(k, 0.3), ones, 0.0), std::invalid_argument);  // not after 0.0
  const auto pa = a.update(standing(k, 0.02), ones, 0.2);
  const auto pb = b.update(standing(k, 0.02), ones, 0.2);
  ASSERT_EQ(pa.size(), 1u);
  EXPECT_TRUE(pa[0].positions.isApprox(pb[0].positions));
}

// New lengths every frame, as the learner gives them: the filter takes back a model no keyframe
// holds any more and resizes it. Each pose must keep the lengths of the frame it was solved at
// (the smoother re-places it later with its keyframe's model, so a model changed under a
// keyframe would show), in the filter and in a copy made mid-stream, which shares the held
// models and must leave them alone as well.
TEST(PoseFilter, ModelsTakenBackForNewLengthsNeverChangeUnderAKeyframeOrACopy) {
  const SkeletonProfile& k = profile("kinect_v2");
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(k.joint_count());
  const BodyModel start = BodyModel::from_height(1.7);
  const auto lengths_at = [&](int i) {
    std::array<double, kBoneCount> l = start.bone_lengths_m;
    for (double& b : l) b *= 1.0 + 0.004 * (i % 7);  // a few lengths, each back every 7 frames
    return l;
  };
  const auto run = [&](PoseFilter& f, int from, int to) {
    for (int i = from; i < to; ++i) {
      f.set_bone_lengths(lengths_at(i));
      for (const Pose& pose : f.update(standing(k, 0.01 * (i % 5)), ones, 0.05 * i)) {
        const auto solved_at = lengths_at(static_cast<int>(std::lround(pose.t_s / 0.05)));
        for (int limb = 0; limb < kLimbCount; ++limb) {
          const LimbJoints& j = k.limbs[limb];
          const int joints[3] = {j.root, j.middle, j.end};
          for (int b = 0; b < 2; ++b) {
            const double length = (pose.positions.row(joints[b + 1]) - pose.positions.row(joints[b])).norm();
            EXPECT_NEAR(length, solved_at[2 * limb + b], 1e-9) << "t " << pose.t_s << ", limb " << limb;
          }
        }
      }
    }
  };
  // The defaults: a pose leaves two frames after its own (the spline's delay, at its keyframe's
  // time), smoothed after the lengths have moved on twice.
  PoseFilter f(k, start, FilterConfig{});
  run(f, 0, 20);
  PoseFilter copy = f;
  run(f, 20, 40);
  run(copy, 20, 40);
}

// The learner's stage of update(): called once for each accepted frame, before it is solved (the
// frame's pose has the lengths the learner gave for it), never for a rejected frame; a learner
// that throws, or gives lengths the model refuses, leaves the filter as it was.
TEST(PoseFilter, LearnerStageSolvesEachAcceptedFrameWithTheLengthsItGives) {
  const SkeletonProfile& k = profile("kinect_v2");
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(k.joint_count());
  const BodyModel start = BodyModel::from_height(1.7);
  FilterConfig config;
  config.interpolation = Interpolation::none;  // each frame's pose is its own keyframe, at once
  config.smoother.span_s = 0.0;
  PoseFilter f(k, start, config);
  int calls = 0;
  std::array<double, kBoneCount> given = start.bone_lengths_m;
  const PoseFilter::BoneLearner learner = [&](const auto& positions, const auto& confidence) {
    EXPECT_EQ(positions.rows(), k.joint_count());
    EXPECT_EQ(confidence.size(), k.joint_count());
    ++calls;
    for (double& b : given) b *= 1.01;
    return std::optional<std::array<double, kBoneCount>>(given);
  };
  for (int i = 0; i < 3; ++i) {
    const std::vector<Pose> out = f.update(standing(k), ones, 0.05 * i, nullptr, learner);
    ASSERT_EQ(out.size(), 1u);
    const LimbJoints& arm = k.limbs[0];
    EXPECT_NEAR((out[0].positions.row(arm.middle) - out[0].positions.row(arm.root)).norm(), given[0], 1e-9);
    EXPECT_EQ(f.model().bone_lengths_m, given);
  }
  EXPECT_EQ(calls, 3);
  // A frame no later than the last is refused before the learner sees it.
  EXPECT_THROW(f.update(standing(k), ones, 0.05, nullptr, learner), std::invalid_argument);
  EXPECT_EQ(calls, 3);
  const auto before = f.model().bone_lengths_m;
  const PoseFilter::BoneLearner failing = [](const auto&, const auto&) -> std::optional<std::array<double, kBoneCount>> {
    throw std::runtime_error("the learner failed");
  };
  EXPECT_THROW(f.update(standing(k), ones, 0.2, nullptr, failing), std::runtime_error);
  std::array<double, kBoneCount> refused{};
  const PoseFilter::BoneLearner too_short = [&](const auto&, const auto&) { return std::optional(refused); };
  EXPECT_THROW(f.update(standing(k), ones, 0.2, nullptr, too_short), std::invalid_argument);
  EXPECT_EQ(f.model().bone_lengths_m, before);
  // The stream goes on from where it was: the next frame at 0.2 s is accepted.
  EXPECT_EQ(f.update(standing(k), ones, 0.2, nullptr, nullptr).size(), 1u);
}

TEST(PoseFilter, OutputRateResamplesThroughTheModel) {
  const SkeletonProfile& k = profile("kinect_v2");
  FilterConfig c;
  c.output_rate_hz = 100.0;
  PoseFilter f(k, BodyModel::from_height(1.7), c);
  std::vector<Pose> out;
  for (int i = 0; i < 30; ++i) {
    for (auto& p : f.update(standing(k, 0.1 * std::sin(0.3 * i)), Eigen::VectorXd::Ones(k.joint_count()),
                            i / 30.0)) {
      out.push_back(p);
    }
  }
  for (auto& p : f.flush()) out.push_back(p);
  EXPECT_EQ(out.size(), 97u);  // 0 .. 0.9667 s at 100 Hz
  const int e = k.joint_index("ElbowRight"), w = k.joint_index("WristRight");
  const double forearm = f.model().bone_lengths_m[3];
  for (const Pose& p : out) {
    EXPECT_NEAR((p.positions.row(w) - p.positions.row(e)).norm(), forearm, 1e-9);
  }
}

TEST(PoseFilter, EquationOneHoldsEndEffectorsAsObservedAndMiddleJointsAsModelled) {
  const SkeletonProfile& k = profile("kinect_v2");
  FilterConfig c;
  c.interpolation = Interpolation::none;
  c.placement = Placement::paper;
  PoseFilter f(k, BodyModel::from_height(1.7), c);
  const int root = k.joint_index("SpineBase"), elbow = k.joint_index("ElbowRight"),
            wrist = k.joint_index("WristRight");
  Eigen::VectorXd confidence = Eigen::VectorXd::Ones(k.joint_count());
  const PositionsMatrix first = standing(k, 0.0);
  const Pose p0 = f.update(first, confidence, 0.0).at(0);

  // The whole body steps 10 cm sideways; the wrist and elbow become unreliable.
  PositionsMatrix second = standing(k, 0.2);
  second.col(0).array() += 0.1;
  confidence[elbow] = 0.0;
  confidence[wrist] = 0.3;
  const Pose p1 = f.update(second, confidence, 1 / 30.0).at(0);
  const Vec3 shift = second.row(root).transpose() - first.row(root).transpose();
  // Eq. (1), first row: the wrist keeps its previous *observed* value, relative to the torso.
  EXPECT_TRUE(p1.positions.row(wrist).isApprox(first.row(wrist) + shift.transpose(), 1e-12));
  // Eq. (1), second row: the elbow keeps the model's previous value relative to the torso.
  EXPECT_TRUE(p1.positions.row(elbow).isApprox(p0.positions.row(elbow) + shift.transpose(), 1e-9));
  EXPECT_TRUE(p1.flags[wrist] & flag_held);
  EXPECT_TRUE(p1.flags[elbow] & flag_held);
  EXPECT_FALSE(p1.flags[wrist] & flag_observed);
}

TEST(PoseFilter, ReportedAnglesAreThoseOfTheOutputPose) {
  const SkeletonProfile& k = profile("kinect_v2");
  FilterConfig c;
  c.interpolation = Interpolation::none;
  c.placement = Placement::paper;
  PoseFilter f(k, BodyModel::from_height(1.7), c);
  const Pose p = f.update(standing(k, 0.05)).at(0);
  SideAxes right;
  right.up = (p.positions.row(k.neck) - p.positions.row(k.pelvis)).normalized().transpose();
  Vec3 lateral = (p.positions.row(k.limbs[1].root) - p.positions.row(k.limbs[0].root)).transpose();
  lateral -= lateral.dot(right.up) * right.up;
  right.out = lateral.normalized();
  right.fwd = right.up.cross(right.out).normalized();
  const LimbJoints& arm = k.limbs[1];
  const LimbAngles a = limb_angles(right, true, p.positions.row(arm.root).transpose(),
                                   p.positions.row(arm.middle).transpose(),
                                   p.positions.row(arm.end).transpose());
  const double tol = 1e-12;
  EXPECT_NEAR(p.joint_angles_rad[4], a.elevation_plane_rad, tol);
  EXPECT_NEAR(p.joint_angles_rad[5], a.elevation_rad, tol);
  EXPECT_NEAR(p.joint_angles_rad[6], a.rotation_rad, tol);
  EXPECT_NEAR(p.joint_angles_rad[7], a.flexion_rad, tol);
}

TEST(PoseFilter, UnknownInputsAreRejectedWithTheirNames) {
  const SkeletonProfile& k = profile("kinect_v2");
  PoseFilter f(k, BodyModel::from_height(1.7), FilterConfig{});
  try {
    f.update(PositionsMatrix::Zero(3, 3));
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "positions: expected shape (25, 3) for profile 'kinect_v2', got (3, 3)");
  }
  FilterConfig bad;
  bad.fit_iterations = 0;
  EXPECT_THROW(PoseFilter(k, BodyModel::from_height(1.7), bad), std::invalid_argument);
  EXPECT_THROW(BodyModel::from_height(4.0), std::invalid_argument);
  EXPECT_THROW(profile("kinect_v1"), std::invalid_argument);
  EXPECT_THROW(k.joint_index("Elbow"), std::out_of_range);
}

TEST(PoseFilter, SequenceTimestampsAreJudgedByIndexBeforeAnyFrame) {
  const SkeletonProfile& k = profile("kinect_v2");
  const PoseFilter f(k, BodyModel::from_height(1.7), FilterConfig{});
  PositionsMatrix frames(3 * k.joint_count(), 3);
  for (int t = 0; t < 3; ++t) frames.middleRows(t * k.joint_count(), k.joint_count()) = standing(k);
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> all_tracked(0, 0);
  const PoseFilter::BoneLengthsMatrix model_lengths(0, kBoneCount);
  const Eigen::Vector3d repeated(0.0, 0.1, 0.1);
  const auto expect_named = [](const std::function<void()>& call) {
    try {
      call();
      FAIL() << "no exception";
    } catch (const std::invalid_argument& e) {
      EXPECT_STREQ(e.what(),
                   "timestamps[2] = 0.1, expected a finite time in seconds after timestamps[1] = 0.1");
    }
  };
  expect_named([&] { f.check_sequence(frames, all_tracked, repeated, model_lengths); });
  expect_named([&] { f.filter_sequence(frames, all_tracked, repeated, model_lengths); });
  EXPECT_NO_THROW(f.check_sequence(frames, all_tracked, Eigen::Vector3d(0.0, 0.1, 0.2), model_lengths));
}

TEST(PoseFilter, AFirstFrameInMillimetresIsRefusedNamingPositions) {
  const SkeletonProfile& k = profile("kinect_v2");
  PoseFilter f(k, BodyModel::from_height(1.7), FilterConfig{});
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(k.joint_count());
  try {
    f.update(standing(k) * 1000.0, ones, 0.0);
    FAIL() << "a body in millimetres accepted";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("positions: the first frame's limb bones measure ", 0), 0u) << what;
    EXPECT_NE(what.find("millimetres?"), std::string::npos) << what;
  }
  // Refused before anything changed: this frame is still the stream's first.
  PoseFilter fresh(k, BodyModel::from_height(1.7), FilterConfig{});
  for (int i = 0; i < 4; ++i) {
    const auto a = f.update(standing(k, 0.01 * i), ones, 0.1 * i);
    const auto b = fresh.update(standing(k, 0.01 * i), ones, 0.1 * i);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t p = 0; p < a.size(); ++p) EXPECT_EQ(a[p].positions, b[p].positions);
  }
  // One wild joint in a first frame is a missing joint, not other units.
  PositionsMatrix wild = standing(k);
  wild.row(k.joint_index("ElbowLeft")) << 1e12, 0.0, 0.0;
  PoseFilter g(k, BodyModel::from_height(1.7), FilterConfig{});
  EXPECT_NO_THROW(g.update(wild, ones, 0.0));
}

TEST(PoseFilter, AGapLongerThanMaxGapEndsTheResampledStream) {
  const SkeletonProfile& k = profile("kinect_v2");
  FilterConfig c;
  c.output_rate_hz = 100.0;
  PoseFilter f(k, BodyModel::from_height(1.7), c);
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(k.joint_count());
  std::vector<Pose> out;
  const auto feed = [&](double t_s) {
    for (auto& p : f.update(standing(k), ones, t_s)) out.push_back(p);
  };
  for (int i = 0; i < 10; ++i) feed(i / 30.0);
  feed(1000.0);  // filled at 100 Hz, 10^5 poses
  const std::size_t before_gap = out.size();
  EXPECT_EQ(before_gap, 31u);  // the first stream flushed: 0 .. 0.3 s at 100 Hz
  for (int i = 1; i < 10; ++i) feed(1000.0 + i / 30.0);
  for (auto& p : f.flush()) out.push_back(p);
  EXPECT_EQ(out.size(), before_gap + 31u);  // the second: 1000 .. 1000.3 s, on its own clock
  EXPECT_DOUBLE_EQ(out[before_gap].t_s, 1000.0);
  for (const Pose& p : out) EXPECT_TRUE(p.positions.allFinite());
}

TEST(PoseFilter, AnglesPlacementKeepsTheTrackersBoneDirectionsAtTheModelsLengths) {
  const SkeletonProfile& k = profile("kinect_v2");
  const LimbJoints& arm = k.limbs[1];  // the right arm
  // A bent right arm whose bones the tracker reports 10 % short, as Kinect v2 does.
  PositionsMatrix observed = standing(k);
  const Eigen::RowVector3d shoulder = observed.row(arm.root);
  observed(arm.end, 2) -= 0.15;  // the wrist forward, toward the camera: the elbow bends
  const Eigen::RowVector3d upper = observed.row(arm.middle) - shoulder;
  const Eigen::RowVector3d lower = observed.row(arm.end) - observed.row(arm.middle);
  observed.row(arm.middle) = shoulder + 0.9 * upper;
  observed.row(arm.end) = observed.row(arm.middle) + 0.9 * lower;
  const BodyModel model = BodyModel::from_lengths({0.28, 0.25, 0.28, 0.25, 0.42, 0.42, 0.42, 0.42});

  const auto place = [&](Placement placement) {
    FilterConfig c;
    c.interpolation = Interpolation::none;
    c.placement = placement;
    c.collision.enabled = false;  // the placement alone: no other stage moves the arm
    c.trust.enabled = false;
    c.smoother.span_s = 0.0;
    PoseFilter f(k, model, c);
    return f.update(observed).at(0);
  };
  const Pose angles = place(Placement::angles);
  const Vec3 elbow = shoulder.transpose() + 0.28 * upper.normalized().transpose();
  const Vec3 wrist = elbow + 0.25 * lower.normalized().transpose();
  EXPECT_TRUE(angles.positions.row(arm.root).isApprox(shoulder, 1e-12));
  EXPECT_LT((angles.positions.row(arm.middle).transpose() - elbow).norm(), 1e-9);
  EXPECT_LT((angles.positions.row(arm.end).transpose() - wrist).norm(), 1e-9);
  EXPECT_FALSE(angles.flags[arm.middle] & flag_limited);
  // The "fit" placement lengthens the same bones across the chain: its elbow is elsewhere.
  const Pose fit = place(Placement::fit);
  EXPECT_GT((fit.positions.row(arm.middle).transpose() - elbow).norm(), 0.005);
}
