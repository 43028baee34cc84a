// Capture from C++ through the real OpenNI2 with the project's test driver (tests/drivers):
// each test runs in its own process (CTest), as OpenNI2 is chosen once per process.
// The driver's frame n, pixel (x, y): depth 500 + x + 40 y + 7 n mm, timestamp n * 33333 us.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "kinfilter/capture.hpp"
#include "kinfilter/keraal.hpp"

using namespace kinfilter::capture;

namespace {

const std::string kCamera = "kinfilter-test://camera";

void use_test_driver() { load_openni2(KINFILTER_TEST_OPENNI2); }

std::uint16_t expected_depth(int x, int y, std::int64_t n) {
  return static_cast<std::uint16_t>(500 + x + 40 * y + 7 * n);
}

}  // namespace

TEST(CaptureOptions, RejectsOutOfRangeFieldsNamingThem) {
  CaptureOptions o;
  o.queue_capacity = 0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = CaptureOptions{};
  o.playback_speed = 0.0;  // OpenNI2's "as fast as possible" overruns its one-frame buffer
  try {
    o.validate();
    FAIL() << "playback_speed 0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("playback_speed"), std::string::npos);
  }
}

TEST(KeraalFileSkeletonSource, PairsRowsWithDepthFramesByIndexAcrossSkippedFrames) {
  const std::string path = KINFILTER_TEST_RECORDINGS "/keraal/G3-Kinect-CTK-P1T1-Unknown-C-0.txt";
  const auto rows = kinfilter::read_keraal_kinect(path);
  KeraalFileSkeletonSource source(path);
  ASSERT_EQ(source.frame_count(), static_cast<int>(rows.size()));
  // A live device numbering from 41; it skipped frames 43 and 44.
  const std::int64_t first = 41;
  for (const std::int64_t index : {41, 42, 45, 46}) {
    Frame frame;
    frame.index = index;
    const auto skeletons = source.skeletons_for(frame, 0.0);
    ASSERT_EQ(skeletons.size(), 1u) << index;
    EXPECT_EQ(skeletons[0].positions_m, rows[index - first]) << index;
    EXPECT_EQ(skeletons[0].confidence.sum(), 25.0);
  }
  Frame last;
  last.index = first + source.frame_count() - 1;
  EXPECT_EQ(source.skeletons_for(last, 0.0).size(), 1u);
  Frame past = last;
  past.index += 1;
  EXPECT_TRUE(source.skeletons_for(past, 0.0).empty());
}

TEST(Capture, LiveFramesFromTheTestDriverHaveTheirKnownValues) {
  use_test_driver();
  CaptureOptions options;
  options.color = false;
  Capture capture(kCamera, options);
  ASSERT_EQ(capture.streams().size(), 1u);
  EXPECT_EQ(capture.streams()[0].mode.pixel_format, "depth_1_mm");
  capture.start();
  double last_t_s = -1.0;
  for (int k = 0; k < 5; ++k) {
    const auto frame = capture.read(5.0);
    ASSERT_TRUE(frame.has_value());
    ASSERT_EQ(frame->depth.width_px, 32);
    ASSERT_EQ(frame->depth.height_px, 24);
    EXPECT_EQ(frame->depth.depth[0], expected_depth(0, 0, frame->index));
    EXPECT_EQ(frame->depth.depth[23 * 32 + 31], expected_depth(31, 23, frame->index));
    // The driver stamps whole microseconds; the conversion to seconds is exact to 1e-12 s.
    EXPECT_NEAR(frame->t_s, frame->index * 33333e-6, 1e-12);
    EXPECT_GT(frame->t_s, last_t_s);
    last_t_s = frame->t_s;
  }
  capture.stop();
  EXPECT_EQ(capture.stats().dropped, 0u);
}

TEST(Capture, RecordsAndPlaysBackExactlyTheFrames) {
  use_test_driver();
  const std::string path = ::testing::TempDir() + "kinfilter_cpp_take.oni";
  // At least the frames asked for: a loaded machine may let the device deliver a frame or two
  // more before the streams stop (record's contract), and every one of them plays back.
  const int held = record(kCamera, path, 7, 5.0);
  EXPECT_GE(held, 7);
  EXPECT_LE(held, 9);
  const RecordingInfo info = recording_info(path);
  EXPECT_EQ(info.frame_count, held);
  EXPECT_NEAR(info.nominal_duration_s, held / 30.0, 1e-12);
  Capture playback(path);
  playback.start();
  for (std::int64_t n = 1; n <= held; ++n) {
    const auto frame = playback.read(5.0);
    ASSERT_TRUE(frame.has_value());
    EXPECT_EQ(frame->index, n);
    EXPECT_EQ(frame->depth.depth[5 * 32 + 3], expected_depth(3, 5, n));
  }
  EXPECT_FALSE(playback.read(5.0).has_value());
  std::remove(path.c_str());
}

// OpenNI2 shares one player per file among the sessions that have it open; once a session is
// destroyed (its device closed), the file opens again from its first frame, even after it was
// played to its end.
TEST(Capture, EveryOpenOfARecordingAfterTheLastSessionPlaysFromItsFirstFrame) {
  use_test_driver();
  const std::string path = ::testing::TempDir() + "kinfilter_cpp_reopened.oni";
  const int held = record(kCamera, path, 5, 5.0);
  ASSERT_GE(held, 5);
  for (int open = 0; open < 3; ++open) {
    Capture partly(path);
    partly.start();
    for (std::int64_t n = 1; n <= 2; ++n) {
      const auto frame = partly.read(5.0);
      ASSERT_TRUE(frame.has_value());
      EXPECT_EQ(frame->index, n) << "open " << open;
    }
  }
  for (int open = 0; open < 2; ++open) {
    Capture whole(path);
    whole.start();
    for (std::int64_t n = 1; n <= held; ++n) {
      const auto frame = whole.read(5.0);
      ASSERT_TRUE(frame.has_value()) << "open " << open << ", frame " << n;
      EXPECT_EQ(frame->index, n);
    }
    EXPECT_FALSE(whole.read(5.0).has_value());
  }
  std::remove(path.c_str());
}

TEST(Capture, SessionsOpenOnOneRecordingTogetherEachPlayItFromItsFirstFrame) {
  use_test_driver();
  const std::string path = ::testing::TempDir() + "kinfilter_cpp_together.oni";
  const int held = record(kCamera, path, 5, 5.0);
  ASSERT_GE(held, 5);
  // The first plays to its end and stays open while the others open: had they shared its
  // player, they would start after its last frame and get none.
  Capture first(path);
  first.start();
  for (std::int64_t n = 1; n <= held; ++n) ASSERT_EQ(first.read(5.0)->index, n);
  EXPECT_FALSE(first.read(5.0).has_value());
  Capture second(path);
  Capture third(path);
  second.start();
  third.start();
  for (std::int64_t n = 1; n <= 5; ++n) {
    ASSERT_EQ(second.read(5.0)->index, n);
    ASSERT_EQ(third.read(5.0)->index, n);
  }
  std::remove(path.c_str());
}

TEST(Capture, AFolderIsACaptureErrorSayingSo) {
  use_test_driver();
  const std::string folder = ::testing::TempDir();
  for (const auto& call : {+[](const std::string& p) { Capture c(p); },
                           +[](const std::string& p) { recording_info(p); }}) {
    try {
      call(folder);
      ADD_FAILURE() << "a folder accepted";
    } catch (const CaptureError& e) {
      EXPECT_EQ(std::string(e.what()), folder + " is a folder; expected a .oni recording or a device URI");
    }
  }
}

TEST(Capture, RegistersDepthToColourWhereTheDeviceCan) {
  use_test_driver();
  EXPECT_TRUE(Capture(kCamera).depth_registered_to_color());
  EXPECT_FALSE(Capture(kCamera + "?registration=0").depth_registered_to_color());  // the device cannot
  CaptureOptions depth_only;
  depth_only.color = false;
  EXPECT_FALSE(Capture(kCamera, depth_only).depth_registered_to_color());  // nothing to register to
}

TEST(Capture, MissingDeviceAndFileAreCaptureErrors) {
  use_test_driver();
  EXPECT_THROW(Capture("nosuch://device"), CaptureError);
  EXPECT_THROW(Capture("/nonexistent/take.oni"), CaptureError);
  EXPECT_THROW(NiteSkeletonSource("/nonexistent/libNiTE2.so"), CaptureError);
}

// The NiTE2 double (tests/drivers/test_nite.cpp): users 1 and 2, joint j of user 2 at
// (-80 j, 20 + 30 j, d + 500) mm where d is the tracked depth frame's pixel (0, 0) in mm.
TEST(NiteSkeletonSource, GivesBothUsersOfTheSessionsDeviceForTheSameFrameAndServesOneSession) {
  use_test_driver();
  auto source = std::make_shared<NiteSkeletonSource>(KINFILTER_TEST_NITE);
  CaptureOptions options;
  options.color = false;
  Capture capture(kCamera + "?base_mm=900", options);
  capture.set_skeleton_source(source);
  capture.start();
  Capture other(kCamera, options);
  other.set_skeleton_source(source);
  EXPECT_THROW(other.start(), CaptureError);
  int with_skeletons = 0;
  for (int k = 0; k < 8; ++k) {
    const auto frame = capture.read(5.0);
    ASSERT_TRUE(frame.has_value());
    const double d_mm = frame->depth.depth[0];
    ASSERT_EQ(d_mm, 900 + 7 * frame->index);
    if (frame->skeletons.empty()) continue;
    ++with_skeletons;
    ASSERT_EQ(frame->skeletons.size(), 2u);
    EXPECT_EQ(frame->skeletons[0].user_id, 1);
    EXPECT_EQ(frame->skeletons[1].user_id, 2);
    const Skeleton& two = frame->skeletons[1];
    for (int j = 0; j < 15; ++j) {
      // float millimetres from the double, scaled to metres in double precision: 1e-9 m.
      EXPECT_NEAR(two.positions_m(j, 0), -0.080 * j, 1e-9);
      EXPECT_NEAR(two.positions_m(j, 1), 0.020 + 0.030 * j, 1e-9);
      EXPECT_NEAR(two.positions_m(j, 2), (d_mm + 500.0) * 1e-3, 1e-9);
      EXPECT_EQ(two.confidence(j), j == 4 ? 0.0 : 1.0);
      EXPECT_NEAR(frame->skeletons[0].positions_m(j, 2), d_mm * 1e-3, 1e-9);
    }
  }
  EXPECT_GE(with_skeletons, 3);
  capture.stop();
  // Stopped, the session let the source go: another session may take it.
  other.stop();
  Capture third(kCamera, options);
  third.set_skeleton_source(source);
  EXPECT_NO_THROW(third.start());
}

TEST(Capture, DepthIntrinsicsFromTheStreamsFieldsOfViewAgreeWithOpenNI2sConverter) {
  use_test_driver();
  CaptureOptions options;
  options.color = false;
  Capture capture(kCamera, options);
  const kinfilter::DepthIntrinsics k = depth_intrinsics(capture.streams()[0]);
  EXPECT_EQ(k.width_px, 32);
  EXPECT_EQ(k.height_px, 24);
  for (const auto& [u, v] : {std::pair{0.0, 0.0}, std::pair{16.0, 12.0}, std::pair{31.0, 23.0}, std::pair{5.5, 20.25}}) {
    for (const double z_m : {0.6, 1.5, 4.0}) {
      const kinfilter::Vec3 openni2 = capture.depth_to_world_m(u, v, z_m);
      // OpenNI2 converts in float32 millimetres: 1e-6 m is a few ulp at 4 m.
      EXPECT_LT((k.depth_to_world(u, v, z_m) - openni2).norm(), 1e-6) << u << ", " << v << ", " << z_m;
      const kinfilter::Vec3 pixel = k.world_to_depth(openni2);
      const kinfilter::Vec3 openni2_pixel = capture.world_to_depth(openni2);
      EXPECT_NEAR(pixel.x(), openni2_pixel.x(), 1e-4);  // float32 pixels: 1e-4 px
      EXPECT_NEAR(pixel.y(), openni2_pixel.y(), 1e-4);
      EXPECT_NEAR(pixel.z(), openni2_pixel.z(), 1e-6);
    }
  }
  Capture color(kCamera);
  ASSERT_EQ(color.streams().size(), 2u);
  EXPECT_THROW(depth_intrinsics(color.streams()[1]), CaptureError);  // a colour stream: no depth rays
}

TEST(Capture, ALiveFramesDepthMovesAJointInFrontOfItAlongOpenNI2sRay) {
  use_test_driver();
  CaptureOptions options;
  options.color = false;
  Capture capture(kCamera, options);
  const kinfilter::DepthIntrinsics k = depth_intrinsics(capture.streams()[0]);
  capture.start();
  const auto frame = capture.read(5.0);
  ASSERT_TRUE(frame.has_value());
  const kinfilter::DepthImage depth{
      k, Eigen::Map<const kinfilter::DepthMatrix>(frame->depth.depth.data(), frame->depth.height_px,
                                                  frame->depth.width_px)};
  depth.validate();
  EXPECT_EQ(depth.depth_mm(12, 16), expected_depth(16, 12, frame->index));
  // The head of a NiTE skeleton 30 cm nearer than the driver's surface at pixel (16, 12).
  const kinfilter::SkeletonProfile& openni = kinfilter::profile("openni");
  const kinfilter::SelfCollision shapes(openni, kinfilter::BodyModel::from_height(1.7), kinfilter::CollisionConfig{});
  kinfilter::PositionsMatrix pose = kinfilter::PositionsMatrix::Zero(openni.joint_count(), 3);
  kinfilter::JointMask usable(openni.joint_count(), 0);
  usable[openni.head] = true;
  const double surface_m = expected_depth(16, 12, frame->index) * 1e-3;
  pose.row(openni.head) = capture.depth_to_world_m(16.0, 12.0, surface_m - 0.3).transpose();
  const kinfilter::JointMask moved = kinfilter::depth_check(openni, shapes, depth, pose, usable);
  EXPECT_TRUE(moved[openni.head]);
  const kinfilter::Vec3 head = pose.row(openni.head).transpose();
  const double radius_m = *kinfilter::depth_check_radius_m(openni, shapes, openni.head);
  const double patch_px = radius_m * std::max(k.fx_px, k.fy_px) / (surface_m - 0.3);
  EXPECT_NEAR(head.z(), *kinfilter::surface_depth_m(depth, 16.0, 12.0, patch_px) - radius_m, 1e-12);
  // Still on its pixel, as OpenNI2 converts it (float32: 1e-3 px).
  const kinfilter::Vec3 pixel = capture.world_to_depth(head);
  EXPECT_NEAR(pixel.x(), 16.0, 1e-3);
  EXPECT_NEAR(pixel.y(), 12.0, 1e-3);
  capture.stop();
}
