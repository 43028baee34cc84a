// The KERAAL Kinect v2 reader: known values from a file written here, the real recordings, and
// each kind of bad input named by path and line.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <stdexcept>
#include <string>

#include "kinfilter/keraal.hpp"

using kinfilter::read_keraal_kinect;

namespace {

// A row of 25 joints x 7 numbers whose joint j, coordinate c is 1000 frame + 10 j + c.
std::string row(int frame, int numbers = 175) {
  std::string out;
  for (int k = 0; k < numbers; ++k) {
    const int j = k / 7, c = k % 7;
    out += std::to_string(1000 * frame + 10 * j + c) + " ";
  }
  return out;
}

std::string write(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

std::string message_of(const std::string& path) {
  try {
    read_keraal_kinect(path);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no std::invalid_argument";
}

}  // namespace

TEST(ReadKeraalKinect, KeepsPositionsOfEveryRowInOrderAndSkipsBlankLines) {
  // The data set's own line ends ("\r\n", a space before them) and a blank line between rows.
  const auto frames = read_keraal_kinect(write("keraal_known.txt", row(1) + "\r\n\r\n" + row(2) + "\r\n"));
  ASSERT_EQ(frames.size(), 2u);
  for (int f = 0; f < 2; ++f) {
    ASSERT_EQ(frames[f].rows(), 25);
    for (int j = 0; j < 25; ++j) {
      for (int c = 0; c < 3; ++c) EXPECT_EQ(frames[f](j, c), 1000 * (f + 1) + 10 * j + c) << f << " " << j;
    }
  }
}

TEST(ReadKeraalKinect, ReadsEachLineOfTheRealRecordings) {
  for (const char* trial : {"CTK", "ELK", "RTK"}) {
    const std::string path =
        std::string(KINFILTER_TEST_RECORDINGS) + "/keraal/G3-Kinect-" + trial + "-P1T1-Unknown-C-0.txt";
    std::ifstream in(path);
    std::size_t lines = 0;
    for (std::string line; std::getline(in, line);) ++lines;
    const auto frames = read_keraal_kinect(path);
    EXPECT_EQ(frames.size(), lines) << trial;
    // Metres in the camera frame: every joint in front of the sensor, within 5 m.
    for (const auto& f : frames) {
      EXPECT_TRUE((f.col(2).array() > 0.0).all() && (f.col(2).array() < 5.0).all()) << trial;
    }
  }
}

TEST(ReadKeraalKinect, NamesThePathAndTheLineOfBadInput) {
  struct Case {
    const char* name;
    std::string text;
    std::string expected;
  };
  const Case cases[] = {
      {"keraal_short.txt", row(1) + "\n" + row(2) + "\n" + row(3, 174) + "\n",
       "line 3: expected 175 numbers (25 joints x 7), got 174"},
      {"keraal_long.txt", row(1, 176) + "\n", "line 1: expected 175 numbers (25 joints x 7), got 176"},
      {"keraal_text.txt", "\n" + row(1, 3) + "x 4\n", "line 2: expected a number, got 'x'"},
      {"keraal_nan_typo.txt", row(1, 3) + "NaN? 4\n", "line 1: expected a number, got 'NaN?'"},
      // A binary file's bytes are shown escaped, at most 20 of them.
      {"keraal_binary.txt", std::string("1 2 \xff\x01'abcdefghijklmnopqrstuvwxyz\n"),
       "line 1: expected a number, got '\\xff\\x01\\x27abcdefghijklmnopq...'"},
      {"keraal_empty.txt", "\n \r\n", "holds no frame"},
  };
  for (const Case& c : cases) {
    const std::string path = write(c.name, c.text);
    EXPECT_EQ(message_of(path), "'" + path + "': " + c.expected) << c.name;
  }
}

TEST(ReadKeraalKinect, ANanIsAMissingJointAndTheTableKeepsTheOrientations) {
  std::string text = row(1);
  text.replace(0, text.find(' '), "nan");
  const kinfilter::KeraalKinectTable table = kinfilter::read_keraal_kinect_table(write("keraal_nan.txt", text));
  ASSERT_EQ(table.rows(), 1);
  EXPECT_TRUE(std::isnan(table(0, 0)));
  EXPECT_EQ(table(0, 7 * 24 + 6), 1000 + 246);  // joint 24's qw
  EXPECT_TRUE(std::isnan(read_keraal_kinect(write("keraal_nan.txt", text))[0](0, 0)));
  // Spelled as Python's float() takes them: a sign, an exponent past the range.
  text = row(1);
  text.replace(0, text.find(' '), "+1.5e0");
  text.replace(text.rfind(' ', text.size() - 2) + 1, std::string::npos, "-1e999 ");
  const kinfilter::KeraalKinectTable spelled = kinfilter::read_keraal_kinect_table(write("keraal_signs.txt", text));
  EXPECT_EQ(spelled(0, 0), 1.5);
  EXPECT_EQ(spelled(0, 174), -INFINITY);
}

TEST(ReadKeraalKinect, AMissingFileIsARuntimeErrorNamingIt) {
  const std::string path = ::testing::TempDir() + "keraal_none/none.txt";
  try {
    read_keraal_kinect(path);
    FAIL() << "no error";
  } catch (const std::invalid_argument&) {
    FAIL() << "a missing file is not malformed input";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "'" + path + "': cannot be opened: No such file or directory");
  }
}
