// OpenNI2's C API loaded at run time.
//
// Why dlopen rather than linking libOpenNI2: the static kinfilter_core then has no link
// dependency on OpenNI2, so the installed CMake package needs nothing beyond Eigen and Threads
// for a firmware consumer that never captures, and the Python module imports on machines
// without OpenNI2, reporting its absence as a CaptureError at first use. It also lets a caller
// choose which libOpenNI2 to load (a vendor's build, or a private copy with its own drivers).
#include "openni2_api.hpp"

#include <dlfcn.h>

#include <mutex>

#include "kinfilter/capture.hpp"

namespace kinfilter::capture {

namespace {

constexpr const char* kDefaultLibrary = "libOpenNI2.so.0";

// The process-wide OpenNI2. It is never unloaded or shut down: its drivers run threads that
// may outlive any one session, and oniShutdown at static destruction would race them. Each
// session closes its own streams and device, which is what leaves a clean exit.
struct Runtime {
  std::mutex mutex;
  void* handle = nullptr;
  std::string requested;
  std::string path;
  OpenNI2Api api{};
};

Runtime& runtime() {
  static Runtime* r = new Runtime;  // leaked on purpose, see Runtime
  return *r;
}

template <typename F>
void resolve(void* handle, const char* name, F& out) {
  void* symbol = dlsym(handle, name);
  if (!symbol) {
    throw CaptureError(std::string("OpenNI2 library lacks ") + name + ": not an OpenNI2 2.x build");
  }
  out = reinterpret_cast<F>(symbol);
}

}  // namespace

const OpenNI2Api& openni2_api(const std::string& library_path) {
  Runtime& r = runtime();
  std::lock_guard<std::mutex> lock(r.mutex);
  const std::string wanted = library_path.empty() ? kDefaultLibrary : library_path;
  if (r.handle) {
    if (!library_path.empty() && wanted != r.requested) {
      throw CaptureError("OpenNI2 is already loaded from " + r.path + "; cannot load " + wanted +
                         " too (once per process)");
    }
    return r.api;
  }
  void* handle = dlopen(wanted.c_str(), RTLD_NOW | RTLD_GLOBAL);
  if (!handle) {
    const char* why = dlerror();
    throw CaptureError("OpenNI2 is not available: cannot load " + wanted + " (" +
                       (why ? why : "unknown reason") +
                       "); install it (apt-get install libopenni2-0) or pass the library's path");
  }
  OpenNI2Api a{};
  resolve(handle, "oniInitialize", a.initialize);
  resolve(handle, "oniGetExtendedError", a.get_extended_error);
  resolve(handle, "oniGetDeviceList", a.get_device_list);
  resolve(handle, "oniReleaseDeviceList", a.release_device_list);
  resolve(handle, "oniDeviceOpen", a.device_open);
  resolve(handle, "oniDeviceClose", a.device_close);
  resolve(handle, "oniDeviceGetInfo", a.device_get_info);
  resolve(handle, "oniDeviceGetSensorInfo", a.device_get_sensor_info);
  resolve(handle, "oniDeviceCreateStream", a.device_create_stream);
  resolve(handle, "oniDeviceSetProperty", a.device_set_property);
  resolve(handle, "oniDeviceGetProperty", a.device_get_property);
  resolve(handle, "oniDeviceIsImageRegistrationModeSupported", a.is_image_registration_supported);
  resolve(handle, "oniStreamDestroy", a.stream_destroy);
  resolve(handle, "oniStreamStart", a.stream_start);
  resolve(handle, "oniStreamStop", a.stream_stop);
  resolve(handle, "oniStreamGetProperty", a.stream_get_property);
  resolve(handle, "oniStreamSetProperty", a.stream_set_property);
  resolve(handle, "oniStreamReadFrame", a.stream_read_frame);
  resolve(handle, "oniFrameRelease", a.frame_release);
  resolve(handle, "oniWaitForAnyStream", a.wait_for_any_stream);
  resolve(handle, "oniCreateRecorder", a.create_recorder);
  resolve(handle, "oniRecorderAttachStream", a.recorder_attach_stream);
  resolve(handle, "oniRecorderStart", a.recorder_start);
  resolve(handle, "oniRecorderStop", a.recorder_stop);
  resolve(handle, "oniRecorderDestroy", a.recorder_destroy);
  resolve(handle, "oniCoordinateConverterDepthToWorld", a.depth_to_world);
  resolve(handle, "oniCoordinateConverterWorldToDepth", a.world_to_depth);
  if (a.initialize(ONI_API_VERSION) != ONI_STATUS_OK) {
    throw CaptureError(std::string("OpenNI2 failed to initialise: ") + a.get_extended_error());
  }
  Dl_info info{};
  r.path = dladdr(reinterpret_cast<void*>(a.initialize), &info) && info.dli_fname
               ? info.dli_fname
               : wanted;
  r.requested = wanted;
  r.api = a;
  r.handle = handle;
  return r.api;
}

std::string last_error(const OpenNI2Api& a) {
  const char* e = a.get_extended_error();
  return e && *e ? std::string(e) : std::string("no further detail from OpenNI2");
}

bool built_with_openni2() { return true; }

void load_openni2(const std::string& library_path) { openni2_api(library_path); }

std::string openni2_library_path() {
  openni2_api();
  return runtime().path;
}

std::vector<DeviceInfo> list_devices() {
  const OpenNI2Api& a = openni2_api();
  OniDeviceInfo* devices = nullptr;
  int count = 0;
  if (a.get_device_list(&devices, &count) != ONI_STATUS_OK) {
    throw CaptureError("OpenNI2 could not list devices: " + last_error(a));
  }
  std::vector<DeviceInfo> out;
  for (int i = 0; i < count; ++i) out.push_back({devices[i].uri, devices[i].vendor, devices[i].name});
  a.release_device_list(devices);
  return out;
}

}  // namespace kinfilter::capture
