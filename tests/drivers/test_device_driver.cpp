// An OpenNI2 driver with frames of known values, so that capture is tested through the real
// OpenNI2 (device enumeration, streams, recorder, file player, coordinate converter) with no
// camera attached.
//
// URIs: kinfilter-test://<name>[?frames=N][&color=0|1][&fps=F][&base_mm=B][&skip_every=K]
//                             [&color_file=IMAGE.ppm&depth_file=DEPTH.pgm][&registration=0|1]
//                             [&mirror=0|1|2].
// Enumerated: kinfilter-test://camera (endless, with colour, 30 fps). `frames=N` stops each
// stream after N frames; `skip_every=K` never delivers the frames whose index is a multiple of K
// (as OpenNI2 loses a frame that the next one replaced before it was read).
// Frame n (n = 1, 2, ...) of a stream, pixel (x, y):
//   depth  = B + x + 40 y + 7 n  millimetres (ONI_PIXEL_FORMAT_DEPTH_1_MM), B = 500 by default
//   colour = (4 x, 8 y, n mod 256) RGB888
//   timestamp = n * floor(1e6 / fps) microseconds
// Horizontal FOV 1.0 rad, vertical 0.75 rad. Modes: 32x24 (default) and 64x48. A device with
// colour supports depth-to-colour registration (its frames are the same either way) unless
// `registration=0`. `mirror=1`: the streams start mirroring their images and stop when asked;
// `mirror=2`: they mirror and refuse to stop (the images themselves are the same either way).
// With `color_file` and `depth_file` the device serves a scene instead: every frame's colour is
// that binary PPM (P6, 8 bits) and its depth that binary PGM (P5, 16 bits, millimetres), the
// depth registered to the colour (same size, pixel for pixel), in one mode of the files' size.
// Every stream reports stride and cropping: OpenNI2's file player drops frames of streams that
// do not, and its recorder stores them.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <new>
#include <string>
#include <thread>
#include <vector>

#include <OniCTypes.h>
// The driver API's export macro uses these two allocation macros, which the headers leave to
// the driver.
#define XN_NEW(type, arg) new (std::nothrow) type(arg)
#define XN_DELETE(p) delete (p)
#include <Driver/OniDriverAPI.h>

namespace {

constexpr const char* kScheme = "kinfilter-test://";
constexpr float kHorizontalFovRad = 1.0f;
constexpr float kVerticalFovRad = 0.75f;

struct Settings {
  int frames = -1;  // -1: endless
  bool color = true;
  int fps = 30;
  int base_mm = 500;
  int skip_every = 0;  // 0: none skipped
  bool registration = true;
  int mirror = 0;  // 0: never mirrors; 1: mirrors until told not to; 2: always mirrors
  std::string color_file;
  std::string depth_file;
};

// A scene served as every frame: registered colour and depth of one size.
struct Scene {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;
  std::vector<OniDepthPixel> depth_mm;
};

// Reads a binary PNM header ("P6" or "P5", width, height, maxval, one whitespace); 0 x 0 when
// the file is not such a file.
bool read_pnm_header(std::ifstream& in, const char* magic, int& width, int& height, int& maxval) {
  std::string m;
  in >> m >> width >> height >> maxval;
  in.get();
  return in && m == magic && width > 0 && height > 0;
}

// Empty (width 0) when either file is missing, malformed or of another size than the other:
// the device then has no scene and OpenNI2 reports the stream as failing to start.
Scene load_scene(const Settings& settings) {
  Scene scene;
  std::ifstream color(settings.color_file, std::ios::binary), depth(settings.depth_file, std::ios::binary);
  int cw = 0, ch = 0, cmax = 0, dw = 0, dh = 0, dmax = 0;
  if (!read_pnm_header(color, "P6", cw, ch, cmax) || cmax != 255) return {};
  if (!read_pnm_header(depth, "P5", dw, dh, dmax) || dmax != 65535 || dw != cw || dh != ch) return {};
  std::vector<uint8_t> rgb(static_cast<std::size_t>(cw) * ch * 3);
  std::vector<uint8_t> be(static_cast<std::size_t>(dw) * dh * 2);
  if (!color.read(reinterpret_cast<char*>(rgb.data()), static_cast<std::streamsize>(rgb.size())) ||
      !depth.read(reinterpret_cast<char*>(be.data()), static_cast<std::streamsize>(be.size()))) {
    return {};
  }
  scene.width = cw;
  scene.height = ch;
  scene.rgb = std::move(rgb);
  scene.depth_mm.resize(static_cast<std::size_t>(dw) * dh);
  for (std::size_t i = 0; i < scene.depth_mm.size(); ++i) {
    scene.depth_mm[i] = static_cast<OniDepthPixel>((be[2 * i] << 8) | be[2 * i + 1]);  // PGM is big-endian
  }
  return scene;
}

Settings parse(const std::string& uri) {
  Settings s;
  const auto q = uri.find('?');
  if (q == std::string::npos) return s;
  std::string rest = uri.substr(q + 1);
  while (!rest.empty()) {
    const auto amp = rest.find('&');
    const std::string item = rest.substr(0, amp);
    rest = amp == std::string::npos ? "" : rest.substr(amp + 1);
    const auto eq = item.find('=');
    if (eq == std::string::npos) continue;
    const std::string key = item.substr(0, eq);
    const int value = std::atoi(item.c_str() + eq + 1);
    if (key == "color_file") s.color_file = item.substr(eq + 1);
    if (key == "depth_file") s.depth_file = item.substr(eq + 1);
    if (key == "frames") s.frames = value;
    if (key == "color") s.color = value != 0;
    if (key == "fps" && value > 0) s.fps = value;
    if (key == "base_mm") s.base_mm = value;
    if (key == "skip_every" && value > 0) s.skip_every = value;
    if (key == "registration") s.registration = value != 0;
    if (key == "mirror") s.mirror = value;
  }
  return s;
}

class TestStream : public oni::driver::StreamBase {
 public:
  TestStream(OniSensorType sensor, const Settings& settings, const Scene* scene)
      : sensor_(sensor), settings_(settings), scene_(scene), mirroring_(settings.mirror != 0) {
    mode_.pixelFormat = sensor == ONI_SENSOR_DEPTH ? ONI_PIXEL_FORMAT_DEPTH_1_MM : ONI_PIXEL_FORMAT_RGB888;
    mode_.resolutionX = scene ? scene->width : 32;
    mode_.resolutionY = scene ? scene->height : 24;
    mode_.fps = settings.fps;
  }
  ~TestStream() override { stop(); }

  OniStatus start() override {
    stop();
    stopping_ = false;
    worker_ = std::thread([this] { produce(); });
    return ONI_STATUS_OK;
  }

  void stop() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
    }
    wake_.notify_all();
    if (worker_.joinable()) worker_.join();
  }

  int bytes_per_pixel() const { return sensor_ == ONI_SENSOR_DEPTH ? 2 : 3; }

  OniBool isPropertySupported(int id) override {
    switch (id) {
      case ONI_STREAM_PROPERTY_VIDEO_MODE:
      case ONI_STREAM_PROPERTY_CROPPING:
      case ONI_STREAM_PROPERTY_STRIDE:
      case ONI_STREAM_PROPERTY_MIRRORING:
      case ONI_STREAM_PROPERTY_HORIZONTAL_FOV:
      case ONI_STREAM_PROPERTY_VERTICAL_FOV:
        return TRUE;
      case ONI_STREAM_PROPERTY_MAX_VALUE:
      case ONI_STREAM_PROPERTY_MIN_VALUE:
        return sensor_ == ONI_SENSOR_DEPTH;
    }
    return FALSE;
  }

  OniStatus getProperty(int id, void* data, int* size) override {
    switch (id) {
      case ONI_STREAM_PROPERTY_VIDEO_MODE: return put(mode_, data, size);
      case ONI_STREAM_PROPERTY_CROPPING: {
        OniCropping c{};
        c.enabled = FALSE;
        c.width = mode_.resolutionX;
        c.height = mode_.resolutionY;
        return put(c, data, size);
      }
      case ONI_STREAM_PROPERTY_STRIDE: return put<int>(mode_.resolutionX * bytes_per_pixel(), data, size);
      case ONI_STREAM_PROPERTY_MIRRORING: return put<OniBool>(mirroring_ ? TRUE : FALSE, data, size);
      case ONI_STREAM_PROPERTY_HORIZONTAL_FOV: return put(kHorizontalFovRad, data, size);
      case ONI_STREAM_PROPERTY_VERTICAL_FOV: return put(kVerticalFovRad, data, size);
      case ONI_STREAM_PROPERTY_MAX_VALUE:
        if (sensor_ == ONI_SENSOR_DEPTH) return put<int>(10000, data, size);
        break;
      case ONI_STREAM_PROPERTY_MIN_VALUE:
        if (sensor_ == ONI_SENSOR_DEPTH) return put<int>(0, data, size);
        break;
    }
    return ONI_STATUS_NOT_SUPPORTED;
  }

  OniStatus setProperty(int id, const void* data, int size) override {
    if (id == ONI_STREAM_PROPERTY_VIDEO_MODE && size == sizeof(OniVideoMode)) {
      const auto* m = static_cast<const OniVideoMode*>(data);
      const bool known = scene_ ? m->resolutionX == scene_->width && m->resolutionY == scene_->height
                                : (m->resolutionX == 32 && m->resolutionY == 24) ||
                                      (m->resolutionX == 64 && m->resolutionY == 48);
      if (!known || m->pixelFormat != mode_.pixelFormat) return ONI_STATUS_BAD_PARAMETER;
      mode_ = *m;
      return ONI_STATUS_OK;
    }
    if (id == ONI_STREAM_PROPERTY_CROPPING && size == sizeof(OniCropping)) {
      return static_cast<const OniCropping*>(data)->enabled ? ONI_STATUS_NOT_SUPPORTED : ONI_STATUS_OK;
    }
    if (id == ONI_STREAM_PROPERTY_MIRRORING && size == sizeof(OniBool)) {
      const bool wanted = *static_cast<const OniBool*>(data) != FALSE;
      if (settings_.mirror == 2 && !wanted) return ONI_STATUS_NOT_SUPPORTED;
      mirroring_ = wanted;
      return ONI_STATUS_OK;
    }
    return ONI_STATUS_NOT_SUPPORTED;
  }

  void notifyAllProperties() override {}

 private:
  template <typename T>
  static OniStatus put(const T& value, void* data, int* size) {
    if (*size < static_cast<int>(sizeof(T))) return ONI_STATUS_BAD_PARAMETER;
    std::memcpy(data, &value, sizeof(T));
    *size = sizeof(T);
    return ONI_STATUS_OK;
  }

  void produce() {
    const auto period = std::chrono::microseconds(1000000 / settings_.fps);
    auto next = std::chrono::steady_clock::now();
    for (int n = 1; settings_.frames < 0 || n <= settings_.frames; ++n) {
      next += period;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        if (wake_.wait_until(lock, next, [this] { return stopping_; })) return;
      }
      if (settings_.skip_every > 0 && n % settings_.skip_every == 0) continue;
      OniFrame* frame = getServices().acquireFrame();
      if (!frame) return;
      const int w = mode_.resolutionX, h = mode_.resolutionY;
      frame->sensorType = sensor_;
      frame->frameIndex = n;
      frame->timestamp = static_cast<uint64_t>(n) * static_cast<uint64_t>(period.count());
      frame->videoMode = mode_;
      frame->width = w;
      frame->height = h;
      frame->croppingEnabled = FALSE;
      frame->cropOriginX = 0;
      frame->cropOriginY = 0;
      frame->stride = w * bytes_per_pixel();
      frame->dataSize = w * h * bytes_per_pixel();
      if (scene_) {
        if (sensor_ == ONI_SENSOR_DEPTH) {
          std::memcpy(frame->data, scene_->depth_mm.data(), scene_->depth_mm.size() * sizeof(OniDepthPixel));
        } else {
          std::memcpy(frame->data, scene_->rgb.data(), scene_->rgb.size());
        }
      } else if (sensor_ == ONI_SENSOR_DEPTH) {
        auto* d = static_cast<OniDepthPixel*>(frame->data);
        for (int y = 0; y < h; ++y)
          for (int x = 0; x < w; ++x)
            d[y * w + x] = static_cast<OniDepthPixel>(settings_.base_mm + x + 40 * y + 7 * n);
      } else {
        auto* c = static_cast<OniRGB888Pixel*>(frame->data);
        for (int y = 0; y < h; ++y)
          for (int x = 0; x < w; ++x) c[y * w + x] = {static_cast<uint8_t>(4 * x), static_cast<uint8_t>(8 * y), static_cast<uint8_t>(n % 256)};
      }
      raiseNewFrame(frame);
      getServices().releaseFrame(frame);
    }
  }

  OniSensorType sensor_;
  Settings settings_;
  const Scene* scene_;  // the device's; null: the frames of known values
  OniVideoMode mode_{};
  bool mirroring_;
  std::thread worker_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
};

class TestDevice : public oni::driver::DeviceBase {
 public:
  explicit TestDevice(const Settings& settings) : settings_(settings) {
    if (!settings.color_file.empty() || !settings.depth_file.empty()) {
      scene_ = load_scene(settings);
      const int w = scene_.width, h = scene_.height;
      depth_modes_[0] = {ONI_PIXEL_FORMAT_DEPTH_1_MM, w, h, settings.fps};
      color_modes_[0] = {ONI_PIXEL_FORMAT_RGB888, w, h, settings.fps};
      sensors_[0] = {ONI_SENSOR_DEPTH, 1, depth_modes_};
      sensors_[1] = {ONI_SENSOR_COLOR, 1, color_modes_};
      return;
    }
    const OniVideoMode small{ONI_PIXEL_FORMAT_DEPTH_1_MM, 32, 24, settings.fps};
    const OniVideoMode large{ONI_PIXEL_FORMAT_DEPTH_1_MM, 64, 48, settings.fps};
    depth_modes_[0] = small;
    depth_modes_[1] = large;
    color_modes_[0] = {ONI_PIXEL_FORMAT_RGB888, 32, 24, settings.fps};
    color_modes_[1] = {ONI_PIXEL_FORMAT_RGB888, 64, 48, settings.fps};
    sensors_[0] = {ONI_SENSOR_DEPTH, 2, depth_modes_};
    sensors_[1] = {ONI_SENSOR_COLOR, 2, color_modes_};
  }

  OniStatus getSensorInfoList(OniSensorInfo** infos, int* count) override {
    *infos = sensors_;
    *count = settings_.color ? 2 : 1;
    return ONI_STATUS_OK;
  }

  oni::driver::StreamBase* createStream(OniSensorType sensor) override {
    const bool scene_requested = !settings_.color_file.empty() || !settings_.depth_file.empty();
    if (scene_requested && scene_.width == 0) return nullptr;  // unreadable scene files
    if (sensor == ONI_SENSOR_DEPTH || (sensor == ONI_SENSOR_COLOR && settings_.color)) {
      return new (std::nothrow) TestStream(sensor, settings_, scene_requested ? &scene_ : nullptr);
    }
    return nullptr;
  }

  void destroyStream(oni::driver::StreamBase* stream) override { delete stream; }

  OniBool isImageRegistrationModeSupported(OniImageRegistrationMode mode) override {
    return mode == ONI_IMAGE_REGISTRATION_OFF ||
           (mode == ONI_IMAGE_REGISTRATION_DEPTH_TO_COLOR && settings_.color && settings_.registration);
  }

  OniBool isPropertySupported(int id) override { return id == ONI_DEVICE_PROPERTY_IMAGE_REGISTRATION; }

  OniStatus getProperty(int id, void* data, int* size) override {
    if (id != ONI_DEVICE_PROPERTY_IMAGE_REGISTRATION || *size < static_cast<int>(sizeof(registration_))) {
      return ONI_STATUS_NOT_SUPPORTED;
    }
    std::memcpy(data, &registration_, sizeof(registration_));
    *size = sizeof(registration_);
    return ONI_STATUS_OK;
  }

  OniStatus setProperty(int id, const void* data, int size) override {
    if (id != ONI_DEVICE_PROPERTY_IMAGE_REGISTRATION || size != static_cast<int>(sizeof(registration_))) {
      return ONI_STATUS_NOT_SUPPORTED;
    }
    OniImageRegistrationMode mode;
    std::memcpy(&mode, data, sizeof(mode));
    if (!isImageRegistrationModeSupported(mode)) return ONI_STATUS_NOT_SUPPORTED;
    registration_ = mode;
    return ONI_STATUS_OK;
  }

 private:
  Settings settings_;
  Scene scene_;
  OniImageRegistrationMode registration_ = ONI_IMAGE_REGISTRATION_OFF;
  OniVideoMode depth_modes_[2];
  OniVideoMode color_modes_[2];
  OniSensorInfo sensors_[2];
};

class TestDriver : public oni::driver::DriverBase {
 public:
  explicit TestDriver(OniDriverServices* services) : DriverBase(services) {}

  OniStatus initialize(oni::driver::DeviceConnectedCallback connected,
                       oni::driver::DeviceDisconnectedCallback disconnected,
                       oni::driver::DeviceStateChangedCallback state_changed, void* cookie) override {
    const OniStatus status = DriverBase::initialize(connected, disconnected, state_changed, cookie);
    if (status == ONI_STATUS_OK) announce(std::string(kScheme) + "camera");
    return status;
  }

  OniStatus tryDevice(const char* uri) override {
    if (std::strncmp(uri, kScheme, std::strlen(kScheme)) != 0) return ONI_STATUS_ERROR;
    announce(uri);
    return ONI_STATUS_OK;
  }

  oni::driver::DeviceBase* deviceOpen(const char* uri, const char*) override {
    if (std::strncmp(uri, kScheme, std::strlen(kScheme)) != 0) return nullptr;
    return new (std::nothrow) TestDevice(parse(uri));
  }

  void deviceClose(oni::driver::DeviceBase* device) override { delete device; }
  void shutdown() override {}

 private:
  void announce(const std::string& uri) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (announced_.count(uri)) return;
    OniDeviceInfo& info = announced_[uri];
    std::strncpy(info.uri, uri.c_str(), ONI_MAX_STR - 1);
    std::strncpy(info.vendor, "kinfilter", ONI_MAX_STR - 1);
    std::strncpy(info.name, "test device", ONI_MAX_STR - 1);
    deviceConnected(&info);
  }

  std::mutex mutex_;
  std::map<std::string, OniDeviceInfo> announced_;  // OpenNI2 keeps the pointers
};

}  // namespace

ONI_EXPORT_DRIVER(TestDriver)
