#pragma once
/// @file capture.hpp
/// Depth capture over the OpenNI2 C API (live devices and .oni recordings) and skeleton
/// sources, in a capture thread that runs beside the filter (paper Sec. 5.2.3: tracker and filter
/// in parallel at 30 fps). No OpenNI2 or NiTE2 type appears here: OpenNI2 and NiTE2 are loaded
/// at run time (dlopen), so a firmware build links neither.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "kinfilter/depth_check.hpp"
#include "kinfilter/skeleton.hpp"
#include "kinfilter/spline.hpp"

namespace kinfilter::capture {

/// Every capture failure: no OpenNI2, no device, unreadable file, timeout, end of recording
/// where a frame was required. The message says which and why.
class CaptureError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// True when kinfilter was built with the OpenNI2 headers; false: every capture call throws.
bool built_with_openni2();

/// Loads OpenNI2 from `library_path` ("" = the system's libOpenNI2.so.0) and initialises it.
/// Once per process: OpenNI2 finds its drivers beside the library it was loaded from, so a
/// private copy (a link in a folder with its own OpenNI2/Drivers/) selects private drivers.
/// Calling again with another path throws CaptureError; with the same path it does nothing.
void load_openni2(const std::string& library_path = "");

/// Path of the loaded libOpenNI2 (loads the system's first if none is loaded).
std::string openni2_library_path();

/// One device OpenNI2 enumerates.
struct DeviceInfo {
  std::string uri;
  std::string vendor;
  std::string name;
};

/// Devices OpenNI2 sees now (empty when none is attached).
std::vector<DeviceInfo> list_devices();

enum class SensorType { ir, color, depth };
/// "ir", "color", "depth".
std::string sensor_name(SensorType sensor);

/// One video mode of a stream.
struct VideoMode {
  int width_px = 0;
  int height_px = 0;
  int fps_hz = 0;
  /// "depth_1_mm", "depth_100_um", "rgb888", "gray8", "gray16", "yuv422", ...
  std::string pixel_format;
};

/// One stream of an opened device or recording.
struct StreamInfo {
  SensorType sensor = SensorType::depth;
  VideoMode mode;
  std::vector<VideoMode> supported_modes;
  /// Frames in a recording; -1 for a live device.
  int frame_count = -1;
  double horizontal_fov_rad = 0.0;
  double vertical_fov_rad = 0.0;
};

/// The depth check's camera model (depth_check.hpp) of an opened depth stream: OpenNI2's own
/// depth-to-world conversion, from the stream's resolution and fields of view, so that a
/// session's depth frames can go to PoseFilter::update with their poses (a 1 mm map as it is:
/// `DepthImage{intrinsics, Eigen::Map<const DepthMatrix>(image.depth.data(), image.height_px,
/// image.width_px)}`). Throws CaptureError when `stream` is not a depth stream or reports no
/// field of view.
DepthIntrinsics depth_intrinsics(const StreamInfo& stream);

/// A depth map as the sensor gave it: row-major, `depth_unit_m` metres per count, 0 = no depth.
struct DepthImage {
  int width_px = 0;
  int height_px = 0;
  double depth_unit_m = 0.001;
  std::vector<std::uint16_t> depth;
};

/// A colour image, row-major RGB, 3 bytes a pixel.
struct ColorImage {
  int width_px = 0;
  int height_px = 0;
  std::vector<std::uint8_t> rgb;
};

/// One tracked person in one frame, in the layout of the source's profile.
struct Skeleton {
  int user_id = 0;
  /// (J, 3) metres in the depth camera's frame.
  PositionsMatrix positions_m;
  /// (J,) in [0, 1] (the profile's confidence mapping applied).
  Eigen::VectorXd confidence;
};

/// One captured depth frame, with the colour frame that came with it (same or latest before)
/// and the skeletons the paired source gave for it.
struct Frame {
  /// The device's frame index (recordings: index in the file, from 1).
  std::int64_t index = 0;
  /// The device's timestamp in seconds.
  double t_s = 0.0;
  DepthImage depth;
  std::optional<ColorImage> color;
  std::vector<Skeleton> skeletons;
};

/// Counters of a capture session. Overflow policy: a full queue drops its oldest frame.
struct CaptureStats {
  /// Depth frames taken from OpenNI2 and pushed to the queue.
  std::uint64_t captured = 0;
  /// Frames handed to the consumer by read().
  std::uint64_t delivered = 0;
  /// Frames the full queue dropped (oldest first) before the consumer read them.
  std::uint64_t dropped = 0;
  /// Device frame indices never seen (OpenNI2 keeps only a stream's newest frame).
  std::uint64_t skipped = 0;
};

/// The opened OpenNI2 device of a session, as handed to its skeleton source. Opaque here (it
/// holds OpenNI2 types); a source passes it on to a tracker that runs on the device (NiTE2).
struct OpenNI2Device;

/// Where skeletons come from. A capture session calls skeletons_for() on its capture thread,
/// once per depth frame, before the frame is queued; implementations need not be thread-safe
/// beyond that one caller.
class SkeletonSource {
 public:
  virtual ~SkeletonSource() = default;
  virtual const SkeletonProfile& profile() const = 0;
  /// Called by Capture::start() before the streams start, with the session's device, which stays
  /// open until detach(). A source that tracks the device itself (NiTE2) starts on it here;
  /// others ignore it. Throws CaptureError when the source cannot run on the device.
  virtual void attach(OpenNI2Device& /*device*/) {}
  /// Called when the session stops, before its device closes.
  virtual void detach() {}
  /// Skeletons for this depth frame (empty: nobody in it, or the source has ended). Waits at
  /// most `timeout_s`; throws CaptureError when the source fails.
  virtual std::vector<Skeleton> skeletons_for(const Frame& frame, double timeout_s) = 0;
};

/// A recorded KERAAL Kinect v2 skeleton file (kinfilter/keraal.hpp; no tracking state, so every
/// joint has confidence 1). Rows pair with depth frames by the frames' device index: row k goes
/// with the frame of index i0 + k, i0 being the index of the first frame the source is asked
/// about (1 for a recording played from its start). A frame the device skipped skips its row;
/// frames past the last row get no skeleton.
class KeraalFileSkeletonSource : public SkeletonSource {
 public:
  /// Reads the whole file; throws as read_keraal_kinect() does (std::invalid_argument naming
  /// the file and the bad line, std::runtime_error when it cannot be opened).
  explicit KeraalFileSkeletonSource(const std::string& path);
  const SkeletonProfile& profile() const override;
  std::vector<Skeleton> skeletons_for(const Frame& frame, double timeout_s) override;
  int frame_count() const { return static_cast<int>(rows_.size()); }

 private:
  std::vector<PositionsMatrix> rows_;
  std::optional<std::int64_t> first_index_;
};

/// NiTE2's user tracker (the tracker of the paper), loaded at run time from the user's own
/// installation; kinfilter ships no NiTE2. Skeletons in the `openni` profile. The tracker runs on
/// the session's own device (niteInitializeUserTrackerByDevice, at Capture::start()), so a
/// session on a URI or an .oni file gets that device's skeletons; each depth frame takes the
/// tracker frame of the same frame index, waiting for it a bounded time (none: no skeletons).
/// One session at a time.
class NiteSkeletonSource : public SkeletonSource {
 public:
  /// `library_path`: "" = "libNiTE2.so" on the loader's search path. Throws CaptureError
  /// saying NiTE2 is not installed when it cannot be loaded or lacks a function.
  explicit NiteSkeletonSource(const std::string& library_path = "");
  ~NiteSkeletonSource() override;
  NiteSkeletonSource(const NiteSkeletonSource&) = delete;
  NiteSkeletonSource& operator=(const NiteSkeletonSource&) = delete;
  const SkeletonProfile& profile() const override;
  void attach(OpenNI2Device& device) override;
  void detach() override;
  std::vector<Skeleton> skeletons_for(const Frame& frame, double timeout_s) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Settings of a capture session.
struct CaptureOptions {
  /// Open the colour stream too when the device has one.
  bool color = true;
  /// Frames the queue holds; when full, the oldest is dropped (counted). At least 1.
  std::size_t queue_capacity = 8;
  /// Recordings: playback rate as a ratio of the recorded one, > 0 (OpenNI2's 0 "as fast as
  /// possible" would overrun its one-frame stream buffer, and -1 "manual" can stall a read).
  double playback_speed = 1.0;
  /// Depth frames after which the capture thread stops the streams itself (at once, so that a
  /// recorder attached to them gets no more); 0 = no limit. At least 0.
  std::int64_t frame_limit = 0;
  /// Live devices: the depth resolution to select among the stream's supported modes; 0 x 0 =
  /// the device's current mode. Both 0 or both > 0.
  int depth_width_px = 0;
  int depth_height_px = 0;
  /// Throws std::invalid_argument naming the field, its value and the allowed range.
  void validate() const;
};

/// One opened device or recording with its capture thread and frame queue.
class Capture {
 public:
  /// `uri_or_path`: "" = the first device; a device URI; or a path ending in ".oni".
  /// Throws CaptureError when OpenNI2, the device or the file is missing or unreadable.
  explicit Capture(const std::string& uri_or_path, const CaptureOptions& options = {});
  /// Stops the thread, the recorder and the streams.
  ~Capture();
  Capture(const Capture&) = delete;
  Capture& operator=(const Capture&) = delete;

  const std::string& uri() const;
  bool is_recording_file() const;
  const CaptureOptions& options() const;
  /// The opened streams, depth first.
  const std::vector<StreamInfo>& streams() const;
  /// True when the depth map is registered to the colour image (pixel (x, y) of one is pixel
  /// (x, y) of the other, scaled by their sizes): a live device with colour that supports
  /// OpenNI2's depth-to-colour registration, which the session switches on; a recording whose
  /// player reports it so. False without a colour stream.
  bool depth_registered_to_color() const;

  /// Pairs a skeleton source with the depth frames; before start() only.
  void set_skeleton_source(std::shared_ptr<SkeletonSource> source);
  /// Attaches the skeleton source to the device, then starts the streams and the capture
  /// thread. A stopped session cannot start again.
  void start();
  /// Stops the capture thread and the streams and detaches the skeleton source; frames already
  /// queued stay readable.
  void stop();
  bool running() const;

  /// The oldest queued frame, waiting up to `timeout_s`. nullopt: the recording has ended (or
  /// the session was stopped) and the queue is empty. Throws CaptureError on timeout, on a
  /// device failure, or when the session was never started.
  std::optional<Frame> read(double timeout_s);
  /// Waits until `count` frames were captured in all; false on timeout or end.
  bool wait_captured(std::uint64_t count, double timeout_s) const;
  CaptureStats stats() const;

  /// OpenNI2's coordinate converter: depth pixel (x, y) at depth `depth_m` to the camera
  /// frame in metres (x right, y up, z forward).
  Eigen::Vector3d depth_to_world_m(double x_px, double y_px, double depth_m) const;
  /// The inverse: a camera-frame point in metres to (x_px, y_px, depth_m) on the depth map,
  /// e.g. to compare a joint's depth with the depth map's there (Sec. 5.2's depth checks).
  Eigen::Vector3d world_to_depth(const Eigen::Vector3d& p_m) const;

  /// Records the opened streams to an .oni file from the next frame on; allowed before
  /// start() (then the first frame is in it too). Throws CaptureError if it cannot.
  void start_recording(const std::string& path);
  /// Finishes the file; a no-op when not recording.
  void stop_recording();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Records `frame_count` depth frames (and colour where present) from `uri` ("" = first
/// device) to `path`. The capture thread stops the streams on the last frame, so the file
/// holds exactly `frame_count` depth frames unless the device delivered more before they
/// stopped (OpenNI2's recorder takes frames on the driver's thread: a frame or two on a loaded
/// machine); returns the number the file holds, read back from it.
int record(const std::string& uri, const std::string& path, int frame_count, double timeout_s,
           const CaptureOptions& options = {});

/// What an .oni recording holds.
struct RecordingInfo {
  std::vector<StreamInfo> streams;
  /// Depth frames (or the first stream's, when there is no depth).
  int frame_count = 0;
  /// frame_count over the recorded frame rate.
  double nominal_duration_s = 0.0;
};

/// Opens a recording without playing it. Throws CaptureError for a missing or corrupt file.
RecordingInfo recording_info(const std::string& path);

}  // namespace kinfilter::capture
