#pragma once
/// @file keraal.hpp
/// Reader of the KERAAL data set's Kinect v2 skeleton text files (the recordings in
/// kinfilter.datasets), shared by the capture's skeleton source, the benchmarks and Python's
/// kinfilter.read.
#include <string>
#include <vector>

#include "kinfilter/spline.hpp"

namespace kinfilter {

/// Joints in a KERAAL Kinect v2 row, in the `kinect_v2` profile's order.
constexpr int kKeraalKinectJoints = 25;
/// Numbers per joint in a row: x, y, z (metres, Kinect v2 camera frame), qx, qy, qz, qw.
constexpr int kKeraalKinectValuesPerJoint = 7;

/// Every number of a KERAAL Kinect v2 file, one row a frame: joint j's x, y, z (metres,
/// camera frame) and qx, qy, qz, qw at columns 7 j to 7 j + 6.
using KeraalKinectTable = Eigen::Matrix<double, Eigen::Dynamic, kKeraalKinectJoints * kKeraalKinectValuesPerJoint,
                                        Eigen::RowMajor>;

/// Reads a KERAAL Kinect v2 file: one frame a line (30 Hz), 25 joints x 7 numbers separated by
/// white space; blank lines are skipped, and "nan" is a number (a missing joint). The one
/// reader of these files (Python's kinfilter.read binds it). Throws std::runtime_error
/// "'PATH': cannot be opened: ..." when the file cannot be opened; std::invalid_argument
/// "'PATH': line N: ..." (lines from 1) when a field is not a number or a line does not hold
/// exactly 175, and "'PATH': holds no frame".
KeraalKinectTable read_keraal_kinect_table(const std::string& path);

/// The (25, 3) joint positions of each frame of read_keraal_kinect_table(path), in file order.
std::vector<PositionsMatrix> read_keraal_kinect(const std::string& path);

}  // namespace kinfilter
