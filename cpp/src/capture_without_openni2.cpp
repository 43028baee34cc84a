// A build without OpenNI2's headers (Debian libopenni2-dev): the capture's entry points into
// OpenNI2 say so. Everything else of the capture is built as ever; no session can open.
#include "capture_sensor.hpp"

namespace kinfilter::capture {

namespace {
[[noreturn]] void no_openni2() {
  throw CaptureError(
      "kinfilter was built without OpenNI2 (its headers, Debian libopenni2-dev, were not "
      "found at build time): capture is unavailable");
}
}  // namespace

bool built_with_openni2() { return false; }
void load_openni2(const std::string&) { no_openni2(); }
std::string openni2_library_path() { no_openni2(); }
std::vector<DeviceInfo> list_devices() { no_openni2(); }
std::unique_ptr<Sensor> open_sensor(const std::string&, const CaptureOptions&) { no_openni2(); }

}  // namespace kinfilter::capture
