// toml++ is used here only (header-only, see CMakeLists.txt): the public header has none of its
// types, so embedders need none.
#include "kinfilter/performer.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>
#include <type_traits>

#include <toml++/toml.h>

namespace kinfilter {
namespace {

// Where a message points: the file, and the line of the node when the file has one.
std::string where(const std::string& path, const toml::node* node) {
  std::string out = path;
  if (node && node->source().begin.line > 0) out += ":" + std::to_string(node->source().begin.line);
  return out;
}

[[noreturn]] void fail(const std::string& path, const toml::node* node, const std::string& what) {
  throw std::invalid_argument(where(path, node) + ": " + what);
}

// Throws naming the first key of `table` not in `known`: a misspelt knob would otherwise be
// silently the default.
void reject_unknown(const std::string& path, const toml::table& table, const std::string& prefix,
                    const std::set<std::string>& known) {
  for (const auto& [key, node] : table) {
    if (!known.count(std::string(key.str()))) {
      std::string names;
      for (const auto& k : known) names += (names.empty() ? "" : ", ") + k;
      fail(path, &node, "unknown key " + prefix + std::string(key.str()) + ", expected one of " + names);
    }
  }
}

const toml::table& table_at(const std::string& path, const toml::table& parent, const std::string& key,
                            const std::string& name) {
  const toml::node* node = parent.get(key);
  if (!node) fail(path, nullptr, "missing table [" + name + "]");
  if (!node->is_table()) fail(path, node, name + ": expected a table");
  return *node->as_table();
}

template <typename T>
T required(const std::string& path, const toml::table& table, const std::string& key,
           const std::string& name, const char* expected) {
  const toml::node* node = table.get(key);
  if (!node) fail(path, nullptr, "missing key " + name);
  const std::optional<T> value = node->value_exact<T>();
  if (!value) fail(path, node, name + ": expected " + expected);
  return *value;
}

// A number as TOML has it: an integer also stands for a float knob ("clearance_m = 0").
std::optional<double> as_double(const toml::node& node) {
  if (const auto f = node.value_exact<double>()) return f;
  if (const auto i = node.value_exact<std::int64_t>()) return static_cast<double>(*i);
  return std::nullopt;
}

// Fills `config` from `table` by its field list; `name` is "config" or "config.collision".
template <typename Struct>
void read_fields(const std::string& path, const toml::table& table, const std::string& name,
                 Struct& config) {
  std::set<std::string> known;
  std::apply([&](const auto&... f) { (known.insert(f.name), ...); }, Struct::fields());
  reject_unknown(path, table, name + ".", known);
  const auto read = [&](const auto& f) {
    const toml::node* node = table.get(f.name);
    if (!node) return;  // a missing knob keeps its default, as in Python's Config
    const std::string full = name + "." + f.name;
    auto& member = config.*(f.member);
    using T = std::decay_t<decltype(member)>;
    if constexpr (is_config<T>::value) {
      if (!node->is_table()) fail(path, node, full + ": expected a table");
      read_fields(path, *node->as_table(), full, member);
    } else if constexpr (std::is_enum_v<T>) {
      const auto text = node->value_exact<std::string>();
      std::string names;
      for (const auto& [option, value] : enum_names<T>::values) {
        if (text && *text == option) {
          member = value;
          return;
        }
        names += std::string(names.empty() ? "\"" : ", \"") + option + "\"";
      }
      fail(path, node, full + ": expected one of " + names);
    } else if constexpr (std::is_same_v<T, bool>) {
      const auto value = node->value_exact<bool>();
      if (!value) fail(path, node, full + ": expected true or false");
      member = *value;
    } else {
      static_assert(std::is_arithmetic_v<T>, "a config field is a number, a switch, an enum or a config");
      T value{};
      if constexpr (std::is_integral_v<T>) {
        const auto i = node->value_exact<std::int64_t>();
        if (!i) fail(path, node, full + ": expected an integer");
        value = static_cast<T>(*i);
        if (static_cast<std::int64_t>(value) != *i) fail(path, node, full + ": integer out of range");
      } else {
        const auto d = as_double(*node);
        if (!d || std::isnan(*d)) fail(path, node, full + ": expected a number");
        value = static_cast<T>(*d);
      }
      if (f.range && !f.range->contains(static_cast<double>(value))) {
        fail(path, node, range_error(full, value, *f.range));
      }
      member = value;
    }
  };
  std::apply([&](const auto&... f) { (read(f), ...); }, Struct::fields());
}

template <typename Struct>
toml::table write_fields(const Struct& config) {
  toml::table table;
  const auto write = [&](const auto& f) {
    const auto& value = config.*(f.member);
    using T = std::decay_t<decltype(value)>;
    if constexpr (is_config<T>::value) {
      table.insert(f.name, write_fields(value));
    } else if constexpr (std::is_enum_v<T>) {
      for (const auto& [option, v] : enum_names<T>::values) {
        if (v == value) table.insert(f.name, option);
      }
    } else if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
      table.insert(f.name, static_cast<std::int64_t>(value));
    } else {
      table.insert(f.name, value);
    }
  };
  std::apply([&](const auto&... f) { (write(f), ...); }, Struct::fields());
  return table;
}

// The trunk_references table's keys for arm `arm` (0 left, 1 right), and the girdle's.
const char* const kClavicleOffsetKeys[2] = {"clavicle_left_offset_m", "clavicle_right_offset_m"};
const char* const kClavicleWeightKeys[2] = {"clavicle_left_weight", "clavicle_right_weight"};
const char* const kGirdleKey = "shoulders_from_pelvis_m";
const char* const kGirdleWeightKey = "shoulders_from_pelvis_weight";

double number_at(const std::string& path, const toml::table& table, const std::string& key, const std::string& name) {
  const toml::node* node = table.get(key);
  if (!node) fail(path, nullptr, "missing key " + name);
  const auto value = as_double(*node);
  if (!value || !std::isfinite(*value)) fail(path, node, name + ": expected a finite number");
  return *value;
}

TrunkReferences read_trunk_references(const std::string& path, const toml::table& table) {
  reject_unknown(path, table, "trunk_references.",
                 {kClavicleOffsetKeys[0], kClavicleOffsetKeys[1], kClavicleWeightKeys[0], kClavicleWeightKeys[1],
                  kGirdleKey, kGirdleWeightKey});
  TrunkReferences out;
  for (int arm = 0; arm < 2; ++arm) {
    const std::string name = std::string("trunk_references.") + kClavicleOffsetKeys[arm];
    const toml::node* node = table.get(kClavicleOffsetKeys[arm]);
    if (!node) fail(path, nullptr, "missing key " + name);
    const toml::array* xyz = node->as_array();
    if (!xyz || xyz->size() != 3) fail(path, node, name + ": expected [x, y, z] in metres");
    for (int i = 0; i < 3; ++i) {
      const auto value = as_double(*xyz->get(static_cast<std::size_t>(i)));
      if (!value || !std::isfinite(*value)) fail(path, node, name + ": expected [x, y, z] in metres");
      out.clavicles[arm].offset_m[i] = *value;
    }
    out.clavicles[arm].weight =
        number_at(path, table, kClavicleWeightKeys[arm], std::string("trunk_references.") + kClavicleWeightKeys[arm]);
  }
  out.girdle.shoulders_from_pelvis_m = number_at(path, table, kGirdleKey, std::string("trunk_references.") + kGirdleKey);
  out.girdle.weight = number_at(path, table, kGirdleWeightKey, std::string("trunk_references.") + kGirdleWeightKey);
  try {
    out.validate();
  } catch (const std::invalid_argument& error) {
    fail(path, &table, error.what());
  }
  return out;
}

toml::table write_trunk_references(const TrunkReferences& references) {
  toml::table table;
  for (int arm = 0; arm < 2; ++arm) {
    const Eigen::Vector3d& o = references.clavicles[arm].offset_m;
    table.insert(kClavicleOffsetKeys[arm], toml::array{o.x(), o.y(), o.z()});
    table.insert(kClavicleWeightKeys[arm], references.clavicles[arm].weight);
  }
  table.insert(kGirdleKey, references.girdle.shoulders_from_pelvis_m);
  table.insert(kGirdleWeightKey, references.girdle.weight);
  return table;
}

}  // namespace

Performer load_performer(const std::string& path) {
  if (!std::ifstream(path)) throw std::invalid_argument(path + ": cannot open the performer file");
  toml::table file;
  try {
    file = toml::parse_file(path);
  } catch (const toml::parse_error& error) {
    const auto line = error.source().begin.line;
    throw std::invalid_argument(path + (line > 0 ? ":" + std::to_string(line) : std::string()) +
                                ": not a performer file (not TOML: " + std::string(error.description()) + ")");
  }
  reject_unknown(path, file, "",
                 {"version", "profile", "height_m", "height_source", "bone_lengths_m", "trunk_references", "config",
                  "learner"});
  const auto version = required<std::int64_t>(path, file, "version", "version", "an integer");
  if (version < 1 || version > kPerformerFileVersion) {
    fail(path, file.get("version"),
         "version = " + std::to_string(version) + ", expected 1 to " + std::to_string(kPerformerFileVersion));
  }
  Performer performer;
  performer.profile = required<std::string>(path, file, "profile", "profile", "a profile name");
  try {
    profile(performer.profile);
  } catch (const std::exception& error) {
    fail(path, file.get("profile"), std::string("profile: ") + error.what());
  }
  const toml::node* height = file.get("height_m");
  if (!height) fail(path, nullptr, "missing key height_m");
  const auto height_m = as_double(*height);
  if (!height_m || !std::isfinite(*height_m) || *height_m <= 0.0) {
    fail(path, height, "height_m: expected a height in metres > 0");
  }
  performer.height_m = *height_m;
  performer.height_source = required<std::string>(path, file, "height_source", "height_source", "a string");

  const toml::table& lengths = table_at(path, file, "bone_lengths_m", "bone_lengths_m");
  const auto& names = bone_names();
  reject_unknown(path, lengths, "bone_lengths_m.", std::set<std::string>(names.begin(), names.end()));
  std::array<double, kBoneCount> bones{};
  for (int b = 0; b < kBoneCount; ++b) {
    const std::string key = "bone_lengths_m." + names[b];
    const toml::node* node = lengths.get(names[b]);
    if (!node) fail(path, nullptr, "missing key " + key);
    const auto value = as_double(*node);
    if (!value || !(*value >= BodyModel::min_bone_length_m && *value <= BodyModel::max_bone_length_m)) {
      std::ostringstream expected;
      expected << key << ": expected metres in [" << BodyModel::min_bone_length_m << ", "
               << BodyModel::max_bone_length_m << "]";
      fail(path, node, expected.str());
    }
    bones[b] = *value;
  }
  performer.model = BodyModel::from_lengths(bones);
  // Version 1 files have none: the filter then learns them in each stream.
  if (const toml::node* trunk = file.get("trunk_references")) {
    if (!trunk->is_table()) fail(path, trunk, "trunk_references: expected a table");
    performer.model.trunk_references = read_trunk_references(path, *trunk->as_table());
  }

  const toml::table& config = table_at(path, file, "config", "config");
  // Each value is judged by its field's range as it is read, so the message has its line; that
  // is all FilterConfig::validate() checks.
  read_fields(path, config, "config", performer.config);
  return performer;
}

void save_performer(const std::string& path, const Performer& performer) {
  toml::table lengths;
  for (int b = 0; b < kBoneCount; ++b) lengths.insert(bone_names()[b], performer.model.bone_lengths_m[b]);
  toml::table file{{"version", kPerformerFileVersion},
                   {"profile", performer.profile},
                   {"height_m", performer.height_m},
                   {"height_source", performer.height_source},
                   {"bone_lengths_m", lengths},
                   {"trunk_references", write_trunk_references(performer.model.trunk_references)},
                   {"config", write_fields(performer.config)}};
  // Written beside the target, then renamed over it: a reader never sees half a file.
  const std::string partial = path + ".partial";
  {
    std::ofstream out(partial);
    out << "# kinfilter performer\n" << file << "\n";
    if (!out) {
      std::remove(partial.c_str());
      throw std::invalid_argument(path + ": cannot write the performer file");
    }
  }
  if (std::rename(partial.c_str(), path.c_str()) != 0) {
    std::remove(partial.c_str());
    throw std::invalid_argument(path + ": cannot write the performer file");
  }
}

}  // namespace kinfilter
