"""MediaPipe Pose as a skeleton source: an open tracker on the colour stream of any OpenNI2 camera.

MediaPipe Pose (BlazePose, ``model_complexity=1``: the model inside the wheel, so it runs offline;
complexities 0 and 2 download theirs at run time and are refused) finds 33 landmarks in the
colour image. Each is lifted to 3D with the depth map registered to the colour image: a robust
depth of a small patch around its pixel (holes and patches straddling a depth edge rejected),
then OpenNI2's depth-to-world conversion of the session with x negated, giving metres in
Kinect v2's camera space (x to the camera's left, y up, z away: ``kinfilter.camera_space``, a
right-handed frame, which the body model needs). Its confidence is MediaPipe's visibility times
the depth's validity. The skeleton is in the ``blazepose`` profile: the 33 landmarks, then
``pelvis`` and ``neck``, the midpoints of the hips and of the shoulders.

Without depth (a video or a webcam: ``kinfilter.video_capture``) the source gives MediaPipe's
world landmarks instead: its own 3D estimate in metres with the origin between the hips, turned
180 degrees about z into the axes the depth-lifted skeleton has (Kinect v2's camera space),
confidence MediaPipe's visibility.

The source has the interface of the C++ sources (``profile``, ``skeletons_for(frame,
timeout_s)``), and runs on the consumer's side of the capture queue (``kinfilter live``): a
tracker in Python on the capture thread would hold the GIL for tens of milliseconds a frame and
stall the sensor, while after the queue a slow frame only makes the queue drop (and count) the
oldest frames.

>>> session = kinfilter.capture.open(uri)                               # doctest: +SKIP
>>> source = MediaPipeSkeletonSource(session.depth_to_world)           # doctest: +SKIP
>>> skeletons = source.skeletons_for(session.read(), timeout_s=1.0)    # doctest: +SKIP
"""

from __future__ import annotations

import dataclasses
import re
from typing import Callable, List, Optional

import numpy as np

from kinfilter import _core
from kinfilter._held_stderr import HeldStderr
from kinfilter.camera_space import FROM_MEDIAPIPE_WORLD, FROM_OPENNI2_WORLD

PROFILE_NAME = "blazepose"
LANDMARK_COUNT = 33
# The only complexity whose model ships inside the mediapipe wheel (pose_landmark_full.tflite).
MODEL_COMPLEXITY = 1

DepthToWorld = Callable[[float, float, float], np.ndarray]


@dataclasses.dataclass(frozen=True)
class LiftConfig:
    """How a landmark's depth is read off the depth map.

    patch_radius_px: half-size of the square patch around the landmark's depth pixel (a 7 x 7
    patch at 3). min_valid_fraction: share of the patch that must have depth, else the landmark
    has none (a hole). edge_tolerance_m: a patch pixel within this of the patch's median depth
    lies on the same surface. min_surface_fraction: share of the valid pixels that must lie on
    the median's surface, else the patch straddles a depth edge and its median is no surface's
    depth (rejected). The depth's validity is the share of the whole patch on that surface.
    """

    patch_radius_px: int = 3
    min_valid_fraction: float = 0.5
    edge_tolerance_m: float = 0.05
    min_surface_fraction: float = 0.75

    def __post_init__(self) -> None:
        if not (isinstance(self.patch_radius_px, int) and 0 <= self.patch_radius_px <= 50):
            raise ValueError(f"patch_radius_px: expected an int in [0, 50], got {self.patch_radius_px!r}")
        for name in ("min_valid_fraction", "min_surface_fraction"):
            value = getattr(self, name)
            if not 0.0 < value <= 1.0:
                raise ValueError(f"{name}: expected a value in (0, 1], got {value!r}")
        if not self.edge_tolerance_m > 0.0:
            raise ValueError(f"edge_tolerance_m: expected > 0 m, got {self.edge_tolerance_m!r}")


def patch_depth(depth: np.ndarray, depth_unit_m: float, x_px: float, y_px: float,
                config: LiftConfig = LiftConfig()) -> tuple:
    """(depth_m, validity) of the depth map around pixel (x_px, y_px): the median of the patch's
    pixels on the surface the landmark is on, and the share of the patch on it; (nan, 0) for a
    hole, an edge, or a pixel off the map."""
    height, width = depth.shape
    column, row = int(round(x_px)), int(round(y_px))
    if not (0 <= column < width and 0 <= row < height):
        return float("nan"), 0.0
    r = config.patch_radius_px
    patch = depth[max(row - r, 0):row + r + 1, max(column - r, 0):column + r + 1].astype(np.float64) * depth_unit_m
    size = (2 * r + 1) ** 2  # a patch cut by the map's border counts its missing part as holes
    valid = patch[patch > 0.0]
    if valid.size < config.min_valid_fraction * size:
        return float("nan"), 0.0
    median = float(np.median(valid))
    on_surface = valid[np.abs(valid - median) <= config.edge_tolerance_m]
    if on_surface.size < config.min_surface_fraction * valid.size:
        return float("nan"), 0.0
    return float(np.median(on_surface)), on_surface.size / size


def _landmark_arrays(landmarks, name: str, columns: int, visibility) -> tuple:
    """The 33 landmarks (33, ``columns``) and their visibility (33,) as float arrays; ValueError
    naming ``name`` or ``visibility`` for another shape."""
    landmarks = np.asarray(landmarks, dtype=np.float64)
    visibility = np.asarray(visibility, dtype=np.float64)
    if landmarks.shape != (LANDMARK_COUNT, columns):
        raise ValueError(f"{name}: expected shape ({LANDMARK_COUNT}, {columns}), got {landmarks.shape}")
    if visibility.shape != (LANDMARK_COUNT,):
        raise ValueError(f"visibility: expected shape ({LANDMARK_COUNT},), got {visibility.shape}")
    return landmarks, visibility


def lift_landmarks(landmarks_px: np.ndarray, visibility: np.ndarray, depth: np.ndarray, depth_unit_m: float,
                   depth_to_world: DepthToWorld, config: LiftConfig = LiftConfig()) -> _core.Skeleton:
    """The ``blazepose`` skeleton of 33 landmarks at depth-map pixels ``landmarks_px`` (33, 2)
    with MediaPipe's ``visibility`` (33,), lifted by ``depth_to_world`` (OpenNI2's converter: x
    to the image's right, y up, z away): positions (35, 3) metres in Kinect v2's camera space,
    that converter's x negated (nan where the depth has none), confidence = visibility x the
    depth's validity; pelvis and neck the midpoints of the hips and shoulders, as confident as
    the less confident of the two."""
    landmarks_px, visibility = _landmark_arrays(landmarks_px, "landmarks_px", 2, visibility)
    if depth.ndim != 2:
        raise ValueError(f"depth: expected an (H, W) depth map, got shape {depth.shape}")
    profile = _core.profile(PROFILE_NAME)
    positions = np.full((profile.joint_count, 3), np.nan)
    confidence = np.zeros(profile.joint_count)
    for i, ((x_px, y_px), seen) in enumerate(zip(landmarks_px, visibility)):
        depth_m, validity = patch_depth(depth, depth_unit_m, x_px, y_px, config)
        if validity > 0.0:
            positions[i] = np.asarray(depth_to_world(float(x_px), float(y_px), depth_m)) * FROM_OPENNI2_WORLD
            confidence[i] = float(np.clip(seen, 0.0, 1.0)) * validity
    return _with_midpoints(profile, positions, confidence)


def world_skeleton(world_m: np.ndarray, visibility: np.ndarray) -> _core.Skeleton:
    """The ``blazepose`` skeleton of MediaPipe's 33 world landmarks ``world_m`` (33, 3) in its frame
    (metres, origin between the hips, x right, y down, z away from the camera) with their
    ``visibility`` (33,): positions (35, 3) turned 180 degrees about z (x left, y up, z away: the
    axes ``lift_landmarks`` gives, Kinect v2's camera space), confidence = visibility; pelvis and
    neck as there."""
    world_m, visibility = _landmark_arrays(world_m, "world_m", 3, visibility)
    profile = _core.profile(PROFILE_NAME)
    positions = np.full((profile.joint_count, 3), np.nan)
    confidence = np.zeros(profile.joint_count)
    positions[:LANDMARK_COUNT] = world_m * FROM_MEDIAPIPE_WORLD
    confidence[:LANDMARK_COUNT] = np.clip(visibility, 0.0, 1.0)
    return _with_midpoints(profile, positions, confidence)


def _with_midpoints(profile, positions: np.ndarray, confidence: np.ndarray) -> _core.Skeleton:
    """The skeleton with pelvis and neck, the midpoints of the hips and shoulders, as confident as
    the less confident of the two."""
    for joint, (a, b) in (("pelvis", ("left_hip", "right_hip")), ("neck", ("left_shoulder", "right_shoulder"))):
        ia, ib = profile.joint_index(a), profile.joint_index(b)
        positions[profile.joint_index(joint)] = 0.5 * (positions[ia] + positions[ib])
        confidence[profile.joint_index(joint)] = min(confidence[ia], confidence[ib])
    return _core.Skeleton(user_id=0, positions_m=positions, confidence=confidence)


# What MediaPipe's set-up writes: TFLite's INFO line, absl's note that it logs before being
# initialised, and glog-style lines ("W0000 00:00:1798080751.564486   28609 file.cc:114] ...").
_SET_UP_NOTE = re.compile(r"INFO: Created TensorFlow Lite |WARNING: All log messages before absl::InitializeLog\(\)"
                          r"|[IWE]\d{4} \d\d:\d\d:\d+\.\d+ +\d+ [^ :]+:\d+\] ")


class _HeldSetUpNotes(HeldStderr):
    """Holds back what the process writes to stderr while MediaPipe's graph sets up, from the
    graph's start until the first image is through: its C++ core's TFLite and absl lines, which no
    setting silences (absl writes them before its logging is initialised), come from its threads
    in that time. ``release`` then writes out everything else held (nothing of the process's own
    is lost), and ``release(failed=True)`` MediaPipe's lines too."""

    def release(self, failed: bool = False) -> None:
        super().release(lambda line: failed or not _SET_UP_NOTE.match(line))


class MediaPipeSkeletonSource:
    """MediaPipe Pose on each frame's colour image, lifted to 3D with its depth map; one person.

    depth_to_world: the session's converter (``Session.depth_to_world``): a depth pixel and a
    depth in metres to OpenNI2's camera-frame metres (the skeleton has its x negated, and the
    depth check needs ``camera_space.depth_image`` to match); None where there is no depth (a
    video, a webcam): the skeleton is then MediaPipe's world landmarks (``world_skeleton``) and a
    frame needs only ``color``. lift: how depths are read (LiftConfig).
    min_detection_confidence, min_tracking_confidence: MediaPipe Pose's own, in [0, 1].
    Raises ImportError naming the extra when MediaPipe is not installed.
    """

    def __init__(self, depth_to_world: Optional[DepthToWorld], *, lift: LiftConfig = LiftConfig(),
                 min_detection_confidence: float = 0.5, min_tracking_confidence: float = 0.5) -> None:
        if depth_to_world is not None and not callable(depth_to_world):
            raise ValueError(f"depth_to_world: expected a callable (x_px, y_px, depth_m) -> (3,) or None, "
                             f"got {depth_to_world!r}")
        for name, value in (("min_detection_confidence", min_detection_confidence),
                            ("min_tracking_confidence", min_tracking_confidence)):
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"{name}: expected a value in [0, 1], got {value!r}")
        try:
            from mediapipe.python.solutions import pose
        except ImportError as error:
            raise ImportError("the MediaPipe skeleton source needs MediaPipe: pip install 'kinfilter[mediapipe]'") from error
        self._depth_to_world = depth_to_world
        self._lift = lift
        # Video mode (not static images): each frame starts from the previous frame's landmarks.
        # MediaPipe's own smoothing is off: it lags, and the filter smooths in the model's
        # coordinates, where the result stays a valid pose.
        self._set_up_notes = _HeldSetUpNotes()
        try:
            self._pose = pose.Pose(static_image_mode=False, model_complexity=MODEL_COMPLEXITY,
                                   smooth_landmarks=False, enable_segmentation=False,
                                   min_detection_confidence=min_detection_confidence,
                                   min_tracking_confidence=min_tracking_confidence)
        except BaseException:
            self._set_up_notes.release(failed=True)
            raise

    @property
    def profile(self) -> _core.SkeletonProfile:
        return _core.profile(PROFILE_NAME)

    def _process(self, color: np.ndarray):
        if color.ndim != 3 or color.shape[2] != 3 or color.dtype != np.uint8:
            raise ValueError(f"color: expected an (H, W, 3) uint8 RGB image, got {color.dtype} {color.shape}")
        try:
            found = self._pose.process(np.ascontiguousarray(color))
        except BaseException:
            self._set_up_notes.release(failed=True)
            raise
        self._set_up_notes.release()  # the first image is through: the set-up has said all it says
        return found

    def landmarks(self, color: np.ndarray) -> Optional[tuple]:
        """MediaPipe's landmarks in an (H, W, 3) uint8 RGB image: (pixels (33, 2), visibility
        (33,)), or None when it finds nobody."""
        found = self._process(color).pose_landmarks
        if found is None:
            return None
        height, width = color.shape[:2]
        points = found.landmark
        pixels = np.array([(p.x * width, p.y * height) for p in points])
        return pixels, np.array([p.visibility for p in points])

    def world_landmarks(self, color: np.ndarray) -> Optional[tuple]:
        """MediaPipe's world landmarks in an (H, W, 3) uint8 RGB image: (metres (33, 3) in its
        frame, see ``world_skeleton``; visibility (33,)), or None when it finds nobody."""
        found = self._process(color).pose_world_landmarks
        if found is None:
            return None
        points = found.landmark
        return np.array([(p.x, p.y, p.z) for p in points]), np.array([p.visibility for p in points])

    def skeletons_for(self, frame, timeout_s: float) -> List[_core.Skeleton]:
        """The person in this frame (empty: nobody found, or the frame has no colour image).
        ``timeout_s`` is the interface's; MediaPipe runs to the end of each image."""
        color = frame.color
        if color is None:
            return []
        if self._depth_to_world is None:
            found = self.world_landmarks(color)
            return [] if found is None else [world_skeleton(*found)]
        found = self.landmarks(color)
        if found is None:
            return []
        pixels, visibility = found
        depth = frame.depth
        # Registered depth covers the colour image's field of view, possibly at another size.
        scale = np.array([depth.shape[1] / color.shape[1], depth.shape[0] / color.shape[0]])
        return [lift_landmarks(pixels * scale, visibility, depth, frame.depth_unit_m, self._depth_to_world,
                               self._lift)]

    def close(self) -> None:
        """Frees MediaPipe's graph."""
        self._set_up_notes.release()
        self._pose.close()

    def __enter__(self) -> "MediaPipeSkeletonSource":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
