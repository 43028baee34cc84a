"""Depth capture over OpenNI2: live devices and ``.oni`` recordings, in a capture thread.

The sensor runs in its own C++ thread beside the filter (paper Sec. 5.2.3: tracker and filter in
parallel at 30 fps) and hands frames over through a bounded queue; when the queue is full its
oldest frame is dropped and counted (``Session.stats.dropped``). Reads wait with the GIL
released, and every wait has a timeout.

>>> with kinfilter.capture.open("recording.oni") as session:   # doctest: +SKIP
...     for frame in session:
...         frame.depth          # (H, W) uint16, frame.depth_unit_m metres a count

Skeletons come from a paired source: :func:`keraal_skeletons` (a recorded KERAAL Kinect v2
file) or :func:`nite_skeletons` (NiTE2, which is proprietary: kinfilter loads the user's own
``libNiTE2.so`` at run time and ships none).
"""

from __future__ import annotations

import atexit
import dataclasses
import os
import threading
import weakref
from typing import Iterator, List, Optional, Union

import numpy as np

from kinfilter import _core
from kinfilter._renamed import warn_renamed

CaptureError = _core.CaptureError
Frame = _core.Frame
DEFAULT_TIMEOUT_S = 2.0

_live_sessions: "weakref.WeakSet[Session]" = weakref.WeakSet()
_exit_hook_lock = threading.Lock()
_exit_hook_registered = False


def _close_live_sessions() -> None:
    # Capture threads are joined before the interpreter tears down the module.
    for session in list(_live_sessions):
        session.close()


def _track(session: "Session") -> None:
    global _exit_hook_registered
    with _exit_hook_lock:
        if not _exit_hook_registered:
            atexit.register(_close_live_sessions)
            _exit_hook_registered = True
    _live_sessions.add(session)


def use_openni2(library_path: str) -> str:
    """Loads OpenNI2 from ``library_path`` (a libOpenNI2.so.0; OpenNI2 then takes its drivers from
    the ``OpenNI2/Drivers`` folder beside it). Once per process, before any other capture call.
    Returns the loaded library's path."""
    _core.load_openni2(str(library_path))
    return _core.openni2_library_path()


def openni2_library() -> str:
    """Path of the OpenNI2 in use (the system's libOpenNI2.so.0 unless :func:`use_openni2` chose)."""
    return _core.openni2_library_path()


def devices() -> List[_core.DeviceInfo]:
    """The OpenNI2 devices attached now (``uri``, ``vendor``, ``name``)."""
    return list(_core.list_devices())


def keraal_skeletons(path) -> _core.KeraalFileSkeletonSource:
    """A KERAAL Kinect v2 skeleton file as a skeleton source. Rows pair with depth frames by index:
    row k with the frame k indices after the session's first, so a frame the device skipped skips
    its row. Raises ValueError naming the file and line of a malformed row."""
    return _core.KeraalFileSkeletonSource(str(path))


def nite_skeletons(library_path: Optional[str] = None) -> _core.NiteSkeletonSource:
    """NiTE2's user tracker from the user's installation (``libNiTE2.so`` on the loader's path, or
    ``library_path``). Raises CaptureError saying so when NiTE2 is not installed. Paired with a
    session, it tracks that session's own device from ``start`` to ``stop``, and each depth frame
    gets the tracker frame of its own index (none if NiTE2 did not track it); one session at a
    time."""
    return _core.NiteSkeletonSource("" if library_path is None else str(library_path))


class Session:
    """An opened device or recording. Iterate for frames; ``read`` for one with a timeout.

    Made by :func:`open`. Closing (``close``, ``with``, or interpreter exit) stops the capture
    thread, the recorder and the streams.
    """

    def __init__(self, core: _core.Capture) -> None:
        self._core = core
        self._closed = False
        _track(self)

    @property
    def uri(self) -> str:
        return self._core.uri

    @property
    def is_recording_file(self) -> bool:
        return self._core.is_recording_file

    @property
    def depth_registered_to_color(self) -> bool:
        """Whether the depth map is registered to the colour image: a live device with colour that
        supports OpenNI2's depth-to-colour registration, which the session switches on, or a
        recording whose player says it was registered."""
        return self._core.depth_registered_to_color

    @property
    def streams(self) -> list:
        return list(self._core.streams)

    @property
    def stats(self) -> _core.CaptureStats:
        """captured, delivered, dropped (by the full queue, oldest first), skipped (by the device)."""
        return self._core.stats

    @property
    def running(self) -> bool:
        return self._core.running

    def read(self, timeout_s: float = DEFAULT_TIMEOUT_S) -> Frame:
        """The next frame. Raises CaptureError when no frame comes within ``timeout_s``, when the
        device fails, and at the end of a recording (or of a stopped session)."""
        frame = self._core.read(float(timeout_s))
        if frame is None:
            raise CaptureError(f"end of {self.uri}: all {self.stats.delivered} frames have been read")
        return frame

    def __iter__(self) -> Iterator[Frame]:
        """Frames until a recording ends (live devices: until ``stop``); CaptureError on a timeout."""
        while True:
            frame = self._core.read(DEFAULT_TIMEOUT_S)
            if frame is None:
                return
            yield frame

    def wait_captured(self, count: int, timeout_s: float = DEFAULT_TIMEOUT_S) -> bool:
        """Waits until ``count`` frames were captured in all (read or not); False on timeout."""
        return self._core.wait_captured(int(count), float(timeout_s))

    def depth_to_world(self, x_px: float, y_px: float, depth_m: float):
        """OpenNI2's converter: depth pixel (x_px, y_px) at ``depth_m`` to camera-frame metres (3,)."""
        return self._core.depth_to_world_m(float(x_px), float(y_px), float(depth_m))

    def world_to_depth(self, p_m):
        """Camera-frame point ``p_m`` (3,) metres to (x_px, y_px, depth_m) on the depth map: where a
        joint falls on the depth map, to compare its depth with the map's there."""
        return self._core.world_to_depth(np.asarray(p_m, dtype=np.float64).reshape(3))

    @property
    def depth_intrinsics(self) -> _core.DepthIntrinsics:
        """The depth stream's camera model for the filter's depth check: OpenNI2's own conversion
        (``depth_to_world``), from the stream's resolution and fields of view."""
        return _core.depth_intrinsics(self._core.streams[0])

    def depth_image(self, frame: Frame) -> _core.DepthImage:
        """A frame's depth map as ``kinfilter.Filter.update(..., depth=)`` takes it: millimetres
        (a 100 um stream's counts rounded to them) with this session's ``depth_intrinsics``."""
        depth = frame.depth
        if frame.depth_unit_m != 1e-3:
            depth = np.round(depth * (frame.depth_unit_m / 1e-3)).clip(0, np.iinfo(np.uint16).max).astype(np.uint16)
        return _core.DepthImage(depth, self.depth_intrinsics)

    def depth_frame(self, frame: Frame) -> _core.DepthImage:
        """Deprecated name of ``depth_image`` (until kinfilter 0.3)."""
        warn_renamed("Session.depth_frame", ".depth_image")
        return self.depth_image(frame)

    def start_recording(self, path) -> None:
        """Records the session's streams to an ``.oni`` file until ``stop_recording``/``close``."""
        self._core.start_recording(str(path))

    def stop_recording(self) -> None:
        self._core.stop_recording()

    def start(self) -> None:
        """Starts the capture thread of a session opened with ``start=False``."""
        self._core.start()

    def stop(self) -> None:
        """Stops the capture thread; frames already queued stay readable."""
        self._core.stop()

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        self._core.stop()
        self._core.stop_recording()
        _live_sessions.discard(self)

    def __enter__(self) -> "Session":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def open(  # noqa: A001 - the module's verb, as in ``kinfilter.capture.open``
    uri_or_path: Union[str, os.PathLike] = "",
    *,
    color: bool = True,
    queue_capacity: int = 8,
    playback_speed: float = 1.0,
    frame_limit: int = 0,
    depth_mode_px: Optional[tuple] = None,
    skeletons: Optional[_core.SkeletonSource] = None,
    record_to=None,
    start: bool = True,
) -> Session:
    """Opens a device (``""`` = the first one, or a URI) or an ``.oni`` recording.

    color: open the colour stream too where there is one. queue_capacity: frames held for the
    consumer (the oldest is dropped when full). playback_speed: recordings, ratio of the
    recorded rate (> 0). frame_limit: stop after this many depth frames (0 = none).
    depth_mode_px: (width, height) of a supported depth mode to select on a live device.
    skeletons: a skeleton source paired with the depth frames. record_to: an ``.oni`` path
    recorded from the first frame on. start: start the capture thread now.
    """
    width_px, height_px = (0, 0) if depth_mode_px is None else depth_mode_px
    options = _core.CaptureOptions(color=color, queue_capacity=queue_capacity,
                                   playback_speed=playback_speed, frame_limit=frame_limit,
                                   depth_width_px=width_px, depth_height_px=height_px)
    core = _core.Capture(str(uri_or_path), options)
    if skeletons is not None:
        core.set_skeleton_source(skeletons)
    session = Session(core)
    if record_to is not None:
        session.start_recording(record_to)
    if start:
        core.start()
    return session


def record(uri: str, path, frame_count: int, timeout_s: float = 10.0, color: bool = True) -> int:
    """Records ``frame_count`` depth frames (and colour where there is one) from ``uri`` ("" = the first
    device) to the ``.oni`` file ``path``; returns the depth frames the file holds (a frame or two
    more where the device delivered them before its streams stopped, on a loaded machine)."""
    return _core.record(str(uri), str(path), int(frame_count), float(timeout_s),
                        _core.CaptureOptions(color=color))


@dataclasses.dataclass(frozen=True)
class RecordingInfo:
    """streams: (sensor, width_px, height_px, fps_hz, pixel_format, frame_count) per stream;
    frame_count: depth frames; nominal_duration_s: frame_count over the recorded rate."""

    path: str
    streams: tuple
    frame_count: int
    nominal_duration_s: float


def info(path) -> RecordingInfo:
    """What an ``.oni`` recording holds. Raises CaptureError for a missing or corrupt file."""
    core = _core.recording_info(str(path))
    streams = tuple(
        (s.sensor, s.mode.width_px, s.mode.height_px, s.mode.fps_hz, s.mode.pixel_format, s.frame_count)
        for s in core.streams)
    return RecordingInfo(str(path), streams, core.frame_count, core.nominal_duration_s)
