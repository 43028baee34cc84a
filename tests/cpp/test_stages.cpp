// The stages between the tracker and Eq. (1), and after the IK: the model's trust in each
// observation, the stand-in for a rejected joint, and the fixed-lag smoother.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "kinfilter/pose_filter.hpp"
#include "standing_pose.hpp"

using namespace kinfilter;

namespace {

constexpr double kRate_hz = 30.0;

// The stages under test alone: no self-collision, the paper's plain gate otherwise.
FilterConfig stages(bool trust, StandInMode stand_in, double span_s) {
  FilterConfig c;
  c.collision.enabled = false;
  c.trust.enabled = trust;
  c.stand_in.mode = stand_in;
  c.smoother.span_s = span_s;
  return c;
}

// The model of the standing pose's own bones, so that only what a test changes departs from it.
BodyModel standing_model(const SkeletonProfile& k) {
  const PositionsMatrix p = standing(k);
  std::array<double, kBoneCount> lengths{};
  for (int l = 0; l < kLimbCount; ++l) {
    const LimbJoints& j = k.limbs[l];
    lengths[2 * l] = (p.row(j.middle) - p.row(j.root)).norm();
    lengths[2 * l + 1] = (p.row(j.end) - p.row(j.middle)).norm();
  }
  return BodyModel::from_lengths(lengths);
}

std::vector<Pose> run(PoseFilter& f, const std::vector<PositionsMatrix>& frames,
                      const std::vector<Eigen::VectorXd>& confidence) {
  std::vector<Pose> out;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    for (auto& p : f.update(frames[i], confidence[i], static_cast<double>(i) / kRate_hz)) out.push_back(p);
  }
  for (auto& p : f.flush()) out.push_back(p);
  return out;
}

// local_quadratic_weights' weights as a value.
std::vector<double> weights_at(const std::vector<double>& t_s, double t_eval_s) {
  std::vector<double> w;
  local_quadratic_weights(t_s, t_eval_s, w);
  return w;
}

}  // namespace

TEST(Smoother, WeightsReproduceAQuadraticAtUnevenTimes) {
  const std::vector<double> t = {0.0, 0.03, 0.07, 0.1, 0.13, 0.18, 0.2};
  const auto x = [](double s) { return 0.3 - 2.0 * s + 5.0 * s * s; };
  for (const double at : {0.1, 0.13, 0.2}) {
    const std::vector<double> w = weights_at(t, at);
    double value = 0.0, sum = 0.0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      value += w[i] * x(t[i]);
      sum += w[i];
    }
    // Exact for a quadratic up to rounding in a 3x3 solve.
    EXPECT_NEAR(value, x(at), 1e-12);
    EXPECT_NEAR(sum, 1.0, 1e-12);
  }
  // Too few samples for a quadratic: a line, then the sample itself.
  EXPECT_NEAR(weights_at({0.0, 0.1}, 0.1)[1], 1.0, 1e-12);
  EXPECT_NEAR(weights_at({0.2}, 0.2)[0], 1.0, 1e-12);
}

TEST(Smoother, NoisySineKeepsItsPhaseAndLosesItsNoise) {
  const SkeletonProfile& k = profile("kinect_v2");
  const double amplitude_m = 0.1, frequency_hz = 0.8;
  std::mt19937 random(7);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<PositionsMatrix> frames;
  std::vector<Eigen::VectorXd> confidence;
  for (int i = 0; i < 150; ++i) {
    PositionsMatrix p = standing(k);
    p.col(0).array() += amplitude_m * std::sin(2 * M_PI * frequency_hz * i / kRate_hz);
    for (int j = 0; j < p.rows(); ++j) {
      for (int a = 0; a < 3; ++a) p(j, a) += noise(random);
    }
    frames.push_back(p);
    confidence.push_back(Eigen::VectorXd::Ones(k.joint_count()));
  }
  const auto pelvis_error = [&](double span_s, double* phase_rad) {
    PoseFilter f(k, standing_model(k), stages(false, StandInMode::hold, span_s));
    const auto poses = run(f, frames, confidence);
    EXPECT_EQ(poses.size(), frames.size());
    // Least squares of x = a sin + b cos + c: the phase of the output's sine.
    Eigen::MatrixXd basis(poses.size(), 3);
    Eigen::VectorXd x(poses.size());
    double squared = 0.0;
    for (std::size_t i = 0; i < poses.size(); ++i) {
      EXPECT_DOUBLE_EQ(poses[i].t_s, static_cast<double>(i) / kRate_hz);  // no pose moved in time
      const double w = 2 * M_PI * frequency_hz * poses[i].t_s;
      basis.row(i) << std::sin(w), std::cos(w), 1.0;
      x[i] = poses[i].positions(k.pelvis, 0);
      const double clean = standing(k)(k.pelvis, 0) + amplitude_m * std::sin(w);
      squared += (x[i] - clean) * (x[i] - clean);
    }
    const Eigen::Vector3d c = basis.colPivHouseholderQr().solve(x);
    *phase_rad = std::atan2(c[1], c[0]);
    return std::sqrt(squared / poses.size());
  };
  double raw_phase = 0.0, smoothed_phase = 0.0;
  const double raw = pelvis_error(0.0, &raw_phase);
  const double smoothed = pelvis_error(0.3, &smoothed_phase);
  EXPECT_LT(smoothed, 0.6 * raw) << "raw " << raw << " m, smoothed " << smoothed << " m";
  // One frame of lag at 0.8 Hz is 0.17 rad; a tenth of a frame is the tolerance.
  const double frame_phase_rad = 2 * M_PI * frequency_hz / kRate_hz;
  EXPECT_LT(std::abs(smoothed_phase - raw_phase), 0.1 * frame_phase_rad);
}

// The smoother fits each bone's direction, not the joints' positions: an average of positions
// on a swinging arm falls inside the arc, which the IK would have to absorb by bending the
// elbow; the averaged directions of a straight arm are one direction, so it stays straight.
TEST(Smoother, AStraightArmSwungFastStaysStraight) {
  const SkeletonProfile& k = profile("kinect_v2");
  const LimbJoints& arm = k.limb(Limb::arm_right);
  const PositionsMatrix rest = standing(k);
  const Vec3 shoulder = rest.row(arm.root).transpose();
  const Vec3 up = (rest.row(k.neck) - rest.row(k.pelvis)).transpose().normalized();
  const Vec3 out = (rest.row(arm.root) - rest.row(k.limb(Limb::arm_left).root)).transpose().normalized();
  const BodyModel model = standing_model(k);
  const double l1 = model.bone_lengths_m[2 * index_of(Limb::arm_right)];
  const double l2 = model.bone_lengths_m[2 * index_of(Limb::arm_right) + 1];
  std::vector<PositionsMatrix> frames;
  std::vector<Eigen::VectorXd> confidence;
  for (int i = 0; i < 90; ++i) {
    // Raised sideways from 20 to 110 degrees and back, once a second.
    const double elevation = (65.0 + 45.0 * std::sin(2 * M_PI * i / kRate_hz)) * M_PI / 180.0;
    const Vec3 along = std::cos(elevation) * -up + std::sin(elevation) * out;
    PositionsMatrix p = rest;
    p.row(arm.middle) = (shoulder + l1 * along).transpose();
    p.row(arm.end) = (shoulder + (l1 + l2) * along).transpose();
    frames.push_back(p);
    confidence.push_back(Eigen::VectorXd::Ones(k.joint_count()));
  }
  PoseFilter f(k, model, stages(false, StandInMode::hold, 0.3));
  const auto poses = run(f, frames, confidence);
  ASSERT_EQ(poses.size(), frames.size());
  double moved_m = 0.0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const PositionsMatrix& p = poses[i].positions;
    const Vec3 upper = (p.row(arm.middle) - p.row(arm.root)).transpose();
    const Vec3 lower = (p.row(arm.end) - p.row(arm.middle)).transpose();
    EXPECT_LT(std::atan2(upper.cross(lower).norm(), upper.dot(lower)), 1e-6) << "pose " << i;
    moved_m = std::max(moved_m, (p.row(arm.end) - frames[i].row(arm.end)).norm());
  }
  EXPECT_GT(moved_m, 1e-3);  // the smoother did smooth the swing
}

TEST(Trust, StretchedForearmIsDistrustedAndHeld) {
  const SkeletonProfile& k = profile("kinect_v2");
  const int wrist = k.joint_index("WristRight");
  const int elbow = k.joint_index("ElbowRight");
  std::vector<PositionsMatrix> frames(30, standing(k));
  std::vector<Eigen::VectorXd> confidence(30, Eigen::VectorXd::Ones(k.joint_count()));
  // An object in the hand: the tracker's wrist 20 cm further along the forearm.
  for (int i = 10; i < 15; ++i) {
    const Eigen::RowVector3d along = (frames[i].row(wrist) - frames[i].row(elbow)).normalized();
    frames[i].row(wrist) += 0.2 * along;
  }
  for (const bool trust : {true, false}) {
    PoseFilter f(k, standing_model(k), stages(trust, StandInMode::hold, 0.0));
    const auto poses = run(f, frames, confidence);
    for (int i = 10; i < 15; ++i) {
      SCOPED_TRACE(i);
      EXPECT_EQ(static_cast<bool>(poses[i].flags[wrist] & flag_distrusted), trust);
      const double from_standing = (poses[i].positions.row(wrist) - standing(k).row(wrist)).norm();
      if (trust) {
        EXPECT_LT(from_standing, 1e-6);  // Eq. (1)'s hold: the last trusted observation
      } else {
        // The arm stretched toward the target (Fig. 4d), a centimetre from the standing wrist.
        EXPECT_TRUE(poses[i].flags[wrist] & flag_out_of_reach);
        EXPECT_GT(from_standing, 0.005);
      }
    }
    EXPECT_FALSE(poses[20].flags[wrist] & flag_distrusted);
  }
}

TEST(Trust, AShoulderPulledTowardTheHeadGoesBackToItsLearnedPlace) {
  const SkeletonProfile& k = profile("kinect_v2");
  const int shoulder = k.joint_index("ShoulderLeft");
  const int neck = k.neck;
  const FilterConfig config = stages(true, StandInMode::hold, 0.0);
  std::vector<PositionsMatrix> frames(config.trust.clavicle_learn_frames + 20, standing(k));
  std::vector<Eigen::VectorXd> confidence(frames.size(), Eigen::VectorXd::Ones(k.joint_count()));
  // After the learning phase, the tracker's shoulder halfway to the neck for five frames (ELK's
  // lying performer: the shoulder squashed against the head).
  const int from = config.trust.clavicle_learn_frames + 5;
  for (int i = from; i < from + 5; ++i) {
    frames[i].row(shoulder) += 0.5 * (frames[i].row(neck) - frames[i].row(shoulder));
  }
  for (const bool trust : {true, false}) {
    FilterConfig c = config;
    c.trust.enabled = trust;
    PoseFilter f(k, standing_model(k), c);
    const auto poses = run(f, frames, confidence);
    for (int i = from; i < from + 5; ++i) {
      SCOPED_TRACE(i);
      const double from_standing = (poses[i].positions.row(shoulder) - standing(k).row(shoulder)).norm();
      const double pulled = (frames[i].row(shoulder) - standing(k).row(shoulder)).norm();
      EXPECT_EQ(static_cast<bool>(poses[i].flags[shoulder] & flag_distrusted), trust);
      if (trust) {
        // A departure of half the clavicle (8-9 cm) weighs the observation by about 0.1.
        EXPECT_LT(from_standing, 0.2 * pulled);
      } else {
        EXPECT_GT(from_standing, pulled - c.fit_max_root_shift_m);  // the fit's shift of a root
      }
    }
    EXPECT_FALSE(poses[from + 10].flags[shoulder] & flag_distrusted);
    EXPECT_LT((poses[from + 10].positions.row(shoulder) - standing(k).row(shoulder)).norm(), 1e-6);
  }
}

TEST(Trust, ANeckThrownAsideWhileTheShouldersStayGoesBackBetweenThem) {
  const SkeletonProfile& k = profile("kinect_v2");
  const int neck = k.neck, head = k.head;
  const int left = k.limb(Limb::arm_left).root, right = k.limb(Limb::arm_right).root;
  const FilterConfig config = stages(true, StandInMode::hold, 0.0);
  std::vector<PositionsMatrix> frames(config.trust.clavicle_learn_frames + 20, standing(k));
  std::vector<Eigen::VectorXd> confidence(frames.size(), Eigen::VectorXd::Ones(k.joint_count()));
  // After the learning phase, the tracker's neck and head 15 cm toward the right shoulder for
  // five frames, the shoulders where they were (ELK's lying performer).
  const int from = config.trust.clavicle_learn_frames + 5;
  const Eigen::RowVector3d aside = 0.15 * (frames[0].row(right) - frames[0].row(left)).normalized();
  const int between = k.joint_index("Neck");  // Kinect v2's joint between the neck and the head
  for (int i = from; i < from + 5; ++i) {
    for (const int j : {neck, between, head}) frames[i].row(j) += aside;
  }
  PoseFilter f(k, standing_model(k), config);
  const auto poses = run(f, frames, confidence);
  for (int i = from; i < from + 5; ++i) {
    SCOPED_TRACE(i);
    EXPECT_TRUE(poses[i].flags[neck] & flag_distrusted);
    EXPECT_TRUE(poses[i].flags[head] & flag_distrusted);
    EXPECT_LT((poses[i].positions.row(neck) - standing(k).row(neck)).norm(), 0.01);
    EXPECT_LT((poses[i].positions.row(head) - standing(k).row(head)).norm(), 0.01);
    EXPECT_LT((poses[i].positions.row(between) - standing(k).row(between)).norm(), 0.01);
    // Judged against the thrown neck, the clavicle test would have pulled both shoulders after it.
    for (const int shoulder : {left, right}) {
      EXPECT_FALSE(poses[i].flags[shoulder] & flag_distrusted);
      EXPECT_LT((poses[i].positions.row(shoulder) - standing(k).row(shoulder)).norm(), 0.01);
    }
  }
  EXPECT_FALSE(poses[from + 10].flags[neck] & flag_distrusted);

  // One shoulder lost instead: it alone departs, the neck stays trusted and the shoulder is judged.
  std::vector<PositionsMatrix> lost(frames.size(), standing(k));
  for (int i = from; i < from + 5; ++i) lost[i].row(left) += 0.5 * (lost[i].row(neck) - lost[i].row(left));
  PoseFilter g(k, standing_model(k), config);
  const auto judged = run(g, lost, confidence);
  for (int i = from; i < from + 5; ++i) {
    SCOPED_TRACE(i);
    EXPECT_FALSE(judged[i].flags[neck] & flag_distrusted);
    EXPECT_LT((judged[i].positions.row(neck) - standing(k).row(neck)).norm(), 1e-6);
    EXPECT_TRUE(judged[i].flags[left] & flag_distrusted);
  }
}

// The clavicle test stands its frame on the hips and the trunk's axis: hips that coincide give
// it no lateral axis, and the shoulders are then left as observed, untested.
TEST(Trust, HipsWithoutAWidthLeaveTheShouldersUntested) {
  const SkeletonProfile& k = profile("kinect_v2");
  const JointMask tracked(k.joint_count(), 1);
  const TrustConfig config;
  const int left_hip = k.limb(Limb::leg_left).root, right_hip = k.limb(Limb::leg_right).root;
  PositionsMatrix p = standing(k);
  EXPECT_TRUE(trunk_axes(k, p).hips_apart);
  std::array<ClavicleReference, 2> references{};
  repair_shoulders(k, config, p, tracked, references);
  EXPECT_EQ(references[index_of(Limb::arm_left)].weight, 1.0);  // the first frame, learned whole

  PositionsMatrix unseen = standing(k);
  unseen.row(right_hip).setConstant(std::nan(""));
  EXPECT_FALSE(trunk_axes(k, unseen).hips_apart);
  PositionsMatrix together = standing(k);
  together.row(right_hip) = together.row(left_hip);
  EXPECT_FALSE(trunk_axes(k, together).hips_apart);
  together.row(k.limb(Limb::arm_left).root) += Eigen::RowVector3d(0.0, 0.1, 0.0);  // a lost shoulder
  const PositionsMatrix observed = together;
  std::array<ClavicleReference, 2> learned = references;
  EXPECT_EQ(repair_shoulders(k, config, together, tracked, learned), (std::array<double, 2>{1.0, 1.0}));
  EXPECT_EQ(together, observed);
  EXPECT_EQ(learned[0].weight, references[0].weight);
}

TEST(Trust, LeftRightSwapIsRepaired) {
  const SkeletonProfile& k = profile("kinect_v2");
  PositionsMatrix raised = standing(k);
  // The left arm held out sideways, so that the two sides are far apart.
  raised.row(k.joint_index("ElbowLeft")) << -0.47, 0.45, 2.5;
  raised.row(k.joint_index("WristLeft")) << -0.72, 0.45, 2.5;
  for (const char* hand : {"HandLeft", "HandTipLeft", "ThumbLeft"}) {
    raised.row(k.joint_index(hand)) << -0.79, 0.45, 2.5;
  }
  std::vector<PositionsMatrix> frames(25, raised);
  std::vector<Eigen::VectorXd> confidence(25, Eigen::VectorXd::Ones(k.joint_count()));
  const std::vector<int> swap = side_swap(k, Limb::arm_left, Limb::arm_right);
  for (int i = 10; i < 14; ++i) {
    for (int j = 0; j < k.joint_count(); ++j) frames[i].row(j) = raised.row(swap[j]);
  }
  PoseFilter f(k, standing_model(k), stages(true, StandInMode::hold, 0.0));
  const auto poses = run(f, frames, confidence);
  PoseFilter unswapped(k, standing_model(k), stages(true, StandInMode::hold, 0.0));
  const auto reference = run(unswapped, std::vector<PositionsMatrix>(25, raised), confidence);
  const int wrist_left = k.joint_index("WristLeft");
  for (int i = 10; i < 14; ++i) {
    SCOPED_TRACE(i);
    EXPECT_TRUE(poses[i].flags[wrist_left] & flag_swap_repaired);
    EXPECT_TRUE(poses[i].flags[k.joint_index("HandRight")] & flag_swap_repaired);
    // Repaired exactly: the pose of the frame as it should have been.
    EXPECT_LT((poses[i].positions - reference[i].positions).cwiseAbs().maxCoeff(), 1e-12);
  }
  EXPECT_FALSE(poses[20].flags[wrist_left] & flag_swap_repaired);
}

TEST(StandIn, PredictionMovesOnAndComesToRest) {
  const SkeletonProfile& k = profile("kinect_v2");
  const int wrist = k.joint_index("WristRight");
  const int elbow = k.joint_index("ElbowRight");
  const PositionsMatrix still = standing(k);
  const Eigen::RowVector3d forearm = still.row(wrist) - still.row(elbow);
  // The forearm swings forward (toward the camera, -z) about the elbow at a constant rate, so
  // the model follows the observation exactly, until the wrist is lost at frame 20.
  const double rate_rad_s = 1.2;
  std::vector<PositionsMatrix> frames;
  std::vector<Eigen::VectorXd> confidence;
  for (int i = 0; i < 60; ++i) {
    const double angle = rate_rad_s * std::min(i, 20) / kRate_hz;
    PositionsMatrix p = still;
    // A turn about the x axis; the hanging forearm (y < 0) comes forward, toward -z.
    p.row(wrist) = still.row(elbow) +
                   Eigen::RowVector3d(forearm.x(), forearm.y() * std::cos(angle) - forearm.z() * std::sin(angle),
                                      forearm.y() * std::sin(angle) + forearm.z() * std::cos(angle));
    frames.push_back(p);
    Eigen::VectorXd c = Eigen::VectorXd::Ones(k.joint_count());
    if (i >= 20) c[wrist] = 0.0;
    confidence.push_back(c);
  }
  const double decay_s = 0.15;
  const double speed_m_s = rate_rad_s * std::abs(forearm.y());
  for (const StandInMode mode : {StandInMode::predict, StandInMode::hold}) {
    FilterConfig c = stages(false, mode, 0.0);
    c.stand_in.decay_s = decay_s;
    PoseFilter f(k, standing_model(k), c);
    const auto poses = run(f, frames, confidence);
    const double moved = (poses.back().positions.row(wrist) - poses[19].positions.row(wrist)).norm();
    EXPECT_TRUE(poses[30].flags[wrist] & flag_held);
    if (mode == StandInMode::predict) {
      // On at the wrist's speed, decaying: at most speed * decay_s further, and nearly all of it
      // after 40 frames (1.3 s, almost nine time constants).
      EXPECT_GT(moved, 0.8 * speed_m_s * decay_s);
      EXPECT_LT(moved, 1.05 * speed_m_s * decay_s);
    } else {
      EXPECT_LT(moved, 1e-6);  // Eq. (1): the last observation, relative to the torso root
    }
  }
}
