// A session's device over OpenNI2's C API: opening a device or recording and its streams, and
// reading their frames.
#include "openni2_sensor.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>

// For openni::Device's size only: none of OpenNI.h's inline functions is called (they would need
// libOpenNI2 at link time).
#include <OpenNI.h>

static_assert(sizeof(kinfilter::capture::OpenNI2Device) == sizeof(openni::Device),
              "OpenNI2Device must be an openni::Device to NiTE2: at least its size must agree");

namespace kinfilter::capture {

namespace {

std::string pixel_format_name(OniPixelFormat f) {
  switch (f) {
    case ONI_PIXEL_FORMAT_DEPTH_1_MM: return "depth_1_mm";
    case ONI_PIXEL_FORMAT_DEPTH_100_UM: return "depth_100_um";
    case ONI_PIXEL_FORMAT_SHIFT_9_2: return "shift_9_2";
    case ONI_PIXEL_FORMAT_SHIFT_9_3: return "shift_9_3";
    case ONI_PIXEL_FORMAT_RGB888: return "rgb888";
    case ONI_PIXEL_FORMAT_YUV422: return "yuv422";
    case ONI_PIXEL_FORMAT_GRAY8: return "gray8";
    case ONI_PIXEL_FORMAT_GRAY16: return "gray16";
    case ONI_PIXEL_FORMAT_JPEG: return "jpeg";
    case ONI_PIXEL_FORMAT_YUYV: return "yuyv";
  }
  return "format_" + std::to_string(static_cast<int>(f));
}

VideoMode to_mode(const OniVideoMode& m) {
  return {m.resolutionX, m.resolutionY, m.fps, pixel_format_name(m.pixelFormat)};
}

// Poll slice of stop_at_limit's catch-up: how late it notices its deadline.
constexpr int kWaitSliceMs = 50;

void copy_depth(const OniFrame& f, DepthImage& out) {
  out.width_px = f.width;
  out.height_px = f.height;
  out.depth_unit_m = f.videoMode.pixelFormat == ONI_PIXEL_FORMAT_DEPTH_100_UM ? 1e-4 : 1e-3;
  out.depth.resize(static_cast<std::size_t>(f.width) * f.height);
  const int stride = f.stride > 0 ? f.stride : f.width * 2;
  for (int y = 0; y < f.height; ++y) {
    std::memcpy(out.depth.data() + static_cast<std::size_t>(y) * f.width,
                static_cast<const std::uint8_t*>(f.data) + static_cast<std::size_t>(y) * stride,
                static_cast<std::size_t>(f.width) * 2);
  }
}

std::optional<ColorImage> copy_color(const OniFrame& f) {
  if (f.videoMode.pixelFormat != ONI_PIXEL_FORMAT_RGB888) return std::nullopt;
  ColorImage out;
  out.width_px = f.width;
  out.height_px = f.height;
  out.rgb.resize(static_cast<std::size_t>(f.width) * f.height * 3);
  const int row = f.width * 3;
  const int stride = f.stride > 0 ? f.stride : row;
  for (int y = 0; y < f.height; ++y) {
    std::memcpy(out.rgb.data() + static_cast<std::size_t>(y) * row,
                static_cast<const std::uint8_t*>(f.data) + static_cast<std::size_t>(y) * stride, row);
  }
  return out;
}

}  // namespace

std::unique_ptr<Sensor> open_sensor(const std::string& uri_or_path, const CaptureOptions& options) {
  return std::make_unique<OpenNI2Sensor>(uri_or_path, options);
}

OpenNI2Sensor::OpenNI2Sensor(const std::string& uri_or_path, const CaptureOptions& options)
    : a_(&openni2_api()), file_(ends_with_oni(uri_or_path)), options_(options) {
  check_not_a_folder(uri_or_path);
  if (uri_or_path.empty()) {
    const auto devices = list_devices();
    if (devices.empty()) throw CaptureError("no OpenNI2 device is attached");
    uri_ = devices.front().uri;
  } else {
    uri_ = uri_or_path;
  }
  std::string device_uri = uri_;
  if (file_) {
    // OpenNI2 keeps one device per URI for all the handles open on it, so a session on a file
    // that an earlier session still holds would take over that one's player where it stands
    // (after the file's end: nowhere). Each session opens its file under a name of its own: the
    // /proc path of a descriptor it holds on the file until its device is closed. The name is
    // used again only once that descriptor is closed, when OpenNI2 has closed its player too.
    file_descriptor_ = ::open(uri_.c_str(), O_RDONLY | O_CLOEXEC);
    // OpenNI2's file driver reports a missing file only as a generic failure; say which.
    if (file_descriptor_ < 0) throw CaptureError("recording " + uri_ + " cannot be opened: " + std::strerror(errno));
    device_uri = "/proc/self/fd/" + std::to_string(file_descriptor_);
  }
  if (a_->device_open(device_uri.c_str(), &device_) != ONI_STATUS_OK) {
    device_ = nullptr;
    // OpenNI2's account names the file as OpenNI2 was given it; the user gave its path.
    std::string detail = last_error(*a_);
    for (auto at = detail.find(device_uri); file_ && at != std::string::npos; at = detail.find(device_uri)) {
      detail.replace(at, device_uri.size(), uri_);
    }
    close_all();
    throw CaptureError((file_ ? "recording " + uri_ + " is not a readable .oni file: "
                              : "no OpenNI2 device at " + uri_ + ": ") +
                       detail);
  }
  try {
    // As openni::Device fills itself for a handle it does not own (OpenNI.h, Device::_setHandle).
    device_object_.handle = device_;
    if (a_->device_get_info(device_, &device_object_.info) != ONI_STATUS_OK) {
      throw CaptureError("OpenNI2 gives no device information for " + uri_ + ": " + last_error(*a_));
    }
    if (file_) {
      playback_control_.device = &device_object_;
      device_object_.playback_control = &playback_control_;
      const OniBool repeat = FALSE;
      a_->device_set_property(device_, ONI_DEVICE_PROPERTY_PLAYBACK_REPEAT_ENABLED, &repeat, sizeof(repeat));
      const float speed = static_cast<float>(options_.playback_speed);
      a_->device_set_property(device_, ONI_DEVICE_PROPERTY_PLAYBACK_SPEED, &speed, sizeof(speed));
    }
    open_stream(ONI_SENSOR_DEPTH, SensorType::depth);
    if (opened_.empty()) throw CaptureError(uri_ + " has no depth stream");
    if (options_.color) open_stream(ONI_SENSOR_COLOR, SensorType::color);
    for (const auto& s : opened_) {
      infos_.push_back(s.info);
      handles_.push_back(s.handle);
    }
    register_depth_to_color();
  } catch (...) {
    close_all();
    throw;
  }
}

OpenNI2Sensor::~OpenNI2Sensor() {
  stop_recording();
  close_all();
}

void OpenNI2Sensor::open_stream(OniSensorType type, SensorType sensor) {
  const OniSensorInfo* sensor_info = a_->device_get_sensor_info(device_, type);
  if (!sensor_info) return;
  OpenedStream s;
  if (a_->device_create_stream(device_, type, &s.handle) != ONI_STATUS_OK) {
    throw CaptureError("cannot create the " + sensor_name(sensor) + " stream of " + uri_ + ": " + last_error(*a_));
  }
  s.info.sensor = sensor;
  for (int i = 0; i < sensor_info->numSupportedVideoModes; ++i) {
    s.info.supported_modes.push_back(to_mode(sensor_info->pSupportedVideoModes[i]));
  }
  if (sensor == SensorType::depth && options_.depth_width_px > 0 && !file_) select_mode(s.handle, *sensor_info);
  refuse_mirroring(s.handle, sensor);
  OniVideoMode mode{};
  int size = sizeof(mode);
  if (a_->stream_get_property(s.handle, ONI_STREAM_PROPERTY_VIDEO_MODE, &mode, &size) == ONI_STATUS_OK) {
    s.info.mode = to_mode(mode);
  }
  float fov = 0.0f;
  size = sizeof(fov);
  if (a_->stream_get_property(s.handle, ONI_STREAM_PROPERTY_HORIZONTAL_FOV, &fov, &size) == ONI_STATUS_OK) {
    s.info.horizontal_fov_rad = fov;
  }
  size = sizeof(fov);
  if (a_->stream_get_property(s.handle, ONI_STREAM_PROPERTY_VERTICAL_FOV, &fov, &size) == ONI_STATUS_OK) {
    s.info.vertical_fov_rad = fov;
  }
  if (file_) {
    int frames = 0;
    size = sizeof(frames);
    if (a_->stream_get_property(s.handle, ONI_STREAM_PROPERTY_NUMBER_OF_FRAMES, &frames, &size) == ONI_STATUS_OK) {
      s.info.frame_count = frames;
    }
  }
  opened_.push_back(s);
}

// A mirrored image shows the performer's mirror image, whose left the tracker labels right: the
// skeleton is then a left-handed body, which the filter's right-handed model cannot fit (its
// forward would point out of the back). A live device is asked to stop mirroring; a device that
// will not, or a recording made mirrored, is refused.
void OpenNI2Sensor::refuse_mirroring(OniStreamHandle stream, SensorType sensor) {
  if (!file_) {
    const OniBool off = FALSE;
    a_->stream_set_property(stream, ONI_STREAM_PROPERTY_MIRRORING, &off, sizeof(off));  // judged by the read below
  }
  OniBool mirrored = FALSE;
  int size = sizeof(mirrored);
  if (a_->stream_get_property(stream, ONI_STREAM_PROPERTY_MIRRORING, &mirrored, &size) != ONI_STATUS_OK) return;
  if (mirrored == FALSE) return;
  a_->stream_destroy(stream);
  throw CaptureError("the " + sensor_name(sensor) + " stream of " + uri_ +
                     (file_ ? " was recorded mirrored" : " mirrors its images and will not stop") +
                     ": a mirrored image gives a mirror-image body, which the filter's model would fit wrongly; record or capture "
                     "with mirroring off");
}

void OpenNI2Sensor::select_mode(OniStreamHandle stream, const OniSensorInfo& sensor_info) {
  std::string known;
  for (int i = 0; i < sensor_info.numSupportedVideoModes; ++i) {
    const OniVideoMode& mode = sensor_info.pSupportedVideoModes[i];
    if (mode.resolutionX == options_.depth_width_px && mode.resolutionY == options_.depth_height_px) {
      if (a_->stream_set_property(stream, ONI_STREAM_PROPERTY_VIDEO_MODE, &mode, sizeof(mode)) != ONI_STATUS_OK) {
        a_->stream_destroy(stream);
        throw CaptureError("the depth stream of " + uri_ + " refused its mode " + std::to_string(mode.resolutionX) +
                           "x" + std::to_string(mode.resolutionY) + ": " + last_error(*a_));
      }
      return;
    }
    known += (known.empty() ? "" : ", ") + std::to_string(mode.resolutionX) + "x" + std::to_string(mode.resolutionY);
  }
  a_->stream_destroy(stream);
  throw CaptureError("the depth stream of " + uri_ + " has no " + std::to_string(options_.depth_width_px) + "x" +
                     std::to_string(options_.depth_height_px) + " mode; it has " + known);
}

// A tracker on the colour image (kinfilter.mediapipe_source) reads each landmark's depth at the
// same pixel of the depth map, so a live device with colour is asked to register its depth to
// the colour camera where it can. A recording is as it was recorded: its player is asked.
void OpenNI2Sensor::register_depth_to_color() {
  if (opened_.size() < 2) return;
  OniImageRegistrationMode mode = ONI_IMAGE_REGISTRATION_DEPTH_TO_COLOR;
  if (!file_) {
    registered_ = a_->is_image_registration_supported(device_, mode) &&
                  a_->device_set_property(device_, ONI_DEVICE_PROPERTY_IMAGE_REGISTRATION, &mode, sizeof(mode)) ==
                      ONI_STATUS_OK;
    return;
  }
  int size = sizeof(mode);
  registered_ = a_->device_get_property(device_, ONI_DEVICE_PROPERTY_IMAGE_REGISTRATION, &mode, &size) ==
                    ONI_STATUS_OK &&
                mode == ONI_IMAGE_REGISTRATION_DEPTH_TO_COLOR;
}

void OpenNI2Sensor::close_all() {
  for (auto& s : opened_) {
    if (s.handle) a_->stream_destroy(s.handle);
  }
  opened_.clear();
  handles_.clear();
  if (device_) a_->device_close(device_);
  device_ = nullptr;
  if (file_descriptor_ >= 0) ::close(file_descriptor_);
  file_descriptor_ = -1;
}

void OpenNI2Sensor::start() {
  for (auto& s : opened_) {
    if (a_->stream_start(s.handle) != ONI_STATUS_OK) {
      for (auto& t : opened_) {
        if (&t == &s) break;
        a_->stream_stop(t.handle);
      }
      throw CaptureError("cannot start the " + sensor_name(s.info.sensor) + " stream of " + uri_ + ": " +
                         last_error(*a_));
    }
  }
}

void OpenNI2Sensor::stop() {
  for (auto& s : opened_) a_->stream_stop(s.handle);
}

Arrival OpenNI2Sensor::next(int timeout_ms) {
  Arrival out;
  int which = -1;
  const OniStatus waited = a_->wait_for_any_stream(handles_.data(), static_cast<int>(handles_.size()), &which,
                                                   timeout_ms);
  if (waited == ONI_STATUS_TIME_OUT) return out;
  if (waited != ONI_STATUS_OK || which < 0) {
    throw SensorError("waiting for frames from " + uri_ + " failed: " + last_error(*a_));
  }
  OniFrame* raw = nullptr;
  if (a_->stream_read_frame(handles_[which], &raw) != ONI_STATUS_OK || !raw) {
    throw SensorError("reading a frame from " + uri_ + " failed: " + last_error(*a_));
  }
  out.index = raw->frameIndex;
  out.t_s = static_cast<double>(raw->timestamp) * 1e-6;  // OpenNI2 timestamps are in µs
  if (opened_[which].info.sensor == SensorType::depth) {
    out.kind = Arrival::Kind::depth;
    copy_depth(*raw, out.depth);
  } else {
    out.kind = Arrival::Kind::color;
    out.color = copy_color(*raw);
  }
  a_->frame_release(raw);
  return out;
}

void OpenNI2Sensor::stop_at_limit(std::int64_t depth_index, std::int64_t color_index, double catch_up_s) {
  a_->stream_stop(opened_.front().handle);
  std::vector<OniStreamHandle> others(handles_.begin() + 1, handles_.end());
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(catch_up_s);
  while (!others.empty() && color_index < depth_index && std::chrono::steady_clock::now() < deadline) {
    int which = -1;
    if (a_->wait_for_any_stream(others.data(), static_cast<int>(others.size()), &which, kWaitSliceMs) !=
            ONI_STATUS_OK ||
        which < 0) {
      continue;
    }
    OniFrame* raw = nullptr;
    if (a_->stream_read_frame(others[which], &raw) != ONI_STATUS_OK || !raw) break;
    color_index = raw->frameIndex;
    a_->frame_release(raw);
  }
  for (OniStreamHandle h : others) a_->stream_stop(h);
}

double OpenNI2Sensor::depth_unit_m() const {
  return infos_.front().mode.pixel_format == "depth_100_um" ? 1e-4 : 1e-3;
}

Eigen::Vector3d OpenNI2Sensor::depth_to_world_m(double x_px, double y_px, double depth_m) const {
  const double unit_m = depth_unit_m();
  float wx = 0, wy = 0, wz = 0;
  // The converter works in the stream's depth units; metres in and out here.
  if (a_->depth_to_world(opened_.front().handle, static_cast<float>(x_px), static_cast<float>(y_px),
                         static_cast<float>(depth_m / unit_m), &wx, &wy, &wz) != ONI_STATUS_OK) {
    throw CaptureError("OpenNI2's depth-to-world conversion failed on " + uri_ + ": " + last_error(*a_));
  }
  return {wx * unit_m, wy * unit_m, wz * unit_m};
}

Eigen::Vector3d OpenNI2Sensor::world_to_depth(const Eigen::Vector3d& p_m) const {
  const double unit_m = depth_unit_m();
  float dx = 0, dy = 0, dz = 0;
  if (a_->world_to_depth(opened_.front().handle, static_cast<float>(p_m.x() / unit_m),
                         static_cast<float>(p_m.y() / unit_m), static_cast<float>(p_m.z() / unit_m), &dx, &dy,
                         &dz) != ONI_STATUS_OK) {
    throw CaptureError("OpenNI2's world-to-depth conversion failed on " + uri_ + ": " + last_error(*a_));
  }
  return {dx, dy, dz * unit_m};
}

}  // namespace kinfilter::capture
