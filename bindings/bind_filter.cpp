#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <optional>
#include <vector>

#include "kinfilter/height_estimate.hpp"
#include "kinfilter/pose_filter.hpp"
#include "arrays.hpp"
#include "bind_depth.hpp"
#include "config.hpp"

namespace py = pybind11;
using namespace kinfilter;
using kinfilter_bindings::bind_config;
using kinfilter_bindings::bind_enum;
using kinfilter_bindings::DoubleArray;
using kinfilter_bindings::PyDepthImage;
using kinfilter_bindings::require_shape;

namespace {

using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// A C-contiguous copy of `data` with the given shape.
template <typename T>
py::array_t<T> owned_array(const T* data, std::vector<py::ssize_t> shape) {
  py::array_t<T> out(shape);
  std::memcpy(out.mutable_data(), data, sizeof(T) * static_cast<std::size_t>(out.size()));
  return out;
}

// Calls `call(positions, confidence)` with a frame's arrays as the core takes them: (J, 3), and
// (J,) or all tracked for None. The core checks the values.
template <typename Call>
auto with_frame(const PoseFilter& f, const DoubleArray& positions,
                const std::optional<DoubleArray>& confidence, Call&& call) {
  const py::ssize_t joints = f.profile().joint_count();
  require_shape(positions, "positions", {joints, 3});
  const Eigen::Map<const PositionsMatrix> p(positions.data(), joints, 3);
  if (!confidence) return call(p, Eigen::VectorXd::Ones(joints));
  require_shape(*confidence, "confidence", {joints});
  return call(p, Eigen::Map<const Eigen::VectorXd>(confidence->data(), joints));
}

// Calls `call(positions, confidence, timestamps_s, bone_lengths_m)` with a sequence's arrays as
// the core takes them (an absent one empty). Only the dimensions are checked here, and the bone
// count the matrix type fixes; the core checks the sizes against the frame count, and the values.
template <typename Call>
auto with_sequence(const PoseFilter& f, const DoubleArray& positions,
                   const std::optional<DoubleArray>& confidence,
                   const std::optional<DoubleArray>& timestamps_s,
                   const std::optional<DoubleArray>& bone_lengths_m, Call&& call) {
  const py::ssize_t joints = f.profile().joint_count();
  require_shape(positions, "positions", {-1, joints, 3}, "T");
  const py::ssize_t frames = positions.shape(0);
  if (confidence) require_shape(*confidence, "confidence", {-1, -1}, "?");
  if (timestamps_s) require_shape(*timestamps_s, "timestamps_s", {-1}, "T");
  if (bone_lengths_m) require_shape(*bone_lengths_m, "bone_lengths_m", {frames, kBoneCount});
  const Eigen::Map<const PositionsMatrix> p(positions.data(), frames * joints, 3);
  const Eigen::Map<const RowMatrixXd> c(confidence ? confidence->data() : nullptr,
                                        confidence ? confidence->shape(0) : 0,
                                        confidence ? confidence->shape(1) : 0);
  const Eigen::Map<const Eigen::VectorXd> t(timestamps_s ? timestamps_s->data() : nullptr,
                                            timestamps_s ? timestamps_s->shape(0) : 0);
  const Eigen::Map<const PoseFilter::BoneLengthsMatrix> b(
      bone_lengths_m ? bone_lengths_m->data() : nullptr, bone_lengths_m ? frames : 0, kBoneCount);
  return call(p, c, t, b);
}

}  // namespace

py::dict kinfilter_bindings::trajectory_arrays(const Trajectory& traj, py::ssize_t joints) {
  const py::ssize_t count = static_cast<py::ssize_t>(traj.timestamps_s.size());
  constexpr py::ssize_t angles = kLimbCount * kAnglesPerLimb;
  py::array_t<double> out_positions({count, joints, py::ssize_t{3}});
  py::array_t<double> out_angles({count, angles});
  py::array_t<std::uint16_t> out_flags({count, joints});
  py::array_t<double> out_t({count});
  if (count > 0) {
    std::memcpy(out_positions.mutable_data(), traj.positions.data(),
                sizeof(double) * count * joints * 3);
    std::memcpy(out_angles.mutable_data(), traj.joint_angles_rad.data(),
                sizeof(double) * count * angles);
    std::memcpy(out_flags.mutable_data(), traj.flags.data(), sizeof(std::uint16_t) * count * joints);
    std::memcpy(out_t.mutable_data(), traj.timestamps_s.data(), sizeof(double) * count);
  }
  return py::dict(py::arg("positions_m") = out_positions, py::arg("joint_angles_rad") = out_angles,
                  py::arg("flags") = out_flags, py::arg("timestamps_s") = out_t,
                  py::arg("trunk_references") = traj.trunk_references);
}

void bind_filter(py::module_& m) {
  bind_enum<Placement>(m, "Placement", "How a chain is placed on the observation.");
  bind_enum<Interpolation>(m, "Interpolation", "Keyframe interpolation and its delay.");
  m.def("interpolation_delay_frames", &interpolation_delay_frames, py::arg("mode"),
        "Frames of delay of an interpolation mode (cubic 2, linear 1, none 0).");

  py::enum_<JointFlag>(m, "JointFlag", py::arithmetic(), "Per-joint output flags (bit mask).")
      .value("observed", flag_observed)
      .value("held", flag_held)
      .value("corrected", flag_corrected)
      .value("out_of_reach", flag_out_of_reach)
      .value("limited", flag_limited)
      .value("collision", flag_collision)
      .value("interpolated", flag_interpolated)
      .value("no_data", flag_no_data)
      .value("distrusted", flag_distrusted)
      .value("swap_repaired", flag_swap_repaired)
      .value("depth_repaired", flag_depth_repaired);

  bind_enum<StandInMode>(m, "StandInMode", "What replaces a joint that Eq. (1) rejects.");
  // A nested config is bound before the struct holding it, whose keyword default it is.
  bind_config<CollisionConfig>(m, "CollisionConfig", "Settings of the self-collision stage (Sec. 3).");
  bind_config<TrustConfig>(m, "TrustConfig", "The model's own confidence in each observation.");
  bind_config<StandInConfig>(m, "StandInConfig", "What replaces a joint that Eq. (1) rejects.");
  bind_config<SmootherConfig>(m, "SmootherConfig", "Fixed-lag smoothing inside the interpolation's delay.");
  bind_config<FilterConfig>(m, "FilterConfig", "Settings of the C++ pose filter.");

  // A pose's arrays come out as new numpy arrays, copied once here: the caller owns them, and a
  // streaming update does not pay for lists converted to arrays again.
  py::class_<Pose>(m, "Pose", "One output pose of the C++ core.")
      .def_readonly("t_s", &Pose::t_s)
      .def_property_readonly(
          "positions_m",
          [](const Pose& p) {
            return owned_array(p.positions.data(), {p.positions.rows(), Eigen::Index{3}});
          },
          "(J, 3) metres.")
      .def_property_readonly(
          "joint_angles_rad",
          [](const Pose& p) {
            return owned_array(p.joint_angles_rad.data(),
                               {static_cast<py::ssize_t>(p.joint_angles_rad.size())});
          },
          "(A,) radians, named by joint_angle_names().")
      .def_property_readonly(
          "flags",
          [](const Pose& p) {
            return owned_array(p.flags.data(), {static_cast<py::ssize_t>(p.flags.size())});
          },
          "(J,) JointFlag bits.");
  m.def("joint_angle_names", &joint_angle_names, "Names of a pose's joint angles, in order.");
  m.attr("max_coordinate_m") = kMaxCoordinate_m;
  py::class_<MirrorGroups>(m, "MirrorGroups",
                           "A profile's left/right namesakes in the groups a tracker flips together "
                           "(permutations: permutation[j] the joint whose observation j takes).")
      .def_readonly("body", &MirrorGroups::body, "every pair but the face's: the trunk with its limbs")
      .def_readonly("legs", &MirrorGroups::legs, "the pairs from the hips down")
      .def_readonly("face", &MirrorGroups::face, "the head's pairs");
  m.def("mirror_groups", &mirror_groups, py::arg("profile"),
        "The profile's mirror image by label, as the swap repair exchanges it.");
  m.def(
      "observed_bone_lengths",
      [](const SkeletonProfile& profile, const DoubleArray& positions, const DoubleArray& confidence,
         double confidence_threshold) {
        const py::ssize_t joints = profile.joint_count();
        require_shape(positions, "positions", {-1, joints, 3}, "T");
        const py::ssize_t frames = positions.shape(0);
        require_shape(confidence, "confidence", {frames, joints});
        const auto lengths = observed_bone_lengths(
            profile, Eigen::Map<const PositionsMatrix>(positions.data(), frames * joints, 3),
            Eigen::Map<const Eigen::VectorXd>(confidence.data(), frames * joints), confidence_threshold);
        return owned_array(lengths.data(), {frames, py::ssize_t{kBoneCount}});
      },
      py::arg("profile"), py::arg("positions"), py::arg("confidence"), py::arg("confidence_threshold"),
      "(T, 8) what each modelled bone (bone_names()) measures in each frame of positions (T, J, 3)\n"
      "m with confidence (T, J): the distance between its end joints, NaN where either is missing\n"
      "(non-finite, or beyond max_coordinate_m) or less confident than confidence_threshold, or\n"
      "where the distance is outside [BodyModel.min_bone_length_m, max_bone_length_m]. The\n"
      "samples of Eq. (3) that the limb learner averages.");
  m.attr("height_range_m") = py::make_tuple(kMinHeight_m, kMaxHeight_m);
  py::enum_<HeightSource>(m, "HeightSource", "Where a height estimate comes from.")
      .value("floor", HeightSource::floor)
      .value("segments", HeightSource::segments)
      .value("default_height", HeightSource::default_height);
  py::class_<HeightSums>(m, "HeightSums", "Running sums of a stream's per-frame height estimates.")
      .def(py::init<>())
      .def_readonly("floor_total_m", &HeightSums::floor_total_m)
      .def_readonly("floor_frames", &HeightSums::floor_frames)
      .def_readonly("segments_total_m", &HeightSums::segments_total_m)
      .def_readonly("segments_frames", &HeightSums::segments_frames)
      .def("height_m", &HeightSums::height_m, py::arg("default_height_m"),
           "H so far: the floor's mean, else the segments', else default_height_m (m).")
      .def_property_readonly("source", &HeightSums::source)
      .def("__copy__", [](const HeightSums& s) { return s; });
  m.def(
      "add_height_estimates",
      [](HeightSums& sums, const SkeletonProfile& profile, const DoubleArray& positions,
         const DoubleArray& confidence, double confidence_threshold, const DoubleArray& bone_lengths,
         const std::optional<DoubleArray>& floor_plane, double default_height_m) {
        const py::ssize_t joints = profile.joint_count();
        require_shape(positions, "positions", {-1, joints, 3}, "T");
        const py::ssize_t frames = positions.shape(0);
        require_shape(confidence, "confidence", {frames, joints});
        require_shape(bone_lengths, "bone_lengths", {frames, py::ssize_t{kBoneCount}});
        std::optional<Eigen::Vector4d> plane;
        if (floor_plane) {
          require_shape(*floor_plane, "floor_plane", {4});
          plane = Eigen::Map<const Eigen::Vector4d>(floor_plane->data());
        }
        using Lengths = Eigen::Matrix<double, Eigen::Dynamic, kBoneCount, Eigen::RowMajor>;
        return add_height_estimates(
            sums, profile, Eigen::Map<const PositionsMatrix>(positions.data(), frames * joints, 3),
            Eigen::Map<const Eigen::VectorXd>(confidence.data(), frames * joints), confidence_threshold,
            Eigen::Map<const Lengths>(bone_lengths.data(), frames, kBoneCount), plane ? &*plane : nullptr,
            default_height_m);
      },
      py::arg("sums"), py::arg("profile"), py::arg("positions"), py::arg("confidence"),
      py::arg("confidence_threshold"), py::arg("bone_lengths"), py::arg("floor_plane"),
      py::arg("default_height_m"),
      "Adds the height estimates (Sec. 4) of frames positions (T, J, 3) m, confidence (T, J), with\n"
      "their observed_bone_lengths (T, 8), to sums in frame order; returns H after each (T,) m.\n"
      "From the floor (floor_plane (a, b, c, d) if given, else estimated under a standing\n"
      "performer): the head's height over it / Contini's eye height; from the segments: the\n"
      "mean of each observed bone's length / Contini's ratio.");

  py::class_<PoseFilter>(m, "PoseFilter", "Algorithm 1 for one tracked person.")
      .def(py::init<const SkeletonProfile&, const BodyModel&, const FilterConfig&>(),
           py::arg("profile"), py::arg("model"), py::arg("config"))
      .def(
          "update",
          [](PoseFilter& f, const DoubleArray& positions, std::optional<DoubleArray> confidence,
             std::optional<double> t_s, const std::optional<PyDepthImage>& depth, const py::object& learner,
             double learn_confidence_threshold) {
            // The learner's stage in C++ terms: the frame's observed lengths are measured here,
            // and the Python learner called once with them (it keeps its own state).
            PoseFilter::BoneLearner learn;
            if (!learner.is_none()) {
              learn = [&](const auto& p, const auto& c) -> std::optional<std::array<double, kBoneCount>> {
                const auto observed = observed_bone_lengths(f.profile(), p, c, learn_confidence_threshold);
                const py::object lengths = learner(owned_array(observed.data(), {1, py::ssize_t{kBoneCount}}),
                                                   positions, confidence ? py::object(*confidence) : py::none());
                if (lengths.is_none()) return std::nullopt;
                const auto array = lengths.cast<DoubleArray>();
                require_shape(array, "the learner's bone_lengths_m", {kBoneCount});
                std::array<double, kBoneCount> out;
                std::memcpy(out.data(), array.data(), sizeof(out));
                return out;
              };
            }
            return with_frame(f, positions, confidence, [&](const auto& p, const auto& c) {
              if (!depth) return f.update(p, c, t_s, nullptr, learn);
              const DepthImage view = depth->view();
              return f.update(p, c, t_s, &view, learn);
            });
          },
          py::arg("positions"), py::arg("confidence") = py::none(), py::arg("t_s") = py::none(),
          py::arg("depth") = py::none(), py::arg("learner") = py::none(),
          py::arg("learn_confidence_threshold") = 0.0,
          "Filters one frame; returns the poses that became available (list of Pose). depth: the\n"
          "DepthImage that came with it (the depth check), or None. learner: called once the frame\n"
          "is accepted and before it is solved, as learner(observed (1, 8) m, positions,\n"
          "confidence), with the bones' observed_bone_lengths at learn_confidence_threshold; it\n"
          "returns the (8,) lengths in metres to solve the frame with, or None to keep the model's.\n"
          "What it raises, update raises, the filter unchanged.")
      .def("flush", &PoseFilter::flush, "Poses held back by the interpolation delay; ends the stream.")
      .def("reset", &PoseFilter::reset, "Forgets the stream; the model and config stay.")
      .def("set_bone_lengths", &PoseFilter::set_bone_lengths, py::arg("bone_lengths_m"),
           "Replaces the bone lengths (metres, bone_names() order).")
      .def_property_readonly("model", &PoseFilter::model)
      .def_property_readonly(
          "trunk_references", [](const PoseFilter& f) { return f.trunk_references(); },  // a copy: the stream moves on
          "the trunk's references as the stream has learned them so far")
      .def_property_readonly("config", &PoseFilter::config)
      .def_property_readonly("profile", &PoseFilter::profile)
      .def(
          "filter_sequence",
          [](const PoseFilter& f, const DoubleArray& positions,
             std::optional<DoubleArray> confidence, std::optional<DoubleArray> timestamps_s,
             std::optional<DoubleArray> bone_lengths_m) {
            const py::ssize_t joints = f.profile().joint_count();
            const Trajectory traj = with_sequence(
                f, positions, confidence, timestamps_s, bone_lengths_m,
                [&](const auto& p, const auto& c, const auto& t, const auto& b) {
                  py::gil_scoped_release release;
                  return f.filter_sequence(p, c, t, b);
                });
            return kinfilter_bindings::trajectory_arrays(traj, joints);
          },
          py::arg("positions"), py::arg("confidence") = py::none(),
          py::arg("timestamps_s") = py::none(), py::arg("bone_lengths_m") = py::none(),
          "Filters a whole (T, J, 3) recording in C++ with the GIL released, from a fresh state.\n"
          "Returns a dict of arrays: positions (T', J, 3), joint_angles (T', A), flags (T', J),\n"
          "timestamps (T',).")
      .def(
          "check_sequence",
          [](const PoseFilter& f, const DoubleArray& positions,
             std::optional<DoubleArray> confidence, std::optional<DoubleArray> timestamps_s) {
            with_sequence(f, positions, confidence, timestamps_s, std::nullopt,
                          [&](const auto& p, const auto& c, const auto& t, const auto& b) {
                            f.check_sequence(p, c, t, b);
                          });
          },
          py::arg("positions"), py::arg("confidence") = py::none(),
          py::arg("timestamps_s") = py::none(),
          "Raises the ValueError filter_sequence would for these shapes or timestamps\n"
          "(\"timestamps[k] = ...\"), and does nothing else.");
}
