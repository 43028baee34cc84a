#include <pybind11/pybind11.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <map>
#include <optional>
#include <sstream>
#include <string>

#include "arrays.hpp"
#include "bind_depth.hpp"
#include "config.hpp"
#include "kinfilter/multi_filter.hpp"

namespace py = pybind11;
using namespace kinfilter;
using kinfilter_bindings::bind_config;
using kinfilter_bindings::DoubleArray;
using kinfilter_bindings::PyDepthImage;
using kinfilter_bindings::require_shape;

namespace {

// A tracker frame's bodies from Python: a sequence of (body_id, positions (J, 3), confidence
// (J,) or None for all tracked).
std::vector<BodyFrame> body_frames(const py::sequence& bodies, const SkeletonProfile& profile) {
  const py::ssize_t joints = profile.joint_count();
  std::vector<BodyFrame> out;
  out.reserve(bodies.size());
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    const std::string name = "bodies[" + std::to_string(b) + "]";
    const py::object item = bodies[b];
    if (!py::isinstance<py::tuple>(item) || py::len(item) != 3) {
      throw py::value_error(name + ": expected a tuple (body_id, positions, confidence), got " +
                            std::string(py::str(py::repr(item))));
    }
    const py::tuple body = item.cast<py::tuple>();
    BodyFrame frame;
    if (!py::isinstance<py::int_>(body[0]) || py::isinstance<py::bool_>(body[0]) ||
        body[0].cast<py::int_>() < py::int_(0)) {
      throw py::value_error(name + ": expected a body id, an int >= 0, got " +
                            std::string(py::str(py::repr(body[0]))));
    }
    frame.id = body[0].cast<BodyId>();
    const auto positions = body[1].cast<DoubleArray>();
    require_shape(positions, (name + ".positions").c_str(), {joints, 3});
    frame.positions = Eigen::Map<const PositionsMatrix>(positions.data(), joints, 3);
    if (body[2].is_none()) {
      frame.confidence = Eigen::VectorXd::Ones(joints);
    } else {
      const auto confidence = body[2].cast<DoubleArray>();
      require_shape(confidence, (name + ".confidence").c_str(), {joints});
      frame.confidence = Eigen::Map<const Eigen::VectorXd>(confidence.data(), joints);
    }
    out.push_back(std::move(frame));
  }
  return out;
}

// A whole recording's frames from Python: a sequence of body_frames sequences; a bad one is
// named "frames[k]: bodies[b]...".
std::vector<std::vector<BodyFrame>> recording_frames(const py::sequence& frames,
                                                     const SkeletonProfile& profile) {
  std::vector<std::vector<BodyFrame>> out;
  out.reserve(frames.size());
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const std::string name = "frames[" + std::to_string(k) + "]";
    const py::object item = frames[k];
    if (!py::isinstance<py::sequence>(item) || py::isinstance<py::str>(item)) {
      throw py::value_error(name + ": expected a sequence of (body_id, positions, confidence), got " +
                            std::string(py::str(py::repr(item))));
    }
    try {
      out.push_back(body_frames(item.cast<py::sequence>(), profile));
    } catch (const py::value_error& e) {
      throw py::value_error(name + ": " + e.what());
    }
  }
  return out;
}

}  // namespace

void bind_multi(py::module_& m) {
  bind_config<MultiFilterConfig>(m, "MultiFilterConfig",
                                 "How bodies come, go and are taken over by a new id in a MultiFilter.");

  py::class_<BodyRoster>(m, "BodyRoster",
                         "Which bodies each frame starts, keeps and retires (MultiFilter's rules).")
      .def(py::init<const SkeletonProfile&, const MultiFilterConfig&, double>(), py::arg("profile"),
           py::arg("config"), py::arg("confidence_threshold"))
      .def(
          "observe",
          [](BodyRoster& r, const py::sequence& bodies, double t_s) {
            const BodyRoster::Changes changes = r.observe(body_frames(bodies, r.profile()), t_s);
            return py::make_tuple(changes.retired, changes.started, changes.performers);
          },
          py::arg("bodies"), py::arg("t_s"),
          "One tracker frame: bodies a sequence of (body_id, positions (J, 3), confidence (J,)\n"
          "or None), t_s seconds. Checks the whole frame first (ValueError naming the argument,\n"
          "nothing changed). Returns (retired, started, performers): drop the retired\n"
          "performers' filters, then make a fresh one for each started one, then feed each body\n"
          "to the filter of performers[b], the first id of the person it is (its own, or that of\n"
          "the lost body it took over).")
      .def("set_bone_lengths", &BodyRoster::set_bone_lengths, py::arg("performer"), py::arg("bone_lengths_m"),
           "The (8,) lengths (m, bone_names() order) a live performer's filter has learned, which\n"
           "a new id's observed ones must match to take it over. IndexError for an id\n"
           "that is not live, ValueError for a length not finite and > 0.")
      .def("tracker_id", &BodyRoster::tracker_id, py::arg("performer"),
           "The tracker id a live performer has now.")
      .def(
          "spans",
          [](const BodyRoster& r, const py::sequence& frames, std::vector<double> timestamps_s,
             const BodyRoster::Learner& learn) {
            const auto recording = recording_frames(frames, r.profile());
            py::list out;
            for (const BodySpan& span : r.spans(recording, timestamps_s, learn)) {
              out.append(py::make_tuple(span.id, span.frames, span.slots));
            }
            return out;
          },
          py::arg("frames"), py::arg("timestamps_s"), py::arg("learn") = py::none(),
          "A whole recording, frames[k] the bodies of the frame at timestamps_s[k] (as observe\n"
          "takes them), split as a fresh roster of these settings would: a list of (performer,\n"
          "frame indices, slots), one for each run of a performer under one filter, in the order\n"
          "they start. learn(performer, started, k, slot) -> (8,) lengths: the performer's\n"
          "learned lengths after that body's frame k, as its filter would have learned them\n"
          "(None: nothing is taken over). This roster is not changed. ValueError naming the bad\n"
          "argument.")
      .def_property_readonly("ids", &BodyRoster::ids, "The live ids, ascending.")
      .def("__len__", &BodyRoster::size)
      .def_property_readonly("config", &BodyRoster::config);

  py::class_<MultiFilter>(m, "MultiFilter",
                          "Algorithm 1 for every tracked person: one PoseFilter per body id.")
      .def(py::init<const SkeletonProfile&, const BodyModel&, const FilterConfig&,
                    const MultiFilterConfig&>(),
           py::arg("profile"), py::arg("model"), py::arg("config"),
           py::arg("multi_config") = MultiFilterConfig{})
      .def(
          "update",
          [](MultiFilter& f, const py::sequence& bodies, double t_s, const std::optional<PyDepthImage>& depth) {
            const std::vector<BodyFrame> frame = body_frames(bodies, f.profile());
            if (!depth) return f.update(frame, t_s);
            const DepthImage view = depth->view();
            return f.update(frame, t_s, &view);
          },
          py::arg("bodies"), py::arg("t_s"), py::arg("depth") = py::none(),
          "Filters one tracker frame: bodies a sequence of (body_id, positions (J, 3),\n"
          "confidence (J,) or None), t_s seconds, depth the DepthImage that came with it or None.\n"
          "Returns {body_id: [Pose, ...]} of the poses\n"
          "released, oldest first; a body retired or restarted by this frame gives the poses\n"
          "its old filter held back first.")
      .def("flush", &MultiFilter::flush,
           "{body_id: [Pose, ...]} held back by each live filter's delay; every body is forgotten.")
      .def(
          "filter_sequence",
          [](const MultiFilter& f, const py::sequence& frames, std::vector<double> timestamps_s) {
            const py::ssize_t joints = f.profile().joint_count();
            const auto recording = recording_frames(frames, f.profile());
            std::map<BodyId, Trajectory> trajectories;
            {
              py::gil_scoped_release release;
              trajectories = f.filter_sequence(recording, timestamps_s);
            }
            py::dict out;
            for (const auto& [id, traj] : trajectories) {
              out[py::int_(id)] = kinfilter_bindings::trajectory_arrays(traj, joints);
            }
            return out;
          },
          py::arg("frames"), py::arg("timestamps_s"),
          "Filters a whole recording, frames[k] the bodies of the frame at timestamps_s[k], from a\n"
          "fresh state (GIL released; this filter's stream is kept apart): {body_id: dict of\n"
          "arrays as PoseFilter.filter_sequence's}, what update over it and flush release.")
      .def_property_readonly("ids", &MultiFilter::ids, "The live ids, ascending.")
      .def("__len__", &MultiFilter::size, "Number of live filters.");
}
