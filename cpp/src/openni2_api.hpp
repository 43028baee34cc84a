#pragma once
// Private to the capture: the OpenNI2 C API functions kinfilter calls, resolved by name from
// the libOpenNI2 loaded at run time (openni2_api.cpp says why).
#include <OniCAPI.h>

#include <string>

namespace kinfilter::capture {

struct OpenNI2Api {
  decltype(&oniInitialize) initialize;
  decltype(&oniGetExtendedError) get_extended_error;
  decltype(&oniGetDeviceList) get_device_list;
  decltype(&oniReleaseDeviceList) release_device_list;
  decltype(&oniDeviceOpen) device_open;
  decltype(&oniDeviceClose) device_close;
  decltype(&oniDeviceGetInfo) device_get_info;
  decltype(&oniDeviceGetSensorInfo) device_get_sensor_info;
  decltype(&oniDeviceCreateStream) device_create_stream;
  decltype(&oniDeviceSetProperty) device_set_property;
  decltype(&oniDeviceGetProperty) device_get_property;
  decltype(&oniDeviceIsImageRegistrationModeSupported) is_image_registration_supported;
  decltype(&oniStreamDestroy) stream_destroy;
  decltype(&oniStreamStart) stream_start;
  decltype(&oniStreamStop) stream_stop;
  decltype(&oniStreamGetProperty) stream_get_property;
  decltype(&oniStreamSetProperty) stream_set_property;
  decltype(&oniStreamReadFrame) stream_read_frame;
  decltype(&oniFrameRelease) frame_release;
  decltype(&oniWaitForAnyStream) wait_for_any_stream;
  decltype(&oniCreateRecorder) create_recorder;
  decltype(&oniRecorderAttachStream) recorder_attach_stream;
  decltype(&oniRecorderStart) recorder_start;
  decltype(&oniRecorderStop) recorder_stop;
  decltype(&oniRecorderDestroy) recorder_destroy;
  decltype(&oniCoordinateConverterDepthToWorld) depth_to_world;
  decltype(&oniCoordinateConverterWorldToDepth) world_to_depth;
};

/// The process's OpenNI2, loaded and initialised from `library_path` ("" = the one already
/// loaded, else the system's) at the first call. Throws CaptureError when it cannot be.
const OpenNI2Api& openni2_api(const std::string& library_path = "");

/// OpenNI2's own account of its last failure.
std::string last_error(const OpenNI2Api& api);

}  // namespace kinfilter::capture
