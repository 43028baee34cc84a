#pragma once
// Private to the capture: a Sensor over OpenNI2's C API. Stream set-up and frame reading are in
// openni2_sensor.cpp, the recorder in openni2_recorder.cpp.
#include <OniCAPI.h>

#include <string>
#include <vector>

#include "capture_sensor.hpp"
#include "openni2_api.hpp"
#include "openni2_device.hpp"

namespace kinfilter::capture {

class OpenNI2Sensor final : public Sensor {
 public:
  OpenNI2Sensor(const std::string& uri_or_path, const CaptureOptions& options);
  ~OpenNI2Sensor() override;
  OpenNI2Sensor(const OpenNI2Sensor&) = delete;
  OpenNI2Sensor& operator=(const OpenNI2Sensor&) = delete;

  const std::string& uri() const override { return uri_; }
  bool is_file() const override { return file_; }
  const std::vector<StreamInfo>& streams() const override { return infos_; }
  bool depth_registered_to_color() const override { return registered_; }
  OpenNI2Device& device() override { return device_object_; }

  void start() override;
  void stop() override;
  Arrival next(int timeout_ms) override;
  void stop_at_limit(std::int64_t depth_index, std::int64_t color_index, double catch_up_s) override;

  Eigen::Vector3d depth_to_world_m(double x_px, double y_px, double depth_m) const override;
  Eigen::Vector3d world_to_depth(const Eigen::Vector3d& p_m) const override;

  void start_recording(const std::string& path) override;
  void stop_recording() override;

 private:
  struct OpenedStream {
    OniStreamHandle handle = nullptr;
    StreamInfo info;
  };

  void open_stream(OniSensorType type, SensorType sensor);
  void select_mode(OniStreamHandle stream, const OniSensorInfo& sensor_info);
  void refuse_mirroring(OniStreamHandle stream, SensorType sensor);
  void register_depth_to_color();
  void close_all();
  double depth_unit_m() const;

  const OpenNI2Api* a_ = nullptr;
  std::string uri_;
  bool file_ = false;
  CaptureOptions options_;
  int file_descriptor_ = -1;  // recordings: what names the file to OpenNI2 (see the constructor)
  OniDeviceHandle device_ = nullptr;
  // The device as a tracker on it takes it (NiTE2), and the playback control it points to.
  OpenNI2Device device_object_;
  OpenNI2Device::PlaybackControl playback_control_;
  std::vector<OpenedStream> opened_;  // depth first
  std::vector<OniStreamHandle> handles_;  // the same streams, as oniWaitForAnyStream takes them
  std::vector<StreamInfo> infos_;
  bool registered_ = false;
  OniRecorderHandle recorder_ = nullptr;
};

}  // namespace kinfilter::capture
