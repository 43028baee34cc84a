"""Live filtering: OpenNI2 capture -> MediaPipe skeletons -> a filter per person -> view or file.

Or, with no depth camera, a video file or a camera through OpenCV (``kinfilter.video_capture``)
-> MediaPipe's world landmarks -> the same filters and outputs, with no depth check. Both give
the filter Kinect v2's camera space (x to the camera's left, y up, z away:
``kinfilter.camera_space``).

The sensor runs in the C++ capture thread (OpenCV's: a Python reader thread) and hands frames
over through its bounded queue; this
loop, on the consumer's side, runs the skeleton source, the filters (``kinfilter.MultiFilter``)
and the outputs. When the loop falls behind the sensor, the queue drops its oldest frames and
counts them (``Session.stats.dropped``): the sensor is never stalled. ``stop`` (set by Ctrl-C in
``kinfilter live``) ends the loop between frames; the filters' held-back poses are flushed and the
output file is written whole.
"""

from __future__ import annotations

import collections
import contextlib
import dataclasses
import threading
import time
from pathlib import Path
from typing import Callable, Dict, List, Optional

import numpy as np

from kinfilter import camera_space, capture
from kinfilter.filter import BONE_NAMES, Pose, Trajectory
from kinfilter.multi import MultiFilter

STAGES = ("read", "skeletons", "filter", "output")
# How long one read waits before the loop looks at `stop` again; a recording's end and a device's
# failure end the read sooner.
READ_SLICE_S = 0.25
# A frame must come within this long of the previous one, or the device is taken as failed.
FRAME_TIMEOUT_S = 5.0
# More than the filters' delay (two frames with the cubic spline).
FRAMES_REMEMBERED = 8


@dataclasses.dataclass
class Status:
    """What the loop has done so far. frames: read from the queue; with_person: frames the source
    found someone in; poses: filtered poses released; fps: frames read per second over the last
    status period; stage_ms: each stage's mean time a frame over that period (``STAGES``: the wait
    for the queue, the skeleton source, the filters, the outputs); captured, dropped, skipped: the
    session's (frames the capture thread queued, frames the full queue dropped, frames the device
    never delivered); elapsed_s: seconds since the session started."""

    frames: int = 0
    with_person: int = 0
    poses: int = 0
    fps: float = 0.0
    stage_ms: Dict[str, float] = dataclasses.field(default_factory=lambda: {s: 0.0 for s in STAGES})
    captured: int = 0
    dropped: int = 0
    skipped: int = 0
    elapsed_s: float = 0.0

    def line(self) -> str:
        stages = ", ".join(f"{s} {self.stage_ms[s]:.1f}" for s in STAGES)
        return (f"{self.frames} frames ({self.with_person} with a person), {self.fps:.1f} fps; ms a frame: {stages}; "
                f"dropped {self.dropped}, skipped {self.skipped}")


class _Outputs:
    """The filtered poses kept for the output file, and the Rerun recording when one is open."""

    def __init__(self, profile, out: Optional[Path], view: Optional[str], save: Optional[Path]) -> None:
        self.profile = profile
        self.out = out
        self.poses: Dict[int, List[Pose]] = {}
        self.bone_lengths_m: Dict[int, List[List[float]]] = {}
        # The recent frames' numbers by time: a filtered pose is drawn at its input frame's.
        self.frame_at: "collections.OrderedDict[float, int]" = collections.OrderedDict()
        self.layout = None
        self.stream = None
        if view is not None:
            from kinfilter import view as layout

            self.stream = layout._rerun().RecordingStream("kinfilter", recording_id="kinfilter live")
            if view == "save":
                self.stream.save(save, default_blueprint=layout.blueprint(True))
            else:
                self.stream.spawn(default_blueprint=layout.blueprint(True))
            self.layout = layout.Layout(self.stream, profile)

    def add(self, frame_number: int, frame, skeletons, poses: Dict[int, List[Pose]], multi: MultiFilter) -> None:
        for body_id, released in poses.items():
            self.poses.setdefault(body_id, []).extend(released)
        # The model's bones at each input frame, as Trajectory.bone_lengths_m (NPZ and JSON store them).
        for s in skeletons:
            lengths = multi.filter(s.user_id).bone_lengths_m
            self.bone_lengths_m.setdefault(s.user_id, []).append([lengths[b] for b in BONE_NAMES])
        if self.layout is None:
            return
        self.frame_at[frame.t_s] = frame_number
        while len(self.frame_at) > FRAMES_REMEMBERED:
            self.frame_at.popitem(last=False)
        # One person is drawn (the view's layout has one raw and one filtered skeleton): the
        # lowest id of the frame's.
        if skeletons:
            first = min(skeletons, key=lambda s: s.user_id)
            self.layout.log_frame("raw", frame_number, frame.t_s, first.positions_m, confidence=first.confidence)
        if poses:
            pose = poses[min(poses)][-1]
            self.layout.log_frame("filtered", self.frame_at.get(pose.t_s, frame_number), pose.t_s, pose.positions_m, flags=pose.flags,
                                  joint_angles=pose.joint_angles_rad)

    def finish(self, held: Dict[int, Trajectory]) -> List[Path]:
        """Adds the poses the filters held back and writes the output file(s); their paths."""
        from kinfilter.formats import body_path, write

        if self.stream is not None:
            self.stream.flush()
            self.stream.disconnect()
        trajectories = {}
        for body_id in sorted(set(self.poses) | set(held)):
            rest = held.get(body_id)
            poses = self.poses.get(body_id, []) + ([] if rest is None else [
                Pose(*fields) for fields in zip(rest.positions_m, rest.joint_angles_rad, rest.flags, rest.timestamps_s)])
            lengths = self.bone_lengths_m.get(body_id, [])
            if poses:
                # At the input rate one pose comes of each input frame, a retired body's held-back
                # ones included (MultiFilter flushes them), so the lengths line up with them.
                trajectories[body_id] = Trajectory(
                    np.array([p.positions_m for p in poses]), np.array([p.joint_angles_rad for p in poses]),
                    np.array([p.flags for p in poses], np.uint16), np.array([p.t_s for p in poses], np.float64),
                    np.array(lengths) if len(lengths) == len(poses) else None)
        if self.out is None or not trajectories:
            return []
        if len(trajectories) == 1:
            (trajectory,) = trajectories.values()
            return [write(self.out, trajectory, self.profile.name)]
        # As `kinfilter filter` names a file of several bodies' outputs.
        return [write(body_path(self.out, body_id), t, self.profile.name) for body_id, t in trajectories.items()]


@dataclasses.dataclass(frozen=True)
class LiveResult:
    status: Status
    written: List[Path]


def run(uri: str = "", *, video: Optional[Path] = None, camera: Optional[int] = None, out: Optional[Path] = None,
        view: Optional[str] = None, save: Optional[Path] = None, config=None, queue_capacity: int = 8,
        stop: Optional[threading.Event] = None, on_status: Optional[Callable[[Status], None]] = None,
        status_period_s: float = 1.0) -> LiveResult:
    """Runs the pipeline on one source until it ends or ``stop`` is set: ``uri`` (an OpenNI2
    device URI, "" for the first device, or an ``.oni`` file), or ``video`` (a video file OpenCV
    reads: every frame, at the file's times), or ``camera`` (an OpenCV camera index); with
    ``video`` or ``camera`` the skeletons are MediaPipe's world landmarks and there is no depth
    check. out: the output file of filtered poses (any ``kinfilter.OUTPUT_FORMATS`` suffix).
    view: None, "spawn" (a Rerun viewer) or "save" (the Rerun recording ``save``). on_status:
    called about every ``status_period_s`` seconds; the result holds the final status. Raises
    CaptureError as capture does, and naming ``video=`` or ``camera=`` when those do not open."""
    from kinfilter.mediapipe_source import PROFILE_NAME

    given = [name for name, value in (("uri", uri or None), ("video", video), ("camera", camera)) if value is not None]
    if len(given) > 1:
        raise ValueError(f"{', '.join(given)}: expected one source, got {len(given)}")
    if view not in (None, "spawn", "save"):
        raise ValueError(f"view: expected None, 'spawn' or 'save', got {view!r}")
    if (view == "save") != (save is not None):
        raise ValueError("save: expected a .rrd path exactly when view is 'save'")
    if out is not None:
        from kinfilter.formats import FIXED_RATE_FORMATS, output_format

        # Checked before the camera starts. A live stream drops frames, so its poses have no
        # one frame rate for the formats that store one.
        if output_format(out) in FIXED_RATE_FORMATS:
            raise ValueError(f"out: a live stream drops frames and has no constant rate, which "
                             f"{output_format(out)} files store; expected .csv, .npz or .json, got {str(out)!r}")
    stop = stop or threading.Event()
    multi = MultiFilter(PROFILE_NAME, config)
    status = Status()
    totals = dict.fromkeys(STAGES, 0.0)
    period_frames = 0
    with contextlib.ExitStack() as closing:
        source = _open_source(closing, uri, video, camera, queue_capacity)
        session = source.session
        outputs = _Outputs(multi.profile, out, view, save)
        # Started once MediaPipe has loaded its model, so that no frame waits for that.
        session.start()
        started = period_start = last_frame = time.perf_counter()
        while not stop.is_set():
            t0 = time.perf_counter()
            try:
                frame = source.read(READ_SLICE_S)  # None: the recording has ended
            except capture.CaptureError:
                # A device failure ends the session; a slice without a frame only does after
                # FRAME_TIMEOUT_S of them.
                if not session.running or t0 - last_frame > FRAME_TIMEOUT_S:
                    raise
                continue
            if frame is None:
                break
            t1 = last_frame = time.perf_counter()
            totals["read"] += t1 - t0
            skeletons = source.skeletons.skeletons_for(frame, FRAME_TIMEOUT_S)
            t2 = time.perf_counter()
            # The depth check (docs/guide/depth.md): every body against the depth map the
            # landmarks were lifted from, where there is one.
            poses = multi.update([(s.user_id, s.positions_m, s.confidence) for s in skeletons], frame.t_s,
                                 source.depth_of(frame))
            t3 = time.perf_counter()
            outputs.add(status.frames, frame, skeletons, poses, multi)
            t4 = time.perf_counter()
            totals["skeletons"] += t2 - t1
            totals["filter"] += t3 - t2
            totals["output"] += t4 - t3
            period_frames += 1
            status.frames += 1
            status.with_person += bool(skeletons)
            status.poses += sum(len(released) for released in poses.values())
            if t4 - period_start >= status_period_s:
                _close_period(status, totals, period_frames, t4 - period_start, session, t4 - started)
                period_start, period_frames = t4, 0
                if on_status:
                    on_status(status)
        session.stop()  # the counts are final from here
        held = multi.flush()
        status.poses += sum(len(t.timestamps_s) for t in held.values())
        _close_period(status, totals, period_frames, time.perf_counter() - period_start, session,
                      time.perf_counter() - started)
        written = outputs.finish(held)
    return LiveResult(status, written)


@dataclasses.dataclass(frozen=True)
class _Source:
    """What the loop reads: the session (``start``, ``stop``, ``running``, ``stats``), its read
    (a frame, None at the end, CaptureError when none comes in time), the skeleton source, and
    each frame's depth for the depth check (None: there is none)."""

    session: object
    read: Callable[[float], object]
    skeletons: object
    depth_of: Callable[[object], object]


def _open_source(closing: contextlib.ExitStack, uri: str, video, camera, queue_capacity: int) -> _Source:
    from kinfilter.mediapipe_source import MediaPipeSkeletonSource

    if video is None and camera is None:
        session = closing.enter_context(capture.open(uri, queue_capacity=queue_capacity, start=False))
        # MediaPipe finds landmarks on the colour image, read at the same pixels of the depth map.
        # A recording's player may not say how it was recorded, so only a device is held to it.
        if not session.is_recording_file and not session.depth_registered_to_color:
            raise capture.CaptureError(
                f"{session.uri}: its depth cannot be registered to its colour image (no colour stream, or "
                "the device does not support OpenNI2's depth-to-colour registration), so MediaPipe's "
                "landmarks would take other pixels' depth")
        skeletons = closing.enter_context(MediaPipeSkeletonSource(session.depth_to_world))
        # The skeletons are in Kinect v2's camera space (x negated from OpenNI2's world): the
        # depth check reads the map mirrored to match (kinfilter.camera_space).
        return _Source(session, session._core.read, skeletons,
                       lambda frame: camera_space.depth_image(session.depth_image(frame)))
    from kinfilter import video_capture

    session = closing.enter_context(video_capture.open_video(video, queue_capacity=queue_capacity) if camera is None
                                    else video_capture.open_camera(camera, queue_capacity=queue_capacity))
    skeletons = closing.enter_context(MediaPipeSkeletonSource(depth_to_world=None))
    return _Source(session, session.read, skeletons, lambda frame: None)


def _close_period(status: Status, totals: Dict[str, float], frames: int, period_s: float, session, elapsed_s: float):
    if frames:
        status.fps = frames / period_s if period_s > 0 else 0.0
        status.stage_ms = {s: 1000.0 * totals[s] / frames for s in STAGES}
    for s in STAGES:
        totals[s] = 0.0
    stats = session.stats
    status.captured, status.dropped, status.skipped = int(stats.captured), int(stats.dropped), int(stats.skipped)
    status.elapsed_s = elapsed_s


__all__ = ["LiveResult", "STAGES", "Status", "run"]
