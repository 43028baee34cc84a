// The capture's parts that need no device: names, option checks, the depth stream's camera
// model, and record() / recording_info(), which are made of a Capture session.
#include "kinfilter/capture.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <sstream>

#include "capture_sensor.hpp"

namespace kinfilter::capture {

std::string sensor_name(SensorType sensor) {
  switch (sensor) {
    case SensorType::ir: return "ir";
    case SensorType::color: return "color";
    case SensorType::depth: return "depth";
  }
  return "unknown";
}

void CaptureOptions::validate() const {
  if (queue_capacity < 1) {
    throw std::invalid_argument("queue_capacity: expected at least 1, got " +
                                std::to_string(queue_capacity));
  }
  if (!(playback_speed > 0.0)) {
    std::ostringstream s;
    s << "playback_speed: expected > 0 (ratio of the recorded rate), got " << playback_speed;
    throw std::invalid_argument(s.str());
  }
  if (frame_limit < 0) {
    throw std::invalid_argument("frame_limit: expected >= 0 (0 = no limit), got " + std::to_string(frame_limit));
  }
  if (depth_width_px < 0 || depth_height_px < 0 || (depth_width_px == 0) != (depth_height_px == 0)) {
    throw std::invalid_argument("depth_width_px, depth_height_px: expected both 0 (the current mode) or both > 0, got " +
                                std::to_string(depth_width_px) + " x " + std::to_string(depth_height_px));
  }
}

DepthIntrinsics depth_intrinsics(const StreamInfo& stream) {
  if (stream.sensor != SensorType::depth) {
    throw CaptureError("depth_intrinsics: expected a depth stream, got the " + sensor_name(stream.sensor) + " stream");
  }
  if (!(stream.horizontal_fov_rad > 0.0 && stream.vertical_fov_rad > 0.0)) {
    throw CaptureError("depth_intrinsics: the depth stream reports no field of view (OpenNI2's "
                       "HORIZONTAL_FOV and VERTICAL_FOV properties), so its pixels have no rays");
  }
  try {
    return DepthIntrinsics::from_field_of_view(stream.mode.width_px, stream.mode.height_px,
                                               stream.horizontal_fov_rad, stream.vertical_fov_rad);
  } catch (const std::invalid_argument& e) {
    throw CaptureError(std::string("depth_intrinsics: the depth stream's mode or field of view: ") + e.what());
  }
}

bool ends_with_oni(const std::string& path) {
  if (path.size() < 4) return false;
  std::string tail = path.substr(path.size() - 4);
  std::transform(tail.begin(), tail.end(), tail.begin(), [](unsigned char c) { return std::tolower(c); });
  return tail == ".oni";
}

void check_not_a_folder(const std::string& uri_or_path) {
  std::error_code ignored;
  if (!uri_or_path.empty() && std::filesystem::is_directory(uri_or_path, ignored)) {
    throw CaptureError(uri_or_path + " is a folder; expected a .oni recording or a device URI");
  }
}

int to_ms(double timeout_s) {
  if (!(timeout_s >= 0.0)) {
    std::ostringstream s;
    s << "timeout_s: expected >= 0, got " << timeout_s;
    throw std::invalid_argument(s.str());
  }
  return static_cast<int>(std::min(timeout_s, 86400.0) * 1000.0 + 0.5);
}

int record(const std::string& uri, const std::string& path, int frame_count, double timeout_s,
           const CaptureOptions& options) {
  if (frame_count < 1) {
    throw std::invalid_argument("frame_count: expected at least 1, got " + std::to_string(frame_count));
  }
  to_ms(timeout_s);
  {
    CaptureOptions limited = options;
    limited.frame_limit = frame_count;
    Capture capture(uri, limited);
    // The recorder is attached before the streams start, so it sees their first frame.
    capture.start_recording(path);
    capture.start();
    for (int i = 0; i < frame_count; ++i) {
      if (!capture.read(timeout_s)) {
        throw CaptureError("record: " + capture.uri() + " ended after " + std::to_string(i) +
                           " of " + std::to_string(frame_count) + " frames");
      }
    }
    // Streams stop before the recorder, so it is not cut off in the middle of a frame.
    capture.stop();
    capture.stop_recording();
  }
  return recording_info(path).frame_count;
}

RecordingInfo recording_info(const std::string& path) {
  check_not_a_folder(path);
  if (!ends_with_oni(path)) throw std::invalid_argument("path: expected a file name ending in .oni, got " + path);
  CaptureOptions options;
  Capture capture(path, options);
  RecordingInfo out;
  out.streams = capture.streams();
  const StreamInfo& first = out.streams.front();
  out.frame_count = std::max(0, first.frame_count);
  out.nominal_duration_s = first.mode.fps_hz > 0 ? static_cast<double>(out.frame_count) / first.mode.fps_hz : 0.0;
  return out;
}

}  // namespace kinfilter::capture
