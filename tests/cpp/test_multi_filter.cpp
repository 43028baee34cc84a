// MultiFilter and BodyRoster: two real people in one stream give, per id, exactly what a
// PoseFilter of their own gives on their own frames; ids retire, restart, and are checked.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "kinfilter/keraal.hpp"
#include "kinfilter/multi_filter.hpp"

using namespace kinfilter;

namespace {

constexpr double kPeriod_s = 1.0 / 30.0;

std::vector<PositionsMatrix> recording(const char* exercise, double shift_x_m) {
  auto frames = read_keraal_kinect(std::string(KINFILTER_TEST_RECORDINGS "/keraal/G3-Kinect-") +
                                   exercise + "-P1T1-Unknown-C-0.txt");
  for (auto& f : frames) f.col(0).array() += shift_x_m;
  return frames;
}

BodyFrame body(BodyId id, const PositionsMatrix& positions) {
  return {id, positions, Eigen::VectorXd::Ones(positions.rows())};
}

// Each pose of a body's own PoseFilter fed `frames[k]` at `times[k]`, and then flushed.
std::vector<Pose> alone(const std::vector<PositionsMatrix>& frames, const std::vector<double>& times,
                        bool flushed = true) {
  PoseFilter f(profile("kinect_v2"), BodyModel::from_height(1.75), FilterConfig{});
  std::vector<Pose> out;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    for (Pose& p : f.update(frames[k], Eigen::VectorXd::Ones(frames[k].rows()), times[k])) {
      out.push_back(std::move(p));
    }
  }
  if (flushed) {
    for (Pose& p : f.flush()) out.push_back(std::move(p));
  }
  return out;
}

// Appends every body's poses of one update() or flush() to `to`.
void collect(std::map<BodyId, std::vector<Pose>>& to, std::map<BodyId, std::vector<Pose>> poses) {
  for (auto& [id, some] : poses) {
    for (Pose& p : some) to[id].push_back(std::move(p));
  }
}

// The poses of a Trajectory, for expect_same.
std::vector<Pose> poses_of(const Trajectory& t) {
  const long joints = t.flags.cols();
  std::vector<Pose> out;
  for (std::size_t k = 0; k < t.timestamps_s.size(); ++k) {
    Pose p;
    p.t_s = t.timestamps_s[k];
    p.positions = t.positions.middleRows(static_cast<long>(k) * joints, joints);
    for (std::size_t a = 0; a < p.joint_angles_rad.size(); ++a) {
      p.joint_angles_rad[a] = t.joint_angles_rad(static_cast<long>(k), static_cast<long>(a));
    }
    for (long j = 0; j < joints; ++j) p.flags.push_back(t.flags(static_cast<long>(k), j));
    out.push_back(std::move(p));
  }
  return out;
}

void expect_same(const std::vector<Pose>& got, const std::vector<Pose>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t k = 0; k < got.size(); ++k) {
    EXPECT_EQ(got[k].t_s, want[k].t_s);
    // Exact: the same arithmetic on the same inputs.
    EXPECT_EQ(got[k].positions, want[k].positions) << "pose " << k;
    EXPECT_EQ(got[k].joint_angles_rad, want[k].joint_angles_rad) << "pose " << k;
    EXPECT_EQ(got[k].flags, want[k].flags) << "pose " << k;
  }
}

MultiFilter multi(const MultiFilterConfig& config = {}) {
  return MultiFilter(profile("kinect_v2"), BodyModel::from_height(1.75), FilterConfig{}, config);
}

}  // namespace

TEST(MultiFilter, TwoPeopleSwappingSlotsOneLeavingForThreeSecondsGiveTheirOwnFiltersPoses) {
  const auto a = recording("CTK", 0.0);
  const auto b = recording("RTK", 1.5);  // the second person 1.5 m to the side
  const std::size_t frames = std::min(a.size(), b.size());
  const BodyId id_a = 7, id_b = 3;
  // b steps out of view for 3 s (90 frames) from frame 40 and comes back where it was.
  const auto b_present = [](std::size_t k) { return k < 40 || k >= 130; };
  MultiFilterConfig config;
  ASSERT_GT(config.retire_after_s, 3.0) << "the default keeps a body gone for 3 s";
  MultiFilter f = multi(config);
  std::map<BodyId, std::vector<Pose>> got;
  std::vector<std::vector<BodyFrame>> stream;
  std::vector<PositionsMatrix> own_b;
  std::vector<double> times, times_b;
  std::size_t most_live = 0;
  for (std::size_t k = 0; k < frames; ++k) {
    const double t = k * kPeriod_s;
    times.push_back(t);
    std::vector<BodyFrame> bodies{body(id_a, a[k])};
    if (b_present(k)) {
      own_b.push_back(b[k]);
      times_b.push_back(t);
      // The tracker's slots swap every 10 frames.
      if ((k / 10) % 2) bodies.insert(bodies.begin(), body(id_b, b[k]));
      else bodies.push_back(body(id_b, b[k]));
    }
    collect(got, f.update(bodies, t));
    stream.push_back(std::move(bodies));
    most_live = std::max(most_live, f.size());
  }
  EXPECT_EQ(most_live, 2u);
  collect(got, f.flush());  // the stream ends: the poses the delay held back come out
  EXPECT_EQ(f.size(), 0u);
  const auto want_a = alone(std::vector<PositionsMatrix>(a.begin(), a.begin() + frames), times);
  const auto want_b = alone(own_b, times_b);
  expect_same(got[id_a], want_a);
  expect_same(got[id_b], want_b);
  // The whole stream at once: the same poses by id.
  const std::map<BodyId, Trajectory> batch = multi(config).filter_sequence(stream, times);
  ASSERT_EQ(batch.size(), 2u);
  expect_same(poses_of(batch.at(id_a)), want_a);
  expect_same(poses_of(batch.at(id_b)), want_b);
}

TEST(MultiFilter, ARetiredBodyGivesUpItsHeldBackPosesIsGoneAndStartsAfreshWhenItReturns) {
  const auto a = recording("CTK", 0.0);
  MultiFilterConfig config;
  config.retire_after_s = 1.0;
  MultiFilter f = multi(config);
  std::map<BodyId, std::vector<Pose>> got;
  std::vector<std::vector<BodyFrame>> stream;
  std::vector<double> times;
  const auto frame = [&](std::size_t k, std::vector<BodyFrame> bodies) {
    collect(got, f.update(bodies, k * kPeriod_s));
    stream.push_back(std::move(bodies));
    times.push_back(k * kPeriod_s);
  };
  for (std::size_t k = 0; k < 40; ++k) frame(k, {body(1, a[k])});
  EXPECT_EQ(f.size(), 1u);
  const std::vector<PositionsMatrix> first(a.begin(), a.begin() + 40);
  const std::vector<double> first_times(times.begin(), times.end());
  // Others are seen while body 1 is away: after 1 s it is retired, and the last poses its
  // filter held back come out then.
  for (std::size_t k = 40; k < 80; ++k) frame(k, {body(2, a[k])});
  EXPECT_EQ(f.ids(), std::vector<BodyId>{2});
  EXPECT_THROW(f.filter(1), std::out_of_range);
  expect_same(got[1], alone(first, first_times));
  got[1].clear();
  std::vector<PositionsMatrix> back;
  std::vector<double> back_times;
  for (std::size_t k = 80; k < 120; ++k) {
    frame(k, {body(1, a[k])});
    back.push_back(a[k]);
    back_times.push_back(k * kPeriod_s);
  }
  EXPECT_EQ(f.ids(), std::vector<BodyId>{1});
  expect_same(got[1], alone(back, back_times, false));
  // In one pass: body 1's two spans one after the other, each through a fresh filter.
  std::vector<Pose> want = alone(first, first_times);
  for (Pose& p : alone(back, back_times)) want.push_back(std::move(p));
  expect_same(poses_of(multi(config).filter_sequence(stream, times).at(1)), want);
}

TEST(BodyRoster, SplitsARecordingIntoTheSpansItsStreamSees) {
  const auto a = recording("CTK", 0.0);
  const auto far = recording("CTK", 1.0);
  MultiFilterConfig config;
  config.retire_after_s = 0.2;  // 6 frames
  const BodyRoster roster(profile("kinect_v2"), config, 0.5);
  // Frames 0-3: ids 4 and 9; 4-11: id 9 alone (4 retires at frame 6); 12-13: 4 back, then in
  // frame 14 id 9 back (after frames 12-13 away) 1 m from where it left: restarted.
  std::vector<std::vector<BodyFrame>> frames;
  std::vector<double> times;
  for (std::size_t k = 0; k < 15; ++k) {
    std::vector<BodyFrame> bodies;
    if (k < 4 || k >= 12) bodies.push_back(body(4, a[k]));
    if (k < 12) bodies.push_back(body(9, a[k]));
    if (k == 14) bodies.push_back(body(9, far[k]));
    frames.push_back(bodies);
    times.push_back(k * kPeriod_s);
  }
  const std::vector<BodySpan> spans = roster.spans(frames, times);
  ASSERT_EQ(spans.size(), 4u);
  const std::vector<std::size_t> first_twelve{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11};
  EXPECT_EQ(spans[0].id, 4u);
  EXPECT_EQ(spans[0].frames, (std::vector<std::size_t>{0, 1, 2, 3}));
  EXPECT_EQ(spans[0].slots, (std::vector<std::size_t>{0, 0, 0, 0}));
  EXPECT_EQ(spans[1].id, 9u);
  EXPECT_EQ(spans[1].frames, first_twelve);
  EXPECT_EQ(spans[1].slots, (std::vector<std::size_t>{1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(spans[2].id, 4u);
  EXPECT_EQ(spans[2].frames, (std::vector<std::size_t>{12, 13, 14}));
  EXPECT_EQ(spans[3].id, 9u);
  EXPECT_EQ(spans[3].frames, (std::vector<std::size_t>{14}));
  EXPECT_EQ(spans[3].slots, (std::vector<std::size_t>{1}));
  EXPECT_EQ(roster.size(), 0u);  // the roster itself saw nothing

  const auto message = [&](std::vector<std::vector<BodyFrame>> bad_frames, std::vector<double> bad_times) {
    try {
      roster.spans(bad_frames, bad_times);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  auto twice = frames;
  twice[3].push_back(body(4, a[3]));
  EXPECT_EQ(message(twice, times), "frames[3]: bodies[2]: body id 4 appears twice in one frame");
  auto back_in_time = times;
  back_in_time[5] = back_in_time[4];
  EXPECT_NE(message(frames, back_in_time).find("timestamps[5] = "), std::string::npos);
  EXPECT_NE(message(frames, {0.0}).find("timestamps: expected shape (15,), one per frame, got (1,)"),
            std::string::npos);
}

TEST(MultiFilter, AnIdBackFarFromWhereItLeftStartsOverAndOneBackNearbyDoesNot) {
  const auto a = recording("CTK", 0.0);
  const auto far = recording("CTK", 1.0);  // 1 m away: another person under the same id
  std::vector<PositionsMatrix> before(a.begin(), a.begin() + 40);
  std::vector<double> before_times;
  for (std::size_t k = 0; k < 40; ++k) before_times.push_back(k * kPeriod_s);
  for (const bool moved : {true, false}) {
    MultiFilter f = multi();
    std::map<BodyId, std::vector<Pose>> got;
    for (std::size_t k = 0; k < 40; ++k) collect(got, f.update({body(5, a[k])}, k * kPeriod_s));
    collect(got, f.update({}, 40 * kPeriod_s));  // one frame without it
    std::vector<PositionsMatrix> after;
    std::vector<double> after_times;
    for (std::size_t k = 41; k < 80; ++k) {
      const PositionsMatrix& p = moved ? far[k] : a[k];
      collect(got, f.update({body(5, p)}, k * kPeriod_s));
      after.push_back(p);
      after_times.push_back(k * kPeriod_s);
    }
    collect(got, f.flush());
    std::vector<Pose> want;
    if (moved) {
      // Two filters one after the other: the old one gives up its held-back poses at the restart.
      want = alone(before, before_times);
      for (Pose& p : alone(after, after_times)) want.push_back(std::move(p));
    } else {
      // Kept: one filter over both stretches.
      std::vector<PositionsMatrix> all = before;
      all.insert(all.end(), after.begin(), after.end());
      std::vector<double> all_times = before_times;
      all_times.insert(all_times.end(), after_times.begin(), after_times.end());
      want = alone(all, all_times);
    }
    expect_same(got[5], want);
  }
}

TEST(MultiFilter, IdsThatComeAndGoLeaveOnlyTheLiveFilters) {
  const auto a = recording("CTK", 0.0);
  MultiFilterConfig config;
  config.retire_after_s = 0.5;
  MultiFilter f = multi(config);
  std::size_t most_live = 0;
  // 10^5 frames; each id is seen for 20 frames, then never again; two people at a time.
  for (long k = 0; k < 100000; ++k) {
    const BodyId first = static_cast<BodyId>(k / 20), second = 1000000 + static_cast<BodyId>((k + 10) / 20);
    f.update({body(first, a[k % a.size()]), body(second, a[(k + 50) % a.size()])}, k * kPeriod_s);
    most_live = std::max(most_live, f.size());
  }
  // Live: the two seen now and those unseen for under 0.5 s (15 frames), at most one per slot.
  EXPECT_LE(most_live, 4u);
  EXPECT_EQ(f.size(), f.ids().size());
}

TEST(MultiFilter, ARejectedFrameChangesNothing) {
  const auto a = recording("CTK", 0.0);
  MultiFilter f = multi();
  f.update({body(1, a[0])}, 0.0);
  PositionsMatrix short_frame = a[1].topRows(24);
  Eigen::VectorXd bad_confidence = Eigen::VectorXd::Ones(25);
  bad_confidence[3] = 1.5;
  const std::vector<std::pair<std::vector<BodyFrame>, std::string>> cases{
      {{body(2, a[1]), body(2, a[1])}, "bodies[1]: body id 2 appears twice"},
      {{body(2, a[1]), body(1, short_frame)}, "bodies[1].positions: expected shape (25, 3)"},
      {{body(2, a[1]), BodyFrame{1, a[1], bad_confidence}}, "bodies[1].confidence[3] (Head) = 1.5"},
      // Millimetres: body 2's fresh filter would refuse its first frame, after body 1's took it.
      {{body(1, a[1]), body(2, a[1] * 1000.0)}, "bodies[1].positions: the first frame's limb bones"},
  };
  for (const auto& [bodies, message] : cases) {
    try {
      f.update(bodies, kPeriod_s);
      ADD_FAILURE() << "accepted: " << message;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
    EXPECT_EQ(f.ids(), std::vector<BodyId>{1});
  }
  EXPECT_THROW(f.update({body(1, a[1])}, 0.0), std::invalid_argument);  // time not after
  // The filter of body 1 saw only frame 0: the next frame is its second.
  EXPECT_TRUE(f.update({body(1, a[1])}, kPeriod_s).empty());
}

// The roster refuses a body, and a frame's time, in the words of the body's own filter.
TEST(BodyRoster, RefusesABodyInTheWordsOfItsOwnFilter) {
  const SkeletonProfile& k = profile("kinect_v2");
  const auto a = recording("CTK", 0.0);
  const auto refusal = [](const auto& call) {
    try {
      call();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  Eigen::VectorXd bad_confidence = Eigen::VectorXd::Ones(25);
  bad_confidence[3] = 1.5;
  const std::vector<std::pair<PositionsMatrix, Eigen::VectorXd>> bodies{
      {a[0].topRows(24), Eigen::VectorXd::Ones(25)},
      {a[0], Eigen::VectorXd::Ones(24)},
      {a[0], bad_confidence},
  };
  for (const auto& [positions, confidence] : bodies) {
    BodyRoster roster(k, MultiFilterConfig{}, 0.5);
    const PoseFilter filter(k, BodyModel::from_height(1.75), FilterConfig{});
    const std::string own = refusal([&] { filter.check_frame(positions, confidence, 0.0); });
    EXPECT_NE(own, "accepted");
    EXPECT_EQ(refusal([&] { roster.observe({BodyFrame{1, positions, confidence}}, 0.0); }),
              "bodies[0]." + own);
  }
  for (const double t_s : {std::nan(""), 0.5}) {
    BodyRoster roster(k, MultiFilterConfig{}, 0.5);
    PoseFilter filter(k, BodyModel::from_height(1.75), FilterConfig{});
    roster.observe({body(1, a[0])}, 1.0);
    filter.update(a[0], Eigen::VectorXd::Ones(25), 1.0);
    const std::string own = refusal([&] { filter.check_frame(a[1], Eigen::VectorXd::Ones(25), t_s); });
    EXPECT_NE(own, "accepted");
    EXPECT_EQ(refusal([&] { roster.observe({body(1, a[1])}, t_s); }), own);
  }
}

TEST(MultiFilterConfig, RejectsOutOfRangeFieldsNamingThem) {
  MultiFilterConfig c;
  c.retire_after_s = 0.0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = {};
  c.restart_distance_m = -1.0;
  try {
    c.validate();
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("restart_distance_m = -1"), std::string::npos);
  }
  c = {};
  c.takeover_bone_tolerance_m = 0.0;
  try {
    c.validate();
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "multi_config.takeover_bone_tolerance_m = 0, expected metres in (0, 1]");
  }
  FilterConfig rate;
  rate.output_rate_hz = 60.0;
  EXPECT_THROW(MultiFilter(profile("kinect_v2"), BodyModel::from_height(1.75), rate),
               std::invalid_argument);
}

namespace {

// The KERAAL performer's lengths as a C++ embedder would fix them: each bone's median over the
// CTK trial's frames (the tracker's per-frame length noise is 8-36 mm SD a bone there).
BodyModel keraal_model(const std::vector<PositionsMatrix>& frames) {
  const auto& kinect = profile("kinect_v2");
  BoneLengths lengths{};
  for (int bone = 0; bone < kBoneCount; ++bone) {
    std::vector<double> samples;
    for (const auto& f : frames) {
      const double l = observed_bone_lengths(kinect, f, Eigen::VectorXd::Ones(f.rows()), 0.5)(0, bone);
      if (!std::isnan(l)) samples.push_back(l);
    }
    std::nth_element(samples.begin(), samples.begin() + samples.size() / 2, samples.end());
    lengths[bone] = samples[samples.size() / 2];
  }
  return BodyModel::from_lengths(lengths);
}

// `frames` scaled by `scale` about their first frame's pelvis, placed with it at `at`.
std::vector<PositionsMatrix> resized(std::vector<PositionsMatrix> frames, double scale, const Vec3& at) {
  const int pelvis = profile("kinect_v2").pelvis;
  const Eigen::RowVector3d origin = frames.front().row(pelvis);
  for (auto& f : frames) f = ((f.rowwise() - origin) * scale).rowwise() + at.transpose();
  return frames;
}

}  // namespace

// The C++ MultiFilter's bones are its model's: two people lost for 5 frames who come back under
// new ids, in the other order, keep their filters and first ids; a person 20 % smaller entering
// where one of them was heading starts one of its own.
TEST(MultiFilter, ANewIdTakesOverALostBodyThatMatchesItsPlaceAndBonesAndNoOther) {
  const auto a = recording("CTK", 0.0);
  const auto b = recording("RTK", 1.5);
  const BodyModel model = keraal_model(a);
  const int pelvis = profile("kinect_v2").pelvis;
  struct Case {
    const char* name;
    double scale;  // of the person under the new ids
    bool taken_over;
  };
  for (const Case& c : {Case{"the same people", 1.0, true}, Case{"20 % smaller people", 0.8, false}}) {
    SCOPED_TRACE(c.name);
    const auto later_a = resized({a.begin() + 65, a.begin() + 120}, c.scale, a[64].row(pelvis).transpose());
    const auto later_b = resized({b.begin() + 65, b.begin() + 120}, c.scale, b[64].row(pelvis).transpose());
    MultiFilter f(profile("kinect_v2"), model, FilterConfig{}, MultiFilterConfig{});
    std::map<BodyId, std::vector<Pose>> got;
    std::vector<std::vector<BodyFrame>> stream;
    std::vector<PositionsMatrix> own_a, own_a_later;
    std::vector<double> times, times_later;
    for (std::size_t k = 0; k < 120; ++k) {
      const double t = k * kPeriod_s;
      std::vector<BodyFrame> bodies;
      if (k < 60) {
        bodies = {body(1, a[k]), body(2, b[k])};
        own_a.push_back(a[k]);
        times.push_back(t);
      } else if (k >= 65) {  // 11 is the second person now, 12 the first
        bodies = {body(11, later_b[k - 65]), body(12, later_a[k - 65])};
        (c.taken_over ? own_a : own_a_later).push_back(later_a[k - 65]);
        (c.taken_over ? times : times_later).push_back(t);
      }
      collect(got, f.update(bodies, t));
      stream.push_back(std::move(bodies));
    }
    EXPECT_EQ(f.ids(), (c.taken_over ? std::vector<BodyId>{1, 2} : std::vector<BodyId>{1, 2, 11, 12}));
    collect(got, f.flush());
    EXPECT_EQ(got.size(), c.taken_over ? 2u : 4u);
    const auto alone_with_model = [&](const std::vector<PositionsMatrix>& frames, const std::vector<double>& t) {
      PoseFilter own(profile("kinect_v2"), model, FilterConfig{});
      std::vector<Pose> out;
      for (std::size_t k = 0; k < frames.size(); ++k) {
        for (Pose& p : own.update(frames[k], Eigen::VectorXd::Ones(frames[k].rows()), t[k])) out.push_back(p);
      }
      for (Pose& p : own.flush()) out.push_back(p);
      return out;
    };
    expect_same(got[1], alone_with_model(own_a, times));
    if (!c.taken_over) expect_same(got[12], alone_with_model(own_a_later, times_later));
    // The whole recording at once: the same performers and poses.
    std::vector<double> all_times;
    for (std::size_t k = 0; k < stream.size(); ++k) all_times.push_back(k * kPeriod_s);
    const auto batch = f.filter_sequence(stream, all_times);
    ASSERT_EQ(batch.size(), got.size());
    for (const auto& [id, poses] : got) expect_same(poses_of(batch.at(id)), poses);
  }
}

// The roster on its own: a new id takes a lost performer only when it is the best match of
// both, and a lost performer with no lengths set is not taken over.
TEST(BodyRoster, ANewIdTakesTheLostPerformerOnlyWithLengthsSetAndAsTheBestMatch) {
  const auto a = recording("CTK", 0.0);
  const BodyModel model = keraal_model(a);
  BodyRoster roster(profile("kinect_v2"), MultiFilterConfig{}, 0.5);
  roster.observe({body(1, a[0])}, 0.0);
  roster.observe({}, kPeriod_s);
  // No lengths set: not taken over.
  BodyRoster::Changes changes = roster.observe({body(2, a[2])}, 2 * kPeriod_s);
  EXPECT_EQ(changes.performers, std::vector<BodyId>{2});
  EXPECT_TRUE(changes.taken_over.empty());
  roster.set_bone_lengths(1, model.bone_lengths_m);
  roster.observe({body(2, a[3])}, 3 * kPeriod_s);
  roster.observe({}, 4 * kPeriod_s);
  // Two new ids, both the same person 2 cm apart: the nearer takes over performer 1 (2 was
  // seen without its lengths and stays lost), the other starts afresh.
  PositionsMatrix near = a[5], farther = a[5];
  farther.col(0).array() += 0.02;
  changes = roster.observe({body(4, farther), body(3, near)}, 5 * kPeriod_s);
  EXPECT_EQ(changes.performers, (std::vector<BodyId>{4, 1}));
  ASSERT_EQ(changes.taken_over.size(), 1u);
  EXPECT_EQ(changes.taken_over[0], (std::pair<BodyId, BodyId>{3, 1}));
  EXPECT_EQ(roster.tracker_id(1), 3u);
  EXPECT_THROW(roster.set_bone_lengths(9, model.bone_lengths_m), std::out_of_range);
  BoneLengths bad = model.bone_lengths_m;
  bad[2] = std::nan("");
  EXPECT_THROW(roster.set_bone_lengths(1, bad), std::invalid_argument);
}
