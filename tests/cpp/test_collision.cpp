#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "kinfilter/collision.hpp"
#include "kinfilter/pose_filter.hpp"
#include "standing_pose.hpp"

using namespace kinfilter;

namespace {


// Algorithm 1's stages alone: without the model's observation tests and the smoother, only the
// IK and the self-collision stage move a joint.
FilterConfig published(FilterConfig c) {
  c.trust.enabled = false;
  c.smoother.span_s = 0.0;
  return c;
}

FilterConfig no_delay() {
  FilterConfig c;
  c.interpolation = Interpolation::none;
  return published(c);
}

// Filters frames one by one and returns the poses.
std::vector<Pose> run(PoseFilter& f, const std::vector<PositionsMatrix>& frames) {
  std::vector<Pose> out;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    for (auto& p : f.update(frames[i], Eigen::VectorXd::Ones(frames[i].rows()), i / 30.0)) {
      out.push_back(p);
    }
  }
  for (auto& p : f.flush()) out.push_back(p);
  return out;
}

// An axis-aligned box as 8 vertices and 12 outward triangles.
void box_mesh(const Vec3& lo, const Vec3& hi, PositionsMatrix& v, TrianglesMatrix& t) {
  v.resize(8, 3);
  for (int i = 0; i < 8; ++i) {
    v.row(i) << (i & 1 ? hi.x() : lo.x()), (i & 2 ? hi.y() : lo.y()), (i & 4 ? hi.z() : lo.z());
  }
  t.resize(12, 3);
  t << 0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1,
      3, 5, 3, 7, 5;
}

}  // namespace

TEST(SelfCollision, ShapesScaleWithTheLearnedLengths) {
  const SkeletonProfile& k = profile("kinect_v2");
  SelfCollision c(k, BodyModel::from_height(1.70), CollisionConfig{});
  EXPECT_NEAR(c.height_m(), 1.70, 1e-9);  // Contini's ratios, inverted
  EXPECT_NEAR(c.radius_m(Segment::head), SegmentShapeRatios::head_radius * 1.70, 1e-12);
  c.set_bone_lengths(BodyModel::from_height(1.50).bone_lengths_m);
  EXPECT_NEAR(c.height_m(), 1.50, 1e-9);
  EXPECT_NEAR(c.radius_m(Segment::forearm_right), SegmentShapeRatios::forearm_radius * 1.50, 1e-12);
}

TEST(SelfCollision, PlacedShapesSitOnTheirJoints) {
  const SkeletonProfile& k = profile("kinect_v2");
  const SelfCollision c(k, BodyModel::from_height(1.75), CollisionConfig{});
  const PositionsMatrix pose = standing(k);
  const auto shapes = c.shapes(pose);
  ASSERT_EQ(static_cast<int>(shapes.size()), kSegmentCount);
  const auto joint = [&](const char* name) { return Vec3(pose.row(k.joint_index(name)).transpose()); };
  // Exact but for rounding: the shapes are placed by a few products of unit vectors.
  constexpr double kTolerance_m = 1e-12;
  const PlacedShape& head = shapes[static_cast<int>(Segment::head)];
  EXPECT_EQ(head.kind, PlacedShape::Kind::sphere);
  EXPECT_TRUE(head.center.isApprox(joint("Head"), kTolerance_m));
  EXPECT_DOUBLE_EQ(head.radius_m, c.radius_m(Segment::head));
  // A limb capsule starts at its proximal joint and points at the distal one.
  const PlacedShape& forearm = shapes[static_cast<int>(Segment::forearm_right)];
  EXPECT_EQ(forearm.segment, Segment::forearm_right);
  EXPECT_EQ(forearm.kind, PlacedShape::Kind::capsule);
  const Vec3 along = (joint("WristRight") - joint("ElbowRight")).normalized();
  EXPECT_NEAR((forearm.rotation.col(2) - along).norm(), 0.0, kTolerance_m);
  EXPECT_NEAR((forearm.center - 0.5 * forearm.length_m * along - joint("ElbowRight")).norm(), 0.0, kTolerance_m);
  EXPECT_DOUBLE_EQ(forearm.radius_m, c.radius_m(Segment::forearm_right));
  // The torso box spans pelvis to neck along the trunk's up axis.
  const PlacedShape& torso = shapes[static_cast<int>(Segment::torso)];
  EXPECT_EQ(torso.kind, PlacedShape::Kind::box);
  const Vec3 pelvis = joint("SpineBase"), neck = joint("SpineShoulder");
  EXPECT_NEAR((torso.center - 0.5 * (pelvis + neck)).norm(), 0.0, kTolerance_m);
  EXPECT_NEAR(torso.half_size_m.z(), 0.5 * (neck - pelvis).norm(), kTolerance_m);
  EXPECT_DOUBLE_EQ(torso.half_size_m.y(), c.radius_m(Segment::torso));
  EXPECT_TRUE(torso.rotation.isUnitary(kTolerance_m));
}

TEST(SelfCollision, AdjacentSegmentsAreNeverCheckedAndGroupsSwitchOff) {
  const SkeletonProfile& k = profile("kinect_v2");
  SelfCollision all(k, BodyModel::from_height(1.70), CollisionConfig{});
  struct Row {
    Segment a, b;
    bool checked;
  };
  for (const Row& r : {Row{Segment::upper_arm_left, Segment::torso, false},
                       Row{Segment::upper_arm_left, Segment::forearm_left, false},
                       Row{Segment::forearm_left, Segment::hand_left, false},
                       Row{Segment::thigh_left, Segment::shank_left, false},
                       Row{Segment::head, Segment::torso, false},
                       Row{Segment::thigh_left, Segment::pelvis, false},
                       Row{Segment::forearm_left, Segment::torso, true},
                       Row{Segment::hand_right, Segment::head, true},
                       Row{Segment::forearm_left, Segment::forearm_right, true},
                       Row{Segment::hand_left, Segment::thigh_left, true},
                       Row{Segment::shank_left, Segment::shank_right, true}}) {
    EXPECT_EQ(all.checks(r.a, r.b), r.checked) << segment_names()[static_cast<int>(r.a)] << " - "
                                               << segment_names()[static_cast<int>(r.b)];
    EXPECT_EQ(all.checks(r.b, r.a), r.checked);
  }
  CollisionConfig c;
  c.arm_arm = false;
  c.leg_leg = false;
  SelfCollision some(k, BodyModel::from_height(1.70), c);
  EXPECT_FALSE(some.checks(Segment::forearm_left, Segment::forearm_right));
  EXPECT_FALSE(some.checks(Segment::shank_left, Segment::shank_right));
  EXPECT_TRUE(some.checks(Segment::forearm_left, Segment::torso));
}

TEST(SelfCollision, PenetrationDepthOfAHandInTheHeadIsTheOverlapOfTheRadii) {
  const SkeletonProfile& k = profile("kinect_v2");
  const SelfCollision c(k, BodyModel::from_height(1.70), CollisionConfig{});
  PositionsMatrix p = standing(k);
  EXPECT_EQ(c.max_penetration_m(p), 0.0);
  for (const auto& [a, b] : c.colliding_pairs(p)) {
    ADD_FAILURE() << segment_names()[static_cast<int>(a)] << " - " << segment_names()[static_cast<int>(b)];
  }
  // The left forearm points straight down from above, its wrist `gap` left of the head's centre
  // at the head's height, the hand continuing down: the nearest points of the forearm's and the
  // hand's axes to the centre are both the wrist, so each reaches into the sphere by its radius
  // + the head's - gap.
  const double gap = 0.08;
  const Vec3 head = p.row(k.head).transpose();
  p.row(k.joint_index("WristLeft")) = (head - Vec3(gap, 0, 0)).transpose();
  p.row(k.joint_index("ElbowLeft")) = (head - Vec3(gap, -0.248, 0)).transpose();
  const double expected = c.radius_m(Segment::head) - gap +
                          std::max(c.radius_m(Segment::hand_left), c.radius_m(Segment::forearm_left));
  ASSERT_GT(expected, 0.0);
  // GJK/EPA converge to well under a tenth of a millimetre on these primitives.
  EXPECT_NEAR(c.max_penetration_m(p), expected, 1e-4);
  bool found = false;
  for (const auto& [a, b] : c.colliding_pairs(p)) {
    found = found || (a == Segment::head && b == Segment::hand_left);
  }
  EXPECT_TRUE(found);
}

TEST(SelfCollision, TheBroadPhaseSendsOnlyOverlappingBoxesToFcl) {
  const SkeletonProfile& k = profile("kinect_v2");
  const SelfCollision c(k, BodyModel::from_height(1.70), CollisionConfig{});
  CollisionStats stats;
  c.max_penetration_m(standing(k), &stats);
  EXPECT_GT(stats.broad_tests, 20);
  EXPECT_LT(stats.narrow_tests, stats.broad_tests / 4);
}

TEST(SelfCollision, MeshesServeAsDetailedShapes) {
  const SkeletonProfile& k = profile("kinect_v2");
  SelfCollision c(k, BodyModel::from_height(1.70), CollisionConfig{});
  PositionsMatrix p = standing(k);
  // The left forearm crosses the chest 5 cm in front of the spine.
  p.row(k.joint_index("ElbowLeft")) << -0.2, 0.3, 2.45;
  p.row(k.joint_index("WristLeft")) << 0.05, 0.3, 2.45;
  const auto has = [&](Segment a, Segment b) {
    for (const auto& pair : c.colliding_pairs(p)) {
      if (pair == std::make_pair(a, b)) return true;
    }
    return false;
  };
  ASSERT_TRUE(has(Segment::torso, Segment::forearm_left));  // the default box
  // A thin slab in the torso's frame (x right, y forward, z up from the pelvis), 10 cm behind
  // the spine: the forearm in front misses it.
  PositionsMatrix v;
  TrianglesMatrix t;
  box_mesh(Vec3(-0.15, -0.14, 0.0), Vec3(0.15, -0.1, 0.5), v, t);
  c.set_segment_mesh(Segment::torso, v, t);
  EXPECT_FALSE(has(Segment::torso, Segment::forearm_left));
  // Moved to 2-6 cm in front of the spine, the slab meets the forearm again.
  box_mesh(Vec3(-0.15, 0.02, 0.0), Vec3(0.15, 0.06, 0.5), v, t);
  c.set_segment_mesh(Segment::torso, v, t);
  EXPECT_TRUE(has(Segment::torso, Segment::forearm_left));
  EXPECT_GT(c.max_penetration_m(p), 0.0);
  c.clear_segment_mesh(Segment::torso);
  EXPECT_TRUE(has(Segment::torso, Segment::forearm_left));
}

TEST(SelfCollision, BadMeshesAreRejectedAndChangeNothing) {
  const SkeletonProfile& k = profile("kinect_v2");
  SelfCollision c(k, BodyModel::from_height(1.70), CollisionConfig{});
  PositionsMatrix v;
  TrianglesMatrix t;
  box_mesh(Vec3(-0.1, -0.1, 0), Vec3(0.1, 0.1, 0.1), v, t);
  t(0, 0) = 8;
  EXPECT_THROW(c.set_segment_mesh(Segment::head, v, t), std::invalid_argument);
  EXPECT_THROW(c.set_segment_mesh(Segment::head, v.topRows(2), t.topRows(0)), std::invalid_argument);
  EXPECT_THROW(segment_from_name("tail"), std::out_of_range);
}

TEST(SelfCollision, FilterWithAMeshTorsoKeepsTheForearmOut) {
  const SkeletonProfile& k = profile("kinect_v2");
  PoseFilter f(k, BodyModel::from_height(1.70), no_delay());
  PositionsMatrix v;
  TrianglesMatrix t;
  box_mesh(Vec3(-0.15, -0.1, 0.0), Vec3(0.15, 0.1, 0.5), v, t);
  f.set_segment_mesh(Segment::torso, v, t);
  PositionsMatrix p = standing(k);
  p.row(k.joint_index("ElbowLeft")) << -0.3, 0.3, 2.35;
  p.row(k.joint_index("WristLeft")) << -0.02, 0.3, 2.45;  // inside the slab
  const auto poses = run(f, {standing(k), p, p});
  for (const Pose& pose : poses) EXPECT_LE(f.collision().max_penetration_m(pose.positions), 1e-3);
  const int wrist = k.joint_index("WristLeft");
  EXPECT_TRUE(poses.back().flags[wrist] & flag_collision);
}

// Fig. 8: a right hand behind the back, then reported at the torso's front surface (the tracker
// takes the depth of the body that hides it), stays behind.
TEST(SelfCollisionScenario, HandBehindTheTorsoStaysBehind) {
  const SkeletonProfile& k = profile("kinect_v2");
  PoseFilter f(k, BodyModel::from_height(1.70), no_delay());
  const int wrist = k.joint_index("WristRight");
  const int elbow = k.joint_index("ElbowRight");
  std::vector<PositionsMatrix> frames;
  for (int i = 0; i < 20; ++i) {
    PositionsMatrix p = standing(k);
    p.row(elbow) << 0.26, 0.2, 2.62;
    p.row(wrist) << 0.06, 0.08, i < 10 ? 2.7 : 2.44;  // 20 cm behind, then 6 cm in front
    frames.push_back(p);
  }
  const auto poses = run(f, frames);
  ASSERT_EQ(poses.size(), 20u);
  const double behind_m = f.collision().radius_m(Segment::torso) + f.collision().radius_m(Segment::hand_right);
  for (int i = 0; i < 20; ++i) {
    // z grows away from the camera: behind the back is z > 2.5 + the box's half depth + the hand.
    EXPECT_GT(poses[i].positions(wrist, 2), 2.5 + behind_m) << "frame " << i;
    EXPECT_LE(f.collision().max_penetration_m(poses[i].positions), 1e-3) << "frame " << i;
  }
  EXPECT_TRUE(poses[12].flags[wrist] & flag_collision);

  // Without the collision stage the hand follows the tracker to the front.
  FilterConfig off = no_delay();
  off.collision.enabled = false;
  PoseFilter g(k, BodyModel::from_height(1.70), off);
  EXPECT_LT(run(g, frames)[12].positions(wrist, 2), 2.5);
}

// Fig. 4c: a hand behind the head whose depth jumps to the face's stays behind the head.
TEST(SelfCollisionScenario, HandBehindTheHeadStaysBehind) {
  const SkeletonProfile& k = profile("kinect_v2");
  PoseFilter f(k, BodyModel::from_height(1.70), no_delay());
  const int wrist = k.joint_index("WristLeft");
  const int elbow = k.joint_index("ElbowLeft");
  std::vector<PositionsMatrix> frames;
  for (int i = 0; i < 20; ++i) {
    PositionsMatrix p = standing(k);
    p.row(elbow) << -0.3, 0.62, 2.56;
    p.row(wrist) << -0.04, 0.74, i < 10 ? 2.62 : 2.44;  // behind the head, then the face's depth
    frames.push_back(p);
  }
  const auto poses = run(f, frames);
  ASSERT_EQ(poses.size(), 20u);
  for (int i = 0; i < 20; ++i) {
    EXPECT_GT(poses[i].positions(wrist, 2), 2.5 + 0.05) << "frame " << i;  // behind the head's centre
    EXPECT_LE(f.collision().max_penetration_m(poses[i].positions), 1e-3) << "frame " << i;
  }
  EXPECT_TRUE(poses[15].flags[wrist] & flag_collision);
}

// Two forearms sweep across each other in front of the chest, 3 cm apart in depth: the filtered
// forearms touch at most, and the left one stays in front wherever they meet.
TEST(SelfCollisionScenario, CrossingForearmsDoNotPassThroughEachOther) {
  const SkeletonProfile& k = profile("kinect_v2");
  PoseFilter f(k, BodyModel::from_height(1.70), no_delay());
  const int wl = k.joint_index("WristLeft"), el = k.joint_index("ElbowLeft");
  const int wr = k.joint_index("WristRight"), er = k.joint_index("ElbowRight");
  std::vector<PositionsMatrix> frames;
  for (int i = 0; i <= 20; ++i) {
    const double s = i / 20.0;  // 0: wrists apart, 1: wrists crossed over
    PositionsMatrix p = standing(k);
    // The left forearm 3 cm in front of the right one: less than their radii add up to.
    p.row(el) << -0.24, 0.25, 2.24;
    p.row(er) << 0.24, 0.25, 2.27;
    p.row(wl) << -0.1 + 0.3 * s, 0.25, 2.24;
    p.row(wr) << 0.1 - 0.3 * s, 0.25, 2.27;
    frames.push_back(p);
  }
  const auto poses = run(f, frames);
  ASSERT_EQ(poses.size(), 21u);
  const SelfCollision& c = f.collision();
  bool collided = false;
  for (const Pose& pose : poses) {
    EXPECT_LE(c.max_penetration_m(pose.positions), 1e-3);
    collided = collided || (pose.flags[wr] & flag_collision);
  }
  EXPECT_TRUE(collided);
  // Unfiltered, the forearms of the crossed frames interpenetrate.
  EXPECT_GT(c.max_penetration_m(frames[12]), 5e-3);
  // Where the forearms come within a centimetre of each other, the left one is in front (nearer
  // the camera, smaller z), as it was before they met.
  int close = 0;
  for (const Pose& pose : poses) {
    const Vec3 a0 = pose.positions.row(el).transpose(), a1 = pose.positions.row(wl).transpose();
    const Vec3 b0 = pose.positions.row(er).transpose(), b1 = pose.positions.row(wr).transpose();
    // Closest points of the two segments, by dense sampling (1 mm steps are enough here).
    double best = 1e9;
    Vec3 left_point, right_point;
    for (int i = 0; i <= 250; ++i) {
      for (int j = 0; j <= 250; ++j) {
        const Vec3 pa = a0 + (a1 - a0) * (i / 250.0), pb = b0 + (b1 - b0) * (j / 250.0);
        if ((pa - pb).norm() < best) {
          best = (pa - pb).norm();
          left_point = pa;
          right_point = pb;
        }
      }
    }
    if (best > c.radius_m(Segment::forearm_left) + c.radius_m(Segment::forearm_right) + 0.01) continue;
    ++close;
    EXPECT_LT(left_point.z(), right_point.z()) << "t = " << pose.t_s;
  }
  EXPECT_GT(close, 0);
}

TEST(SelfCollision, ConfigValidationNamesTheField) {
  FilterConfig c;
  c.collision.clearance_m = -0.01;
  try {
    c.validate();
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("config.collision.clearance_m = -0.01, expected metres in [0, 0.1]"), std::string::npos);
  }
  c = FilterConfig{};
  c.collision.radius_scale = 5.0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  EXPECT_THROW(SelfCollision(profile("kinect_v2"), BodyModel::from_height(1.70), c.collision),
               std::invalid_argument);
}

TEST(SelfCollision, BadPosesAreRejected) {
  const SkeletonProfile& k = profile("kinect_v2");
  const SelfCollision c(k, BodyModel::from_height(1.70), CollisionConfig{});
  PositionsMatrix p = standing(k);
  EXPECT_THROW(c.max_penetration_m(p.topRows(24)), std::invalid_argument);
  p(3, 1) = std::nan("");
  EXPECT_THROW(c.colliding_pairs(p), std::invalid_argument);
}

TEST(SelfCollision, TheFilterResizesItsShapesWithTheBoneLengths) {
  const SkeletonProfile& k = profile("kinect_v2");
  PoseFilter f(k, BodyModel::from_height(1.70), FilterConfig{});
  f.set_bone_lengths(BodyModel::from_height(1.50).bone_lengths_m);
  EXPECT_NEAR(f.collision().height_m(), 1.50, 1e-9);
  auto bad = BodyModel::from_height(1.50).bone_lengths_m;
  bad[0] = 3.0;
  EXPECT_THROW(f.set_bone_lengths(bad), std::invalid_argument);
  EXPECT_NEAR(f.collision().height_m(), 1.50, 1e-9);  // unchanged
}

// Algorithm 1, line 9: two valid keyframes whose straight interpolation would drive the left hand
// through the right forearm; the interpolated poses are solved again and stay apart.
TEST(SelfCollisionScenario, InterpolatedPosesAreCheckedAgain) {
  const SkeletonProfile& k = profile("kinect_v2");
  const int wl = k.joint_index("WristLeft"), el = k.joint_index("ElbowLeft");
  const int wr = k.joint_index("WristRight"), er = k.joint_index("ElbowRight");
  std::vector<PositionsMatrix> frames;
  for (int i = 0; i < 6; ++i) {
    PositionsMatrix p = standing(k);
    p.row(er) << 0.3, 0.2, 2.38;
    p.row(wr) << 0.05, 0.27, 2.24;  // the right forearm across the chest
    p.row(el) << -0.3, 0.2, 2.4;
    if (i < 3) {
      p.row(wl) << -0.05, 0.3, 2.12;  // in front of it
    } else {
      p.row(wl) << 0.25, 0.3, 2.32;  // behind it, further right
    }
    frames.push_back(p);
  }
  FilterConfig c;
  c.interpolation = Interpolation::linear;
  c.output_rate_hz = 300.0;
  c = published(c);
  FilterConfig off = c;
  off.collision.enabled = false;
  PoseFilter on_filter(k, BodyModel::from_height(1.70), c);
  PoseFilter off_filter(k, BodyModel::from_height(1.70), off);
  const auto with = run(on_filter, frames);
  const auto without = run(off_filter, frames);
  ASSERT_EQ(with.size(), without.size());
  const SelfCollision& model = on_filter.collision();
  double worst_without = 0.0;
  bool interpolated_moved = false;
  for (std::size_t i = 0; i < with.size(); ++i) {
    EXPECT_LE(model.max_penetration_m(with[i].positions), 1e-3) << "t = " << with[i].t_s;
    const double depth = model.max_penetration_m(without[i].positions);
    // Without the stage the keyframes are clean: only the interpolated poses penetrate.
    if (!(without[i].flags[wl] & flag_interpolated)) EXPECT_EQ(depth, 0.0) << "t = " << with[i].t_s;
    worst_without = std::max(worst_without, depth);
    interpolated_moved = interpolated_moved || ((with[i].flags[wl] & flag_interpolated) &&
                                                (with[i].flags[wl] & flag_collision));
  }
  EXPECT_GT(worst_without, 5e-3);
  EXPECT_TRUE(interpolated_moved);
}

// The IK's hook: when the extra check rejects every swivel angle at the target and there is no
// previous pose to fall back to, the limb takes the valid stretched pose nearest the target.
namespace {

// A right arm whose target is low, in front and to the right of the shoulder.
LimbProblem low_right_arm() {
  LimbProblem p;
  p.root = Vec3(0.18, 0.45, 2.5);
  p.target = Vec3(0.3, 0.0, 2.4);
  p.proximal_length_m = 0.3;
  p.distal_length_m = 0.25;
  p.axes.out = Vec3::UnitX();
  p.axes.up = Vec3::UnitY();
  p.axes.fwd = -Vec3::UnitZ();
  return p;
}

}  // namespace

TEST(SelfCollision, TheIkLastResortIsTheNearestPoseThePredicateAccepts) {
  LimbProblem p = low_right_arm();
  int calls = 0;
  // Only a hand at least 45 cm above the shoulder is accepted.
  const ChainPredicate high = [&](const Vec3& root, const Vec3&, const Vec3& end) {
    ++calls;
    return end.y() > root.y() + 0.45;
  };
  const LimbSolution s = solve_limb(p, default_arm_limits(), high);
  EXPECT_GT(calls, 0);
  EXPECT_TRUE(s.limited);
  EXPECT_TRUE(high(p.root, s.middle, s.end));
  EXPECT_TRUE(within_limits(default_arm_limits(), s.angles));
  // Raised 150 degrees sideways (out) is nearer this target than 150 degrees forward, across or
  // backward, and 180 degrees is farther than both.
  const double elevation_rad = 5.0 * 3.14159265358979323846 / 6.0;
  const double c = std::cos(elevation_rad), sn = std::sin(elevation_rad);
  const Vec3 expected = p.root + 0.55 * (-c * Vec3::UnitY() + sn * Vec3::UnitX());
  EXPECT_TRUE(s.end.isApprox(expected, 1e-9)) << s.end.transpose();
}

TEST(SelfCollision, AnEndThatCollidesCollidesForEveryMiddleJoint) {
  const SkeletonProfile& k = profile("kinect_v2");
  const BodyModel model = BodyModel::from_height(1.70);
  const SelfCollision c(k, model, CollisionConfig{});
  const PositionsMatrix p = standing(k);
  const CollisionScene scene = c.scene(p);
  const double forearm = model.bone_lengths_m[1];  // the left arm's distal bone
  const Vec3 head = p.row(k.head).transpose();
  const Vec3 shoulder = p.row(k.limbs[0].root).transpose();
  // A wrist just inside the reach of the head (its hand's or its forearm's): every elbow at the
  // forearm's length from it makes the arm collide.
  const double reach =
      c.radius_m(Segment::head) + std::max(c.radius_m(Segment::hand_left), c.radius_m(Segment::forearm_left));
  const Vec3 inside = head - Vec3(reach - 0.005, 0, 0);
  ASSERT_TRUE(scene.end_collides(Limb::arm_left, inside, forearm));
  for (int i = 0; i < 24; ++i) {
    const double a = i * 3.14159265358979323846 / 12.0;
    const Vec3 elbow = inside + forearm * Vec3(std::cos(a), 0.6 * std::sin(a), 0.8 * std::sin(a));
    EXPECT_TRUE(scene.limb_collides(Limb::arm_left, shoulder, elbow, inside)) << i;
  }
  // Just outside it, or hanging by the side, it cannot tell.
  const Vec3 outside = head - Vec3(reach + 0.005, 0, 0);
  EXPECT_FALSE(scene.end_collides(Limb::arm_left, outside, forearm));
  EXPECT_FALSE(scene.end_collides(Limb::arm_left, p.row(k.limbs[0].end).transpose(), forearm));
}

TEST(SelfCollision, EachChainIsAnsweredOnItsOwn) {
  // limb_collides tries the pair that met last first: a free chain after a colliding one is
  // still answered by its own shapes.
  const SkeletonProfile& k = profile("kinect_v2");
  const SelfCollision c(k, BodyModel::from_height(1.70), CollisionConfig{});
  const PositionsMatrix p = standing(k);
  const CollisionScene scene = c.scene(p);
  const Vec3 shoulder = p.row(k.limbs[0].root).transpose();
  const Vec3 elbow = p.row(k.limbs[0].middle).transpose();
  const Vec3 wrist = p.row(k.limbs[0].end).transpose();
  const Vec3 head = p.row(k.head).transpose();
  EXPECT_FALSE(scene.limb_collides(Limb::arm_left, shoulder, elbow, wrist));
  EXPECT_TRUE(scene.limb_collides(Limb::arm_left, shoulder, head + Vec3(0.0, -0.25, 0.0), head));
  EXPECT_FALSE(scene.limb_collides(Limb::arm_left, shoulder, elbow, wrist));
  EXPECT_TRUE(scene.limb_collides(Limb::arm_left, shoulder, head + Vec3(0.0, -0.25, 0.0), head));
}

TEST(SelfCollision, TheIkSkipsTheSearchesAtBlockedEndsWithTheSameAnswer) {
  LimbProblem p = low_right_arm();
  p.previous_end_from_root = Vec3(0.0, -0.5, -0.1);
  // A check that reads the end alone, and a promise that names exactly the ends it rejects.
  int calls = 0;
  const ChainPredicate high = [&](const Vec3& root, const Vec3&, const Vec3& end) {
    ++calls;
    return end.y() > root.y() - 0.2;
  };
  const EndPredicate low = [&](const Vec3& end) { return !(end.y() > p.root.y() - 0.2); };
  const LimbSolution searched = solve_limb(p, default_arm_limits(), high);
  const int searched_calls = calls;
  calls = 0;
  const LimbSolution skipped = solve_limb(p, default_arm_limits(), high, low);
  EXPECT_LT(calls, searched_calls);
  EXPECT_EQ(skipped.middle, searched.middle);
  EXPECT_EQ(skipped.end, searched.end);
  EXPECT_EQ(skipped.limited, searched.limited);
  EXPECT_TRUE(high(p.root, skipped.middle, skipped.end));
}
