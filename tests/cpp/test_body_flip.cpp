// The whole-body flip repair (observation_trust.hpp: mirror_groups, flipped, repair_side_swaps)
// on the KERAAL Kinect v2 recordings: a tracker's flip of every left/right label is undone, the
// recordings as they are keep theirs, and so does a performer who turns round.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "kinfilter/keraal.hpp"
#include "kinfilter/pose_filter.hpp"

using namespace kinfilter;

namespace {

constexpr double kPeriod_s = 1.0 / 30.0;

std::vector<PositionsMatrix> keraal(const char* exercise) {
  return read_keraal_kinect(std::string(KINFILTER_TEST_RECORDINGS "/keraal/G3-Kinect-") + exercise +
                            "-P1T1-Unknown-C-0.txt");
}

std::vector<Pose> filtered(const std::vector<PositionsMatrix>& frames) {
  PoseFilter f(profile("kinect_v2"), BodyModel::from_height(1.75), FilterConfig{});
  std::vector<Pose> out;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    for (Pose& p : f.update(frames[k], Eigen::VectorXd::Ones(frames[k].rows()), k * kPeriod_s)) {
      out.push_back(std::move(p));
    }
  }
  for (Pose& p : f.flush()) out.push_back(std::move(p));
  return out;
}

int swap_repaired(const std::vector<Pose>& poses, std::size_t from = 0, std::size_t to = SIZE_MAX) {
  int count = 0;
  for (std::size_t k = from; k < std::min(to, poses.size()); ++k) {
    for (const auto flags : poses[k].flags) count += (flags & flag_swap_repaired) ? 1 : 0;
  }
  return count;
}

}  // namespace

TEST(BodyFlip, MirrorGroupsPairTheProfilesNamesakes) {
  const SkeletonProfile& k = profile("kinect_v2");
  const MirrorGroups kinect = mirror_groups(k);
  EXPECT_EQ(kinect.body[k.joint_index("ShoulderLeft")], k.joint_index("ShoulderRight"));
  EXPECT_EQ(kinect.body[k.joint_index("ThumbRight")], k.joint_index("ThumbLeft"));
  EXPECT_EQ(kinect.body[k.joint_index("Neck")], k.joint_index("Neck"));
  EXPECT_EQ(kinect.legs[k.joint_index("HipLeft")], k.joint_index("HipRight"));
  EXPECT_EQ(kinect.legs[k.joint_index("FootRight")], k.joint_index("FootLeft"));
  EXPECT_EQ(kinect.legs[k.joint_index("WristLeft")], k.joint_index("WristLeft"));
  const SkeletonProfile& a = profile("azure_kinect");
  const MirrorGroups azure = mirror_groups(a);
  EXPECT_EQ(azure.body[a.joint_index("CLAVICLE_LEFT")], a.joint_index("CLAVICLE_RIGHT"));
  EXPECT_EQ(azure.face[a.joint_index("EAR_RIGHT")], a.joint_index("EAR_LEFT"));
  EXPECT_EQ(azure.body[a.joint_index("EYE_LEFT")], a.joint_index("EYE_LEFT"));
  EXPECT_EQ(azure.face[a.joint_index("NOSE")], a.joint_index("NOSE"));
}

// KERAAL has only the three C-0 trials the defaults were tuned on: none is held out.
TEST(BodyFlip, AWholeBodyFlipOfThirtyFramesIsRepaired) {
  const SkeletonProfile& k = profile("kinect_v2");
  const std::vector<int> mirror = mirror_groups(k).body;
  const std::vector<PositionsMatrix> frames = keraal("CTK");
  std::vector<PositionsMatrix> flipped = frames;
  const std::size_t first = 80, last = 110;
  for (std::size_t i = first; i < last; ++i) {
    for (int j = 0; j < k.joint_count(); ++j) flipped[i].row(j) = frames[i].row(mirror[j]);
  }
  const std::vector<Pose> reference = filtered(frames);
  const std::vector<Pose> poses = filtered(flipped);
  ASSERT_EQ(poses.size(), reference.size());
  const int wrist = k.joint_index("WristLeft"), neck = k.neck;
  const int hip_left = k.limb(Limb::leg_left).root, hip_right = k.limb(Limb::leg_right).root;
  int on_left = 0;
  double arm_error_m = 0.0;
  int arm_joints = 0;
  for (std::size_t i = first; i < last; ++i) {
    SCOPED_TRACE(i);
    const Vec3 right = (reference[i].positions.row(hip_right) - reference[i].positions.row(hip_left)).transpose();
    const Vec3 wrist_from_neck = (poses[i].positions.row(wrist) - reference[i].positions.row(neck)).transpose();
    on_left += wrist_from_neck.dot(right) < 0.0 ? 1 : 0;
    EXPECT_TRUE(poses[i].flags[wrist] & flag_swap_repaired);
    EXPECT_TRUE(poses[i].flags[hip_left] & flag_swap_repaired);
    for (const Limb arm : kArms) {
      const LimbJoints& j = k.limb(arm);
      for (const int joint : {j.root, j.middle, j.end}) {
        arm_error_m += (poses[i].positions.row(joint) - reference[i].positions.row(joint)).norm();
        ++arm_joints;
      }
    }
  }
  EXPECT_GE(on_left, 0.95 * (last - first));
  EXPECT_LE(arm_error_m / arm_joints, 0.06);
  EXPECT_EQ(swap_repaired(poses, 0, first), 0);
  EXPECT_EQ(swap_repaired(poses, last), 0);
}

TEST(BodyFlip, TheLegsFlippedWithTheirHipsAreRepaired) {
  const SkeletonProfile& k = profile("kinect_v2");
  const std::vector<int> legs = mirror_groups(k).legs;
  std::vector<PositionsMatrix> frames = keraal("CTK");
  for (std::size_t i = 80; i < 110; ++i) {
    const PositionsMatrix seen = frames[i];
    for (int j = 0; j < k.joint_count(); ++j) frames[i].row(j) = seen.row(legs[j]);
  }
  const std::vector<Pose> poses = filtered(frames);
  for (std::size_t i = 80; i < 110; ++i) {
    SCOPED_TRACE(i);
    EXPECT_TRUE(poses[i].flags[k.joint_index("HipLeft")] & flag_swap_repaired);
    EXPECT_TRUE(poses[i].flags[k.joint_index("AnkleRight")] & flag_swap_repaired);
    EXPECT_FALSE(poses[i].flags[k.joint_index("WristLeft")] & flag_swap_repaired);
  }
}

TEST(BodyFlip, TheRecordingsAsTheyAreKeepTheirLabels) {
  for (const char* trial : {"CTK", "ELK", "RTK"}) {
    EXPECT_EQ(swap_repaired(filtered(keraal(trial))), 0) << trial;
  }
}

// A performer who turns round: CTK's frames turned about the vertical through the pelvis by a
// half turn, at 90 degrees/s from its frame 40 on and at 360 degrees/s.
TEST(BodyFlip, APerformerTurningRoundKeepsTheirLabels) {
  const SkeletonProfile& k = profile("kinect_v2");
  for (const double speed_deg_s : {90.0, 360.0}) {
    std::vector<PositionsMatrix> frames = keraal("CTK");
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const double t_s = std::max(0.0, (static_cast<double>(i) - 40.0) * kPeriod_s);
      const double angle = std::min(M_PI, speed_deg_s * M_PI / 180.0 * t_s);
      const Eigen::Matrix3d turn = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY()).toRotationMatrix();
      const Eigen::RowVector3d pelvis = frames[i].row(k.pelvis);
      for (int j = 0; j < k.joint_count(); ++j) {
        frames[i].row(j) = pelvis + (frames[i].row(j) - pelvis) * turn.transpose();
      }
    }
    EXPECT_EQ(swap_repaired(filtered(frames)), 0) << speed_deg_s;
  }
}
