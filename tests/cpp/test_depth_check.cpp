// The depth check (depth_check.hpp): a joint the tracker puts in front of the surface the camera
// saw goes back along its ray before the model solves the frame; an occluded joint, a hole and a
// pixel outside the image change nothing; bad depth input is refused and changes nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "kinfilter/depth_check.hpp"
#include "kinfilter/multi_filter.hpp"
#include "kinfilter/pose_filter.hpp"
#include "standing_pose.hpp"

using namespace kinfilter;

namespace {

constexpr double kRate_hz = 30.0;
// Enough identical frames for the spline's delay and the smoother's span to fill, so the last
// pose is the one solved from this frame alone.
constexpr int kFrames = 20;
const SkeletonProfile& kinect() { return profile("kinect_v2"); }

// The model of the standing pose's own bones: the true pose is then exactly valid, and the
// output departs from it only where the observation does.
BodyModel standing_model() {
  const PositionsMatrix p = standing(kinect());
  std::array<double, kBoneCount> lengths{};
  for (int l = 0; l < kLimbCount; ++l) {
    const LimbJoints& j = kinect().limbs[l];
    lengths[2 * l] = (p.row(j.middle) - p.row(j.root)).norm();
    lengths[2 * l + 1] = (p.row(j.end) - p.row(j.middle)).norm();
  }
  return BodyModel::from_lengths(lengths);
}

// A 320 x 240 depth camera with the test driver's fields of view (1.0 x 0.75 rad).
DepthIntrinsics camera() { return DepthIntrinsics::from_field_of_view(320, 240, 1.0, 0.75); }

struct Scene {
  PositionsMatrix truth;     // the performer: the standing pose, right wrist against the wall
  PositionsMatrix tracked;   // the tracker's: the right wrist 20 cm in front of the wall, on its ray
  DepthMatrix depth_mm;      // the wall, and the body's front surface at every other joint
  double wall_m = 0.0;
  double wrist_radius_m = 0.0;
};

int right_wrist() { return kinect().limbs[static_cast<int>(Limb::arm_right)].end; }

// The camera sees a wall just behind the hanging right wrist (the wrist's part touches it) and,
// at each other joint the check reads, that joint's part (its front at the joint's depth less
// the part's radius, over a disc of its projected radius and a pixel more). The tracker puts the
// right wrist 20 cm nearer the camera along the same ray, where the camera saw the wall.
Scene make_scene(const SelfCollision& shapes) {
  const SkeletonProfile& k = kinect();
  const DepthIntrinsics c = camera();
  Scene s;
  s.truth = standing(k);
  const int wrist = right_wrist();
  s.wrist_radius_m = *depth_check_radius_m(k, shapes, wrist);
  // The wall's depth in whole millimetres, and the true wrist moved along its ray to touch it.
  s.wall_m = std::round((s.truth(wrist, 2) + s.wrist_radius_m) * 1000.0) / 1000.0;
  const double touching_m = s.wall_m - s.wrist_radius_m;
  s.truth.row(wrist) *= touching_m / s.truth(wrist, 2);
  s.depth_mm = DepthMatrix::Constant(c.height_px, c.width_px, static_cast<std::uint16_t>(s.wall_m * 1000.0));
  for (int j = 0; j < k.joint_count(); ++j) {
    const std::optional<double> r = depth_check_radius_m(k, shapes, j);
    if (!r || j == wrist) continue;
    const Vec3 p = s.truth.row(j).transpose();
    const Vec3 pixel = c.world_to_depth(p);
    const double disc_px = *r * c.fx_px / p.z() + 1.0;
    const auto front = static_cast<std::uint16_t>(std::lround((p.z() - *r) * 1000.0));
    for (int v = 0; v < c.height_px; ++v) {
      for (int u = 0; u < c.width_px; ++u) {
        if (std::hypot(u - pixel.x(), v - pixel.y()) <= disc_px) {
          s.depth_mm(v, u) = std::min(s.depth_mm(v, u), front);
        }
      }
    }
  }
  s.tracked = s.truth;
  s.tracked.row(wrist) *= (s.wall_m - 0.20) / s.truth(wrist, 2);
  return s;
}

// The last pose of a stream of identical frames.
Pose last_pose(PoseFilter& f, const PositionsMatrix& frame, const DepthImage* depth) {
  const Eigen::VectorXd confidence = Eigen::VectorXd::Ones(frame.rows());
  Pose last;
  for (int i = 0; i < kFrames; ++i) {
    for (Pose& p : f.update(frame, confidence, i / kRate_hz, depth)) last = p;
  }
  for (Pose& p : f.flush()) last = p;
  return last;
}

void expect_valid_right_arm(const Pose& pose, const BodyModel& model) {
  const LimbJoints& j = kinect().limbs[static_cast<int>(Limb::arm_right)];
  const Vec3 shoulder = pose.positions.row(j.root).transpose();
  const Vec3 elbow = pose.positions.row(j.middle).transpose();
  const Vec3 wrist = pose.positions.row(j.end).transpose();
  // The IK places the bones in double precision: exact to rounding.
  EXPECT_NEAR((elbow - shoulder).norm(), model.bone_lengths_m[2], 1e-9);
  EXPECT_NEAR((wrist - elbow).norm(), model.bone_lengths_m[3], 1e-9);
  const int l = index_of(Limb::arm_right);
  LimbAngles angles;
  angles.elevation_plane_rad = pose.joint_angles_rad[kAnglesPerLimb * l + 0];
  angles.elevation_rad = pose.joint_angles_rad[kAnglesPerLimb * l + 1];
  angles.rotation_rad = pose.joint_angles_rad[kAnglesPerLimb * l + 2];
  angles.flexion_rad = pose.joint_angles_rad[kAnglesPerLimb * l + 3];
  EXPECT_TRUE(within_limits(model.limits(Limb::arm_right), angles));
}

}  // namespace

TEST(DepthIntrinsics, FromFieldOfViewIsOpenNI2sPinholeAndItsInverse) {
  const DepthIntrinsics c = DepthIntrinsics::from_field_of_view(32, 24, 1.0, 0.75);
  // OpenNI2's convertDepthToWorld, written out: x = (u / W - 1/2) z 2 tan(hfov / 2),
  // y = (1/2 - v / H) z 2 tan(vfov / 2).
  for (const auto& [u, v] : {std::pair{0, 0}, std::pair{16, 12}, std::pair{31, 23}, std::pair{5, 20}}) {
    const Vec3 p = c.depth_to_world(u, v, 1.5);
    EXPECT_NEAR(p.x(), (u / 32.0 - 0.5) * 1.5 * 2 * std::tan(0.5), 1e-12);
    EXPECT_NEAR(p.y(), (0.5 - v / 24.0) * 1.5 * 2 * std::tan(0.375), 1e-12);
    EXPECT_EQ(p.z(), 1.5);
    const Vec3 back = c.world_to_depth(p);
    EXPECT_NEAR(back.x(), u, 1e-12);
    EXPECT_NEAR(back.y(), v, 1e-12);
  }
  EXPECT_THROW(DepthIntrinsics::from_field_of_view(32, 24, 0.0, 0.75), std::invalid_argument);
  EXPECT_THROW(DepthIntrinsics::from_field_of_view(0, 24, 1.0, 0.75), std::invalid_argument);
}

TEST(DepthCheck, SurfaceDepthIsTheNearestValidSampleAndNeedsHalfThePatch) {
  DepthMatrix d = DepthMatrix::Constant(24, 32, 2000);
  d(12, 16) = 1500;  // the patch's centre sample
  const DepthImage frame{DepthIntrinsics::from_field_of_view(32, 24, 1.0, 0.75), d};
  EXPECT_DOUBLE_EQ(*surface_depth_m(frame, 16.0, 12.0, 4.0), 1.5);
  // A corner pixel: only 9 of the 25 samples fall inside the image.
  EXPECT_FALSE(surface_depth_m(frame, 0.0, 0.0, 4.0));
  d.block(8, 12, 9, 9).setZero();  // a hole over the whole patch
  EXPECT_FALSE(surface_depth_m(frame, 16.0, 12.0, 4.0));
}

TEST(DepthCheck, OnlyJointsWithARoleInFrontOfTheCameraAreChecked) {
  const SkeletonProfile& k = kinect();
  const SelfCollision shapes(k, BodyModel::from_height(1.7), CollisionConfig{});
  const DepthMatrix wall = DepthMatrix::Constant(240, 320, 4000);
  const DepthImage depth{camera(), wall};
  PositionsMatrix p = standing(k);
  const int spine = k.joint_index("SpineMid"), hand_tip = k.joint_index("HandTipLeft");
  p.row(k.head) << 1.0, 0.0, 1e-300;  // a hair in front of the camera's plane: far outside the image
  p.row(k.neck) << 0.0, 0.5, -1.0;    // behind the camera
  const PositionsMatrix before = p;
  const JointMask moved = depth_check(k, shapes, depth, p, JointMask(k.joint_count(), 1));
  for (const int j : {k.head, k.neck, spine, hand_tip}) {
    EXPECT_FALSE(moved[j]) << k.joint_names[j];
    EXPECT_EQ(p.row(j), before.row(j)) << k.joint_names[j];
  }
  EXPECT_FALSE(depth_check_radius_m(k, shapes, spine));
  // The joints with a role, 1.5 m in front of the wall, all go back to it.
  EXPECT_TRUE(moved[k.pelvis]);
  EXPECT_NEAR(p(k.pelvis, 2), 4.0 - *depth_check_radius_m(k, shapes, k.pelvis), 1e-12);
}

TEST(DepthCheck, AHandInFrontOfTheWallItsCameraSawGoesBackAndTheArmStaysValid) {
  const BodyModel model = standing_model();
  PoseFilter with_depth(kinect(), model, FilterConfig{});
  const Scene s = make_scene(with_depth.collision());
  const DepthImage depth{camera(), s.depth_mm};
  const int wrist = right_wrist();

  const Pose repaired = last_pose(with_depth, s.tracked, &depth);
  PoseFilter reference(kinect(), model, FilterConfig{});
  const Pose truth = last_pose(reference, s.truth, nullptr);
  PoseFilter without_depth(kinect(), model, FilterConfig{});
  const Pose unrepaired = last_pose(without_depth, s.tracked, nullptr);

  // The wrist is back on the wall's side, where the performer's is: the check's target is the
  // true wrist to rounding, so the model solves the true observation. (The true wrist was moved
  // up to 0.5 mm to touch a wall of whole millimetres, off the model's forearm, which the fit
  // takes back: 1 mm.)
  EXPECT_NEAR(repaired.positions(wrist, 2), s.wall_m - s.wrist_radius_m, 1e-3);
  EXPECT_LT((repaired.positions - truth.positions).rowwise().norm().maxCoeff(), 1e-6);
  EXPECT_TRUE(repaired.flags[wrist] & flag_depth_repaired);
  EXPECT_TRUE(repaired.flags[wrist] & flag_observed);
  for (int j = 0; j < kinect().joint_count(); ++j) {
    if (j != wrist) EXPECT_FALSE(repaired.flags[j] & flag_depth_repaired) << kinect().joint_names[j];
  }
  expect_valid_right_arm(repaired, model);
  // Without the depth map the model cannot know: the wrist stays well in front of the wall.
  EXPECT_LT(unrepaired.positions(wrist, 2), s.wall_m - 0.1);
  EXPECT_FALSE(unrepaired.flags[wrist] & flag_depth_repaired);
}

TEST(DepthCheck, AnOccludedHandAHoleAndAPixelOutsideTheImageAreLeftAlone) {
  const BodyModel model = standing_model();
  PoseFilter probe(kinect(), model, FilterConfig{});
  const Scene s = make_scene(probe.collision());
  const int wrist = right_wrist();
  const DepthIntrinsics c = camera();
  const Vec3 pixel = c.world_to_depth(s.tracked.row(wrist).transpose());
  const auto u = static_cast<int>(std::lround(pixel.x()));
  const auto v = static_cast<int>(std::lround(pixel.y()));
  const int half = 12;  // beyond the wrist's patch (its part's radius: a few pixels here)

  PoseFilter plain(kinect(), model, FilterConfig{});
  const Pose alone = last_pose(plain, s.tracked, nullptr);

  DepthMatrix occluded = s.depth_mm;  // something 1.2 m from the camera hides the hand
  occluded.block(v - half, u - half, 2 * half + 1, 2 * half + 1).setConstant(1200);
  DepthMatrix hole = s.depth_mm;  // no depth where the hand is
  hole.block(v - half, u - half, 2 * half + 1, 2 * half + 1).setZero();
  DepthIntrinsics shifted = c;  // the whole body left of the image, before a wall at 4 m
  shifted.cx_px = c.cx_px - c.width_px - 20.0;
  const DepthMatrix wall_everywhere = DepthMatrix::Constant(c.height_px, c.width_px, 4000);

  const struct {
    const char* name;
    DepthImage depth;
  } cases[] = {{"occluded", {c, occluded}}, {"hole", {c, hole}}, {"outside the image", {shifted, wall_everywhere}}};
  for (const auto& test : cases) {
    PoseFilter f(kinect(), model, FilterConfig{});
    const Pose pose = last_pose(f, s.tracked, &test.depth);
    // Every other joint sees its own part (or lies outside the image too): the whole pose is
    // the one without a depth map, to the bit.
    EXPECT_EQ(pose.positions, alone.positions) << test.name;
    EXPECT_EQ(pose.flags, alone.flags) << test.name;
  }
}

TEST(DepthCheck, BadDepthInputIsRefusedNamingItAndChangesNothing) {
  const BodyModel model = standing_model();
  PoseFilter f(kinect(), model, FilterConfig{});
  PoseFilter twin(kinect(), model, FilterConfig{});
  const Scene s = make_scene(f.collision());
  const DepthImage good{camera(), s.depth_mm};
  const Eigen::VectorXd confidence = Eigen::VectorXd::Ones(s.tracked.rows());

  const DepthMatrix small = DepthMatrix::Constant(24, 32, 1000);
  DepthIntrinsics no_focal = camera();
  no_focal.fx_px = 0.0;
  DepthIntrinsics nan_centre = camera();
  nan_centre.cy_px = std::nan("");
  const struct {
    DepthImage depth;
    std::string message;
  } bad[] = {
      {{camera(), small},
       "depth.depth_mm: expected shape (240, 320) (intrinsics.height_px, intrinsics.width_px), got (24, 32)"},
      {{no_focal, s.depth_mm}, "depth.intrinsics.fx_px = 0, expected pixels in (0, 1e+06]"},
      {{nan_centre, s.depth_mm}, "depth.intrinsics.cy_px = nan, expected pixels in [-1e+06, 1e+06]"},
  };
  for (int i = 0; i < kFrames; ++i) {
    const double t_s = i / kRate_hz;
    for (const auto& b : bad) {
      try {
        f.update(s.tracked, confidence, t_s, &b.depth);
        ADD_FAILURE() << "accepted: " << b.message;
      } catch (const std::invalid_argument& e) {
        EXPECT_EQ(std::string(e.what()), b.message);
      }
      EXPECT_THROW(f.check_frame(s.tracked, confidence, t_s, &b.depth), std::invalid_argument);
    }
    const std::vector<Pose> got = f.update(s.tracked, confidence, t_s, &good);
    const std::vector<Pose> expected = twin.update(s.tracked, confidence, t_s, &good);
    ASSERT_EQ(got.size(), expected.size());
    for (std::size_t k = 0; k < got.size(); ++k) {
      EXPECT_EQ(got[k].positions, expected[k].positions);
      EXPECT_EQ(got[k].flags, expected[k].flags);
    }
  }
}

TEST(DepthCheck, EveryBodyOfAMultiFilterIsCheckedAgainstTheFramesDepth) {
  const BodyModel model = standing_model();
  MultiFilter multi(kinect(), model, FilterConfig{});
  PoseFilter alone(kinect(), model, FilterConfig{});
  const Scene s = make_scene(alone.collision());
  const DepthImage depth{camera(), s.depth_mm};
  const Eigen::VectorXd confidence = Eigen::VectorXd::Ones(s.tracked.rows());
  const DepthMatrix small = DepthMatrix::Constant(24, 32, 1000);
  const DepthImage bad{camera(), small};
  const std::vector<BodyFrame> bodies = {{3, s.tracked, confidence}};
  EXPECT_THROW(multi.update(bodies, 0.0, &bad), std::invalid_argument);
  EXPECT_TRUE(multi.ids().empty());  // refused before any body was made
  for (int i = 0; i < kFrames; ++i) {
    const double t_s = i / kRate_hz;
    const std::map<BodyId, std::vector<Pose>> got = multi.update(bodies, t_s, &depth);
    const std::vector<Pose> expected = alone.update(s.tracked, confidence, t_s, &depth);
    ASSERT_EQ(got.size(), expected.size());
    if (got.empty()) continue;
    ASSERT_EQ(got.at(3).size(), 1u);
    EXPECT_EQ(got.at(3).front().positions, expected.front().positions);
    EXPECT_TRUE(got.at(3).front().flags[right_wrist()] & flag_depth_repaired);
  }
}
