// A capture session: the capture thread that reads the sensor, pairs each depth frame with its
// colour frame and skeletons, and hands frames over through a bounded queue. The device itself
// is a Sensor (capture_sensor.hpp), so nothing here knows OpenNI2.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <sstream>
#include <thread>

#include "capture_sensor.hpp"
#include "kinfilter/capture.hpp"

namespace kinfilter::capture {

namespace {

// Poll slice of the capture thread: how late it notices stop(). Not a synchronisation sleep: a
// wait on the sensor returns as soon as a frame arrives.
constexpr int kWaitSliceMs = 50;
// How long a depth frame waits for its skeletons: three frames at 30 fps. A tracker slower than
// that leaves the frame without skeletons rather than stalling the sensor.
constexpr double kSkeletonWaitS = 0.1;

}  // namespace

struct Capture::Impl {
  // What the session was opened on, kept past close().
  std::string uri;
  bool file = false;
  CaptureOptions options;
  std::vector<StreamInfo> infos;
  bool registered = false;

  std::unique_ptr<Sensor> sensor;  // null once closed
  std::shared_ptr<SkeletonSource> skeletons;
  bool skeletons_attached = false;

  std::thread thread;
  std::atomic<bool> stop_requested{false};
  std::atomic<bool> started{false};  // read() may run on another thread than stop()

  mutable std::mutex mutex;
  mutable std::condition_variable changed;
  std::deque<Frame> queue;
  CaptureStats stats;
  bool ended = false;  // recording finished or capture stopped: no more frames will come
  std::string error;   // set by the capture thread on failure

  Sensor& open_sensor_or_throw(const char* call) const {
    if (!sensor) throw CaptureError(std::string(call) + ": the session on " + uri + " is closed");
    return *sensor;
  }

  void detach_skeletons() {
    if (skeletons_attached) skeletons->detach();
    skeletons_attached = false;
  }

  void finish(std::string failure) {
    std::lock_guard<std::mutex> lock(mutex);
    if (!failure.empty() && error.empty()) error = std::move(failure);
    ended = true;
    changed.notify_all();
  }

  void push(Frame&& frame) {
    std::lock_guard<std::mutex> lock(mutex);
    // Overflow policy: the consumer wants the newest poses, so the oldest frame goes.
    if (queue.size() >= options.queue_capacity) {
      queue.pop_front();
      ++stats.dropped;
    }
    queue.push_back(std::move(frame));
    ++stats.captured;
    changed.notify_all();
  }

  void run() {
    const int depth_frames = infos.front().frame_count;
    std::optional<ColorImage> latest_color;
    std::int64_t latest_color_index = -1;
    std::int64_t last_index = -1;
    std::int64_t seen = 0;
    // A recording's player may skip its last frames (one-frame stream buffer); after this long
    // with no frame, the file is over. Ten frame periods, at least one second.
    const int fps = std::max(1, infos.front().mode.fps_hz);
    const double idle_end_s = std::max(1.0, 10.0 / (fps * options.playback_speed));
    auto last_frame_at = std::chrono::steady_clock::now();
    try {
      while (!stop_requested.load()) {
        Arrival arrival = sensor->next(kWaitSliceMs);
        if (arrival.kind == Arrival::Kind::timed_out) {
          const double idle_s =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - last_frame_at).count();
          if (file && idle_s > idle_end_s) {
            if (depth_frames > 0 && last_index < depth_frames) {
              finish("recording " + uri + " ended after frame " + std::to_string(std::max<std::int64_t>(last_index, 0)) +
                     " of " + std::to_string(depth_frames) + ": the file is truncated or damaged");
              return;
            }
            break;
          }
          continue;
        }
        last_frame_at = std::chrono::steady_clock::now();
        if (arrival.kind == Arrival::Kind::color) {
          latest_color = std::move(arrival.color);
          latest_color_index = arrival.index;
          continue;
        }
        Frame frame;
        frame.index = arrival.index;
        frame.t_s = arrival.t_s;
        frame.depth = std::move(arrival.depth);
        frame.color = latest_color;
        if (last_index >= 0 && frame.index > last_index + 1) {
          std::lock_guard<std::mutex> lock(mutex);
          stats.skipped += static_cast<std::uint64_t>(frame.index - last_index - 1);
        }
        last_index = frame.index;
        if (skeletons) frame.skeletons = skeletons->skeletons_for(frame, kSkeletonWaitS);
        push(std::move(frame));
        ++seen;
        if (options.frame_limit > 0 && seen >= options.frame_limit) {
          sensor->stop_at_limit(last_index, latest_color_index, 2.0 / (fps * options.playback_speed));
          break;
        }
        if (file && depth_frames > 0 && (seen >= depth_frames || last_index >= depth_frames)) break;
      }
    } catch (const SensorError& e) {
      finish(e.what());
      return;
    } catch (const std::exception& e) {
      finish(std::string("capture from ") + uri + " failed: " + e.what());
      return;
    }
    finish("");
  }
};

Capture::Capture(const std::string& uri_or_path, const CaptureOptions& options)
    : impl_(std::make_unique<Impl>()) {
  options.validate();
  Impl& m = *impl_;
  m.options = options;
  m.sensor = open_sensor(uri_or_path, options);
  m.uri = m.sensor->uri();
  m.file = m.sensor->is_file();
  m.infos = m.sensor->streams();
  m.registered = m.sensor->depth_registered_to_color();
}

Capture::~Capture() {
  stop();
  impl_->sensor.reset();  // finishes its recording, closes its streams and device
}

const std::string& Capture::uri() const { return impl_->uri; }
bool Capture::is_recording_file() const { return impl_->file; }
const CaptureOptions& Capture::options() const { return impl_->options; }
const std::vector<StreamInfo>& Capture::streams() const { return impl_->infos; }
bool Capture::depth_registered_to_color() const { return impl_->registered; }

void Capture::set_skeleton_source(std::shared_ptr<SkeletonSource> source) {
  if (impl_->started) throw CaptureError("set_skeleton_source: the session has already started");
  impl_->skeletons = std::move(source);
}

void Capture::start() {
  Impl& m = *impl_;
  if (m.started) throw CaptureError("start: the session on " + m.uri + " has already been started");
  Sensor& sensor = m.open_sensor_or_throw("start");
  if (m.skeletons) {
    m.skeletons->attach(sensor.device());
    m.skeletons_attached = true;
  }
  try {
    sensor.start();
  } catch (...) {
    m.detach_skeletons();
    throw;
  }
  m.started = true;
  m.thread = std::thread([&m] { m.run(); });
}

void Capture::stop() {
  Impl& m = *impl_;
  if (!m.started) return;
  m.stop_requested = true;
  if (m.thread.joinable()) m.thread.join();
  if (m.sensor) m.sensor->stop();
  m.detach_skeletons();
  m.finish("");
}

bool Capture::running() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->started && !impl_->ended;
}

// GCC flags moving a Frame (which holds an optional ColorImage) into the returned optional as
// "may be used uninitialized": its known false positive on nested optionals (GCC bug 80635).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
std::optional<Frame> Capture::read(double timeout_s) {
  Impl& m = *impl_;
  const int ms = to_ms(timeout_s);
  if (!m.started) throw CaptureError("read: the session on " + m.uri + " has not been started");
  std::unique_lock<std::mutex> lock(m.mutex);
  m.changed.wait_for(lock, std::chrono::milliseconds(ms), [&] { return !m.queue.empty() || m.ended; });
  if (!m.queue.empty()) {
    Frame f = std::move(m.queue.front());
    m.queue.pop_front();
    ++m.stats.delivered;
    return f;
  }
  if (!m.error.empty()) throw CaptureError(m.error);
  if (m.ended) return std::nullopt;
  std::ostringstream s;
  s << "no frame from " << m.uri << " within " << timeout_s << " s";
  throw CaptureError(s.str());
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

bool Capture::wait_captured(std::uint64_t count, double timeout_s) const {
  const Impl& m = *impl_;
  const int ms = to_ms(timeout_s);
  std::unique_lock<std::mutex> lock(m.mutex);
  return m.changed.wait_for(lock, std::chrono::milliseconds(ms), [&] {
    return m.stats.captured >= count || m.ended;
  }) && m.stats.captured >= count;
}

CaptureStats Capture::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->stats;
}

Eigen::Vector3d Capture::depth_to_world_m(double x_px, double y_px, double depth_m) const {
  return impl_->open_sensor_or_throw("depth_to_world_m").depth_to_world_m(x_px, y_px, depth_m);
}

Eigen::Vector3d Capture::world_to_depth(const Eigen::Vector3d& p_m) const {
  return impl_->open_sensor_or_throw("world_to_depth").world_to_depth(p_m);
}

void Capture::start_recording(const std::string& path) {
  impl_->open_sensor_or_throw("start_recording").start_recording(path);
}

void Capture::stop_recording() {
  if (impl_->sensor) impl_->sensor->stop_recording();
}

}  // namespace kinfilter::capture
