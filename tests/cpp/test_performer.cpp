// The performer file: a committed fixture read to known values, C++'s own writer read back, and
// each kind of bad file named by path and key.
#include <gtest/gtest.h>

#include <fstream>
#include <stdexcept>
#include <string>

#include "kinfilter/performer.hpp"

using kinfilter::FilterConfig;
using kinfilter::load_performer;
using kinfilter::Performer;

namespace {

const std::string kFixture = std::string(KINFILTER_TEST_FILES) + "/performer/performer.toml";

std::string fixture_text() {
  std::ifstream in(kFixture);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::string write(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

// The fixture with the first `from` replaced by `to`.
std::string edited(const std::string& from, const std::string& to) {
  std::string text = fixture_text();
  const auto at = text.find(from);
  if (at == std::string::npos) throw std::logic_error("not in the fixture: " + from);
  return text.replace(at, from.size(), to);
}

std::string message_of(const std::string& path) {
  try {
    load_performer(path);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no std::invalid_argument";
}

}  // namespace

TEST(Performer, FixtureReadsToItsValuesAndDefaultsElsewhere) {
  const Performer p = load_performer(kFixture);
  EXPECT_EQ(p.profile, "kinect_v2");
  EXPECT_EQ(p.height_m, 1.8);
  EXPECT_EQ(p.height_source, "floor");
  const std::array<double, kinfilter::kBoneCount> lengths{0.31, 0.25, 0.32, 0.26, 0.44, 0.43, 0.45, 0.42};
  EXPECT_EQ(p.model.bone_lengths_m, lengths);
  EXPECT_EQ(p.config.confidence_threshold, 0.4);
  EXPECT_EQ(p.config.placement, kinfilter::Placement::paper);
  EXPECT_EQ(p.config.fit_iterations, 7);
  EXPECT_EQ(p.config.fit_max_root_shift_m, 0.0);  // an integer stands for a float knob
  EXPECT_FALSE(p.config.collision.enabled);
  EXPECT_EQ(p.config.collision.clearance_m, 0.02);
  EXPECT_EQ(p.config.stand_in.mode, kinfilter::StandInMode::predict);
  const FilterConfig defaults;
  EXPECT_EQ(p.config.held_weight, defaults.held_weight);
  EXPECT_EQ(p.config.interpolation, defaults.interpolation);
  EXPECT_EQ(p.config.collision.radius_scale, defaults.collision.radius_scale);
  EXPECT_EQ(p.config.smoother.span_s, defaults.smoother.span_s);
}

TEST(Performer, SavedFileReadsBackTheSame) {
  Performer p = load_performer(kFixture);
  p.config.output_rate_hz = 60.0;
  p.config.interpolation = kinfilter::Interpolation::linear;
  p.config.trust.max_speed_m_s = 7.5;
  p.model.trunk_references.clavicles[0] = {{-0.17, -0.02, 0.01}, 30.0};
  p.model.trunk_references.clavicles[1] = {{0.16, -0.03, 0.02}, 29.5};
  p.model.trunk_references.girdle = {0.49, 30.0};
  const std::string path = ::testing::TempDir() + "saved_performer.toml";
  kinfilter::save_performer(path, p);
  const Performer back = load_performer(path);
  EXPECT_EQ(back.profile, p.profile);
  EXPECT_EQ(back.height_m, p.height_m);
  EXPECT_EQ(back.height_source, p.height_source);
  EXPECT_EQ(back.model.bone_lengths_m, p.model.bone_lengths_m);
  for (int arm = 0; arm < 2; ++arm) {
    EXPECT_EQ(back.model.trunk_references.clavicles[arm].offset_m, p.model.trunk_references.clavicles[arm].offset_m);
    EXPECT_EQ(back.model.trunk_references.clavicles[arm].weight, p.model.trunk_references.clavicles[arm].weight);
  }
  EXPECT_EQ(back.model.trunk_references.girdle.shoulders_from_pelvis_m, 0.49);
  EXPECT_EQ(back.model.trunk_references.girdle.weight, 30.0);
  EXPECT_EQ(back.config.output_rate_hz, 60.0);
  EXPECT_EQ(back.config.interpolation, kinfilter::Interpolation::linear);
  EXPECT_EQ(back.config.trust.max_speed_m_s, 7.5);
  EXPECT_EQ(back.config.placement, kinfilter::Placement::paper);
  EXPECT_EQ(back.config.stand_in.mode, kinfilter::StandInMode::predict);
}

TEST(Performer, UnwritablePathIsNamed) {
  const std::string path = ::testing::TempDir() + "no_such_folder/performer.toml";
  try {
    kinfilter::save_performer(path, load_performer(kFixture));
    ADD_FAILURE() << "no std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), path + ": cannot write the performer file");
  }
}

TEST(Performer, ItsFilterKeepsTheLearnedLengthsAndStartsEachStreamFromItsTrunkReferences) {
  Performer p = load_performer(kFixture);  // version 1: no trunk references, so unlearned
  EXPECT_EQ(p.model.trunk_references.girdle.weight, 0.0);
  p.model.trunk_references.girdle = {0.49, 30.0};
  kinfilter::PoseFilter filter(kinfilter::profile(p.profile), p.model, p.config);
  EXPECT_EQ(filter.model().bone_lengths_m, p.model.bone_lengths_m);
  EXPECT_EQ(filter.trunk_references().girdle.shoulders_from_pelvis_m, 0.49);
  filter.reset();
  EXPECT_EQ(filter.trunk_references().girdle.shoulders_from_pelvis_m, 0.49);
}

TEST(Performer, BadFilesNameTheFileAndTheKey) {
  struct Case {
    const char* name;
    std::string text;
    std::string expected;
  };
  const Case cases[] = {
      {"not_toml.toml", "version = = 1\n", ":1: not a performer file (not TOML"},
      {"missing_bone.toml", edited("shank_right = 0.42\n", ""), ": missing key bone_lengths_m.shank_right"},
      {"missing_profile.toml", edited("profile = \"kinect_v2\"\n", ""), ": missing key profile"},
      {"unknown_top.toml", edited("version = 1\n", "version = 1\nweight_kg = 80\n"), ":4: unknown key weight_kg"},
      {"unknown_knob.toml", edited("fit_iterations = 7", "fit_iteration = 7"),
       ":21: unknown key config.fit_iteration, expected one of "},
      {"unknown_nested.toml", edited("clearance_m = 0.02", "clearence_m = 0.02"),
       ":26: unknown key config.collision.clearence_m"},
      {"out_of_range.toml", edited("clearance_m = 0.02", "clearance_m = 5.0"),
       ":26: config.collision.clearance_m = 5, expected metres in [0, 0.1]"},
      {"wrong_type.toml", edited("fit_iterations = 7", "fit_iterations = 7.5"),
       ":21: config.fit_iterations: expected an integer"},
      {"bad_enum.toml", edited("\"paper\"", "\"glue\""), ":20: config.placement: expected one of \"paper\", \"fit\""},
      {"short_bone.toml", edited("forearm_left = 0.25", "forearm_left = 0.001"),
       ":10: bone_lengths_m.forearm_left: expected metres in [0.02, 1.5]"},
      {"bad_profile.toml", edited("kinect_v2", "kinect_v9"), ":4: profile: "},
      {"old_version.toml", edited("version = 1", "version = 0"), ":3: version = 0, expected 1"},
      {"profile_number.toml", edited("\"kinect_v2\"", "2"), ":4: profile: expected a profile name"},
      {"no_height.toml", edited("height_m = 1.8", "height_m = -1"), ":5: height_m: expected a height in metres > 0"},
      {"lengths_not_table.toml",
       "version = 1\nprofile = \"kinect_v2\"\nheight_m = 1.8\nheight_source = \"floor\"\nbone_lengths_m = 3\n",
       ":5: bone_lengths_m: expected a table"},
      {"switch_number.toml", edited("enabled = false", "enabled = 0"),
       ":25: config.collision.enabled: expected true or false"},
      {"number_text.toml", edited("confidence_threshold = 0.4", "confidence_threshold = \"high\""),
       ":19: config.confidence_threshold: expected a number"},
      {"huge_integer.toml", edited("fit_iterations = 7", "fit_iterations = 99999999999"),
       ":21: config.fit_iterations: integer out of range"},
      {"nested_not_table.toml", edited("fit_iterations = 7", "fit_iterations = 7\nsmoother = 1"),
       ":22: config.smoother: expected a table"},
  };
  for (const Case& c : cases) {
    const std::string path = write(c.name, c.text);
    const std::string message = message_of(path);
    EXPECT_EQ(message.rfind(path, 0), 0u) << message;
    EXPECT_NE(message.find(path + c.expected), std::string::npos) << c.name << ": " << message;
  }
  const std::string missing = ::testing::TempDir() + "no_such_performer.toml";
  EXPECT_EQ(message_of(missing), missing + ": cannot open the performer file");
}
