#pragma once
// A depth frame as Python hands it to the core: the numpy array (kept alive, not copied when
// C-contiguous) and the camera, checked once at construction.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>

#include "kinfilter/depth_check.hpp"

namespace kinfilter_bindings {

struct PyDepthImage {
  /// `pixels` becomes depth_mm. ValueError naming depth_mm (not a uint16 array of the intrinsics'
  /// shape) or the field of intrinsics out of its range.
  PyDepthImage(const pybind11::object& pixels, const kinfilter::DepthIntrinsics& camera);

  pybind11::array_t<std::uint16_t, pybind11::array::c_style> depth_mm;
  kinfilter::DepthIntrinsics intrinsics;

  /// The core's view of the pixels, valid while this object lives.
  kinfilter::DepthImage view() const {
    return kinfilter::DepthImage{
        intrinsics, Eigen::Map<const kinfilter::DepthMatrix>(depth_mm.data(), depth_mm.shape(0), depth_mm.shape(1))};
  }
};

}  // namespace kinfilter_bindings
