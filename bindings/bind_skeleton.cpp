#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "kinfilter/body_model.hpp"
#include "kinfilter/keraal.hpp"
#include "kinfilter/skeleton.hpp"

namespace py = pybind11;
using namespace kinfilter;

void bind_skeleton(py::module_& m) {
  py::enum_<Limb> limb(m, "Limb", "The four two-bone chains, in the core's limb order (limb_names()).");
  for (const Limb l : kLimbs) limb.value(limb_names()[index_of(l)].c_str(), l);
  // A limb's index still names it, as it did before the enum was bound.
  py::implicitly_convertible<py::int_, Limb>();

  m.def("read_keraal_kinect_table", &read_keraal_kinect_table, py::arg("path"),
        py::call_guard<py::gil_scoped_release>(),
        "Every number of a KERAAL Kinect v2 file, (T, 175): joint j's x, y, z (m) and qx, qy,\n"
        "qz, qw at columns 7 j to 7 j + 6; blank lines skipped, nan a missing joint. ValueError\n"
        "\"'PATH': line N: ...\" for a bad field or count, RuntimeError if it cannot be opened.");
  py::class_<LimbJoints>(m, "LimbJoints", "Joint indices of one chain: root, middle, end.")
      .def_readonly("root", &LimbJoints::root)
      .def_readonly("middle", &LimbJoints::middle)
      .def_readonly("end", &LimbJoints::end);

  py::class_<FollowerJoint>(m, "FollowerJoint",
                            "A joint moving rigidly with the segment base -> anchor.")
      .def_readonly("joint", &FollowerJoint::joint)
      .def_readonly("base", &FollowerJoint::base)
      .def_readonly("anchor", &FollowerJoint::anchor);

  py::class_<SkeletonProfile>(m, "SkeletonProfile", "A tracker's joint layout and roles.")
      .def_readonly("name", &SkeletonProfile::name)
      .def_readonly("joint_names", &SkeletonProfile::joint_names)
      .def_readonly("pelvis", &SkeletonProfile::pelvis)
      .def_readonly("neck", &SkeletonProfile::neck)
      .def_readonly("head", &SkeletonProfile::head)
      .def_readonly("limbs", &SkeletonProfile::limbs)
      .def_readonly("followers", &SkeletonProfile::followers)
      .def_readonly("bones", &SkeletonProfile::bones,
                    "Every bone of the skeleton as [parent, child] joint indices: a tree over all\n"
                    "the joints rooted at the pelvis, spine, clavicles, hands, feet and face included.")
      .def_property_readonly("modelled_bones", &SkeletonProfile::modelled_bones,
                             "The joints at the two ends of each modelled bone, by bone index\n"
                             "(bone_names()): [root, middle], then [middle, end] of each limb.")
      .def_readonly("confidence_levels", &SkeletonProfile::confidence_levels)
      .def_property_readonly("joint_count", &SkeletonProfile::joint_count)
      .def(
          "joint_index",
          [](const SkeletonProfile& p, const std::string& joint_name) {
            try {
              return p.joint_index(joint_name);
            } catch (const std::out_of_range& e) {
              throw py::key_error(e.what());
            }
          },
          py::arg("joint_name"),
          "Index of a joint by name; KeyError naming the joint and profile if unknown.")
      .def("__repr__", [](const SkeletonProfile& p) {
        return "<SkeletonProfile '" + p.name + "' with " + std::to_string(p.joint_count()) +
               " joints>";
      });

  m.def("profile", &profile, py::arg("name"), py::return_value_policy::copy,
        "The shipped profile of this name; ValueError listing the known names if unknown.");
  m.def("profile_names", &profile_names, "Names of the shipped skeleton profiles.");
  m.def("limb_names", &limb_names, "Limb names, in the core's limb order.");
  m.def("bone_names", &bone_names, "Modelled bone names, in the core's bone order.");
  m.def(
      "contini_ratios",
      [] {
        using R = ContiniRatios;
        return py::dict(py::arg("upper_arm") = R::upper_arm, py::arg("forearm") = R::forearm,
                        py::arg("hand") = R::hand, py::arg("shoulder_width") = R::shoulder_width,
                        py::arg("hip_width") = R::hip_width, py::arg("thigh") = R::thigh,
                        py::arg("shank") = R::shank, py::arg("eye_height") = R::eye_height);
      },
      "Segment lengths as fractions of standing height (Drillis & Contini 1966).");

  py::class_<LimbLimits>(m, "LimbLimits", "Joint-angle limits of one two-bone chain (radians).")
      .def_property_readonly("max_elevation_rad", &LimbLimits::max_elevation_rad)
      .def_readonly("max_internal_rotation_rad", &LimbLimits::max_internal_rotation_rad)
      .def_readonly("max_external_rotation_rad", &LimbLimits::max_external_rotation_rad)
      .def_readonly("rotation_min_flexion_rad", &LimbLimits::rotation_min_flexion_rad)
      .def_readonly("rotation_max_elevation_rad", &LimbLimits::rotation_max_elevation_rad)
      .def_readonly("rotation_taper_rad", &LimbLimits::rotation_taper_rad)
      .def_readonly("max_flexion_rad", &LimbLimits::max_flexion_rad)
      .def_readonly("margin_rad", &LimbLimits::margin_rad)
      .def("max_elevation_at", &LimbLimits::max_elevation_at, py::arg("plane_rad"),
           "Largest allowed elevation (rad, margin included) in a plane of elevation (rad).")
      .def("elevation_allowed", py::overload_cast<double, double>(&LimbLimits::elevation_allowed, py::const_),
           py::arg("plane_rad"), py::arg("elevation_rad"),
           "True when a direction (plane of elevation, elevation; rad) is allowed: at most\n"
           "max_elevation_at its plane, or within the margin on the sphere of a meridian allowed whole.")
      .def("max_rotation_at", &LimbLimits::max_rotation_at, py::arg("elevation_rad"),
           py::arg("flexion_rad"), py::arg("internal"),
           "Largest allowed internal (internal=True) or external rotation (rad) at an elevation\n"
           "and flexion (rad), margin and widening included; pi where the rotation is free.");

  py::class_<ClavicleReference>(m, "ClavicleReference",
                                "A shoulder's learned place: its offset from the neck in the trunk frame.")
      .def_property_readonly(
          "offset_m", [](const ClavicleReference& r) { return std::array<double, 3>{r.offset_m.x(), r.offset_m.y(), r.offset_m.z()}; },
          "[x, y, z] from the neck, metres: the hips' right, the trunk's up, forward")
      .def_readonly("weight", &ClavicleReference::weight, "the trust of the frames averaged so far (0: unlearned)");
  py::class_<GirdleReference>(m, "GirdleReference", "The shoulders' learned distance from the pelvis.")
      .def_readonly("shoulders_from_pelvis_m", &GirdleReference::shoulders_from_pelvis_m)
      .def_readonly("weight", &GirdleReference::weight, "the weight of the frames averaged so far (0: unlearned)");
  py::class_<TrunkReferences>(m, "TrunkReferences",
                              "The trunk's references the clavicle and neck tests learn (a performer's).")
      .def_readonly("clavicles", &TrunkReferences::clavicles, "by arm: left, right")
      .def_readonly("girdle", &TrunkReferences::girdle);
  py::class_<BodyModel>(m, "BodyModel", "Bone lengths (m) and joint limits of the performer.")
      .def_readonly_static("min_bone_length_m", &BodyModel::min_bone_length_m)
      .def_readonly_static("max_bone_length_m", &BodyModel::max_bone_length_m)
      .def_static("from_height", &BodyModel::from_height, py::arg("height_m"),
                  "Contini's bone lengths for a standing height in metres, default limits.")
      .def_static("from_lengths", &BodyModel::from_lengths, py::arg("bone_lengths_m"),
                  "Default limits with these bone lengths (metres, in bone_names() order).")
      .def_readonly("bone_lengths_m", &BodyModel::bone_lengths_m)
      .def_readonly("arm_limits", &BodyModel::arm_limits)
      .def_readonly("leg_limits", &BodyModel::leg_limits)
      .def_readonly("trunk_references", &BodyModel::trunk_references,
                    "the references each stream starts from (unlearned unless a performer file gave them)")
      .def(
          "with_trunk_references",
          [](BodyModel model, const TrunkReferences& references) {
            references.validate();
            model.trunk_references = references;
            return model;
          },
          py::arg("references"), "This model with the trunk references each stream starts from.")
      .def("limits", &BodyModel::limits, py::arg("limb"), py::return_value_policy::copy,
           "Limits of a limb (a Limb, or its index): arm_limits or leg_limits. IndexError for\n"
           "an index that names no limb.");
}
