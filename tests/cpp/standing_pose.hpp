#pragma once
// The standing Kinect v2 pose the tests start from, read from the file the Python tests read too
// (python/kinfilter/evaluation/standing_kinect_v2.csv): a person 2.5 m from the camera, facing it as the Kinect
// sees one (right = +x, up = +y, forward = up x right = -z, toward the camera), arms hanging
// beside the trunk.
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "kinfilter/skeleton.hpp"
#include "kinfilter/spline.hpp"

namespace kinfilter {

inline PositionsMatrix standing(const SkeletonProfile& k) {
  static const std::vector<std::pair<std::string, Eigen::RowVector3d>> joints = [] {
    const std::string path = KINFILTER_STANDING_POSE;
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot read " + path);
    std::vector<std::pair<std::string, Eigen::RowVector3d>> rows;
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#' || line.rfind("joint,", 0) == 0) continue;
      std::istringstream fields(line);
      std::string name, x, y, z;
      std::getline(fields, name, ',');
      std::getline(fields, x, ',');
      std::getline(fields, y, ',');
      std::getline(fields, z, ',');
      rows.emplace_back(name, Eigen::RowVector3d(std::stod(x), std::stod(y), std::stod(z)));
    }
    return rows;
  }();
  if (static_cast<int>(joints.size()) != k.joint_count()) {
    throw std::invalid_argument("standing pose: expected the " + std::to_string(k.joint_count()) +
                                " joints of profile '" + k.name + "', the file has " +
                                std::to_string(joints.size()));
  }
  PositionsMatrix f(k.joint_count(), 3);
  for (const auto& [name, position] : joints) f.row(k.joint_index(name)) = position;
  return f;
}

}  // namespace kinfilter
