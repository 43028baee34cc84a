#pragma once
// The session's device as NiTE2 takes it. NiTE2's C API declares
// niteInitializeUserTrackerByDevice(void*, NiteUserTrackerHandle*), and its own C++ wrapper
// (NiTE.h, UserTracker::create) passes an `openni::Device*` there: NiTE2 was built against
// OpenNI2's header-only C++ layer (OpenNI.h) and reads the pointer as that class. kinfilter uses
// OpenNI2's C API only (OpenNI.h's inline functions would need libOpenNI2 at link time), so this
// is an object with openni::Device's data members in their order (OpenNI 2.2, OpenNI.h), filled
// as openni::Device fills them for a handle it does not own. openni2_sensor.cpp checks its size
// against openni::Device's; the NiTE2 test double (tests/drivers) reads it through OpenNI.h.
#include <OniCTypes.h>

namespace kinfilter::capture {

struct OpenNI2Device {
  // openni::PlaybackControl: its one member points back at the device (file devices only).
  struct PlaybackControl {
    OpenNI2Device* device = nullptr;
  };
  // openni::Array<openni::VideoMode> (VideoMode adds no member to OniVideoMode).
  struct VideoModeArray {
    const OniVideoMode* data = nullptr;
    int count = 0;
    bool owner = false;
  };
  // openni::SensorInfo: filled lazily by openni::Device::getSensorInfo, empty until then.
  struct SensorInfo {
    const OniSensorInfo* info = nullptr;
    VideoModeArray modes;
  };

  PlaybackControl* playback_control = nullptr;
  OniDeviceHandle handle = nullptr;
  OniDeviceInfo info{};  // openni::DeviceInfo derives from OniDeviceInfo and adds nothing
  SensorInfo sensors[ONI_MAX_SENSORS];
  bool is_owner = false;  // the session closes the device, not NiTE2
};

}  // namespace kinfilter::capture
