#pragma once
/// @file performer.hpp
/// A learned performer in one TOML file: what `kinfilter calibrate` learned in Python (the bone
/// lengths, the height) with the filter's config, so a C++ PoseFilter runs with that model and
/// learns nothing on the device.
///
/// The file: `version`, `profile`, `height_m`, `height_source` at the top; the `[bone_lengths_m]`
/// table, one length a bone (metres, named by bone_names()); `[trunk_references]` (from version
/// 2; BodyModel::trunk_references): `clavicle_left_offset_m` and `clavicle_right_offset_m`, each
/// shoulder's [x, y, z] from the neck in the trunk frame, metres, with `clavicle_left_weight`
/// and `clavicle_right_weight`, and `shoulders_from_pelvis_m` with `shoulders_from_pelvis_weight`
/// (a weight of clavicle_learn_frames or more is a learned, frozen reference); `[config]`, FilterConfig's fields in
/// the layout of Python's Config.to_toml (a nested config as `[config.collision]`, an enum by its
/// name; a missing field keeps its default); and `[learner]`, the Python learner's settings that
/// made the lengths, kept as a record and not read here.

#include <string>

#include "kinfilter/body_model.hpp"
#include "kinfilter/pose_filter.hpp"

namespace kinfilter {

/// The file layout load_performer() reads and save_performer() writes.
/// (load_performer also reads the versions before it: 1 had no [trunk_references].)
constexpr int kPerformerFileVersion = 2;

struct Performer {
  /// The tracker profile the lengths were learned on (see profile_names()).
  std::string profile;
  /// The learned bone lengths and trunk references, with the default limits.
  BodyModel model;
  /// The height estimate and where it came from (Python's HeightEstimate.source).
  double height_m = 0.0;
  std::string height_source;
  FilterConfig config;
};

/// Reads a performer file. Throws std::invalid_argument "PATH: ..." naming the file and the
/// key (with its line where the file has it): not TOML, a missing or unknown key, a value of the
/// wrong type or out of its field's range, an unknown profile.
Performer load_performer(const std::string& path);

/// Writes `performer` in the layout load_performer() reads (without the `[learner]` record,
/// which only Python has). Throws std::invalid_argument naming the file if it cannot be written.
void save_performer(const std::string& path, const Performer& performer);

}  // namespace kinfilter
