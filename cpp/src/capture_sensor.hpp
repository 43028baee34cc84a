#pragma once
// Private to the capture: the seam between a session (capture_session.cpp: its thread, frame
// queue and skeleton pairing, which know nothing of OpenNI2) and the device it reads
// (openni2_sensor.cpp, over OpenNI2's C API). A build without OpenNI2's headers has no Sensor;
// capture_without_openni2.cpp's open_sensor() says so, and a session never exists there.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "kinfilter/capture.hpp"

namespace kinfilter::capture {

/// A failure of the device whose message is whole as it is (no "capture from ..." prefix).
class SensorError : public CaptureError {
 public:
  using CaptureError::CaptureError;
};

/// What one wait on the device's streams gave.
struct Arrival {
  enum class Kind { timed_out, depth, color };
  Kind kind = Kind::timed_out;
  /// The device's frame index and timestamp (depth and colour).
  std::int64_t index = 0;
  double t_s = 0.0;
  DepthImage depth;                // kind == depth
  std::optional<ColorImage> color;  // kind == color; nullopt when it is not RGB
};

/// An opened device or recording: its streams, depth first, open from construction to
/// destruction (which stops any recording and closes the streams and the device).
class Sensor {
 public:
  virtual ~Sensor() = default;
  virtual const std::string& uri() const = 0;
  virtual bool is_file() const = 0;
  virtual const std::vector<StreamInfo>& streams() const = 0;
  virtual bool depth_registered_to_color() const = 0;
  /// The device as a tracker on it takes it (NiTE2).
  virtual OpenNI2Device& device() = 0;

  /// Starts every stream, or none (throws CaptureError).
  virtual void start() = 0;
  virtual void stop() = 0;
  /// Waits up to `timeout_ms` for a frame of any stream. Throws SensorError when the wait or
  /// the read fails.
  virtual Arrival next(int timeout_ms) = 0;
  /// At a frame limit: depth stops at once, so that a recorder gets no further depth frame;
  /// colour runs until it has caught up with `depth_index` (at most `catch_up_s`), so a
  /// recording ends on a complete pair.
  virtual void stop_at_limit(std::int64_t depth_index, std::int64_t color_index, double catch_up_s) = 0;

  virtual Eigen::Vector3d depth_to_world_m(double x_px, double y_px, double depth_m) const = 0;
  virtual Eigen::Vector3d world_to_depth(const Eigen::Vector3d& p_m) const = 0;

  virtual void start_recording(const std::string& path) = 0;
  virtual void stop_recording() = 0;
};

/// Opens `uri_or_path` as Capture's constructor documents; `options` are valid.
std::unique_ptr<Sensor> open_sensor(const std::string& uri_or_path, const CaptureOptions& options);

// Checks shared by the session, the sensor and record() (capture.cpp).
bool ends_with_oni(const std::string& path);
/// OpenNI2 takes a folder for a device URI ("no OpenNI2 device") or, named *.oni, for a
/// damaged recording; this says what it is instead.
void check_not_a_folder(const std::string& uri_or_path);
/// `timeout_s` as whole milliseconds; std::invalid_argument naming timeout_s when negative.
int to_ms(double timeout_s);

}  // namespace kinfilter::capture
