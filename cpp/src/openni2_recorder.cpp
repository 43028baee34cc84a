// Recording a session's streams to an .oni file with OpenNI2's recorder.
#include "openni2_sensor.hpp"

namespace kinfilter::capture {

void OpenNI2Sensor::start_recording(const std::string& path) {
  if (recorder_) throw CaptureError("start_recording: already recording " + uri_);
  if (!ends_with_oni(path)) throw std::invalid_argument("path: expected a file name ending in .oni, got " + path);
  OniRecorderHandle rec = nullptr;
  if (a_->create_recorder(path.c_str(), &rec) != ONI_STATUS_OK || !rec) {
    throw CaptureError("cannot create the recording " + path + ": " + last_error(*a_));
  }
  for (auto& s : opened_) {
    if (a_->recorder_attach_stream(rec, s.handle, FALSE) != ONI_STATUS_OK) {
      a_->recorder_destroy(&rec);
      throw CaptureError("cannot record the " + sensor_name(s.info.sensor) + " stream of " + uri_ + " to " + path +
                         ": " + last_error(*a_));
    }
  }
  if (a_->recorder_start(rec) != ONI_STATUS_OK) {
    a_->recorder_destroy(&rec);
    throw CaptureError("cannot start recording to " + path + ": " + last_error(*a_));
  }
  recorder_ = rec;
}

void OpenNI2Sensor::stop_recording() {
  if (!recorder_) return;
  a_->recorder_stop(recorder_);
  a_->recorder_destroy(&recorder_);
  recorder_ = nullptr;
}

}  // namespace kinfilter::capture
