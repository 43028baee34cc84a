// The depth check's camera model and depth frames (kinfilter/depth_check.hpp).
#include "bind_depth.hpp"

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <sstream>
#include <string>

#include "arrays.hpp"

namespace py = pybind11;
using namespace kinfilter;

namespace kinfilter_bindings {

PyDepthImage::PyDepthImage(const py::object& pixels, const DepthIntrinsics& camera) : intrinsics(camera) {
  intrinsics.validate("intrinsics");
  // A numpy array only: a list or a scalar carries no dtype saying millimetres.
  if (!py::isinstance<py::array>(pixels)) {
    throw py::value_error("depth_mm: expected a (height_px, width_px) uint16 array of millimetres, got " +
                          std::string(py::str(py::type::of(pixels).attr("__name__"))));
  }
  const auto a = py::reinterpret_borrow<py::array>(pixels);
  // No conversion: a float array is most likely metres, and casting it would read 2.5 m as 2 mm.
  if (!py::isinstance<py::array_t<std::uint16_t>>(a)) {
    throw py::value_error("depth_mm: expected dtype uint16 (millimetres, 0 = no depth), got " +
                          std::string(py::str(a.dtype())));
  }
  require_shape(a, "depth_mm", {intrinsics.height_px, intrinsics.width_px});
  depth_mm = py::array_t<std::uint16_t, py::array::c_style>::ensure(a);
}

}  // namespace kinfilter_bindings

using kinfilter_bindings::PyDepthImage;

void bind_depth(py::module_& m) {
  py::class_<DepthIntrinsics>(m, "DepthIntrinsics",
                              "A depth camera's pinhole model in OpenNI2's camera frame (x right, y up, z "
                              "forward, metres): u = cx + fx x / z, v = cy - fy y / z.")
      .def(py::init([](int width_px, int height_px, double fx_px, double fy_px, double cx_px, double cy_px) {
             const DepthIntrinsics k{width_px, height_px, fx_px, fy_px, cx_px, cy_px};
             k.validate("intrinsics");
             return k;
           }),
           py::kw_only(), py::arg("width_px"), py::arg("height_px"), py::arg("fx_px"), py::arg("fy_px"),
           py::arg("cx_px"), py::arg("cy_px"),
           "Image size and focal lengths in pixels, the optical axis's column and row; ValueError naming a "
           "field out of its range.")
      .def_static("from_field_of_view", &DepthIntrinsics::from_field_of_view, py::arg("width_px"),
                  py::arg("height_px"), py::arg("horizontal_fov_rad"), py::arg("vertical_fov_rad"),
                  "OpenNI2's own model of a depth stream of this size and these fields of view (radians).")
      .def_readonly("width_px", &DepthIntrinsics::width_px)
      .def_readonly("height_px", &DepthIntrinsics::height_px)
      .def_readonly("fx_px", &DepthIntrinsics::fx_px)
      .def_readonly("fy_px", &DepthIntrinsics::fy_px)
      .def_readonly("cx_px", &DepthIntrinsics::cx_px)
      .def_readonly("cy_px", &DepthIntrinsics::cy_px)
      .def("world_to_depth", &DepthIntrinsics::world_to_depth, py::arg("p_m"),
           "A camera-frame point (3,) metres, z > 0, to (u_px, v_px, z_m): OpenNI2's convertWorldToDepth.")
      .def("depth_to_world", &DepthIntrinsics::depth_to_world, py::arg("u_px"), py::arg("v_px"), py::arg("z_m"),
           "Pixel (u_px, v_px) at depth z_m to camera-frame metres (3,): OpenNI2's convertDepthToWorld.")
      .def("__repr__", [](const DepthIntrinsics& k) {
        std::ostringstream s;
        s << "DepthIntrinsics(width_px=" << k.width_px << ", height_px=" << k.height_px << ", fx_px=" << k.fx_px
          << ", fy_px=" << k.fy_px << ", cx_px=" << k.cx_px << ", cy_px=" << k.cy_px << ")";
        return s.str();
      });

  py::class_<PyDepthImage>(m, "DepthImage",
                           "The depth map that came with a pose frame, for the depth check of "
                           "PoseFilter.update: depth_mm (height_px, width_px) uint16 millimetres along the "
                           "optical axis, 0 = no depth, kept as given (no copy of a C-contiguous array).")
      .def(py::init<const py::object&, const DepthIntrinsics&>(), py::arg("depth_mm"), py::arg("intrinsics"),
           "ValueError naming depth_mm (not a uint16 array, or not of the intrinsics' shape) or a field of "
           "intrinsics.")
      .def_property_readonly("depth_mm", [](const PyDepthImage& d) { return d.depth_mm; })
      .def_readonly("intrinsics", &PyDepthImage::intrinsics);
}
