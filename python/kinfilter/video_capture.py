"""Colour frames from a video file or a camera through OpenCV, for ``kinfilter live --video`` and
``--camera``: what a MediaPipe user without a depth camera has.

A reader thread decodes the frames (OpenCV releases the GIL while it does) and hands them over
through a bounded queue, as the OpenNI2 capture thread does. A camera is a sensor that cannot
wait: when the queue is full its oldest frame is dropped and counted (``stats.dropped``). A file
can wait: the reader waits for room, so every frame of it is read, at the video's own times
(OpenCV's ``CAP_PROP_POS_MSEC``), however long each takes. A camera's frames are timed by the
clock when OpenCV returns them, from 0 at the first.

>>> with kinfilter.video_capture.open_video("clip.mp4") as session:   # doctest: +SKIP
...     session.start()
...     frame = session.read(1.0)    # frame.color (H, W, 3) uint8 RGB, frame.t_s; None at the end
"""

from __future__ import annotations

import collections
import contextlib
import dataclasses
import os
import threading
import time
from pathlib import Path
from typing import Optional, Union

import numpy as np

from kinfilter._held_stderr import HeldStderr
from kinfilter.capture import CaptureError

# How long a camera that opened may take to give its first frame (a webcam's auto-exposure start).
FIRST_FRAME_TIMEOUT_S = 5.0


@dataclasses.dataclass(frozen=True)
class VideoFrame:
    """One decoded image: color (H, W, 3) uint8 RGB, t_s its time in seconds. No depth."""

    color: np.ndarray
    t_s: float


@dataclasses.dataclass
class VideoStats:
    """As the OpenNI2 session's: captured (frames the reader queued), delivered (read from the
    queue), dropped (by the full queue: a camera's only), skipped (0: OpenCV does not say when a
    device lost a frame)."""

    captured: int = 0
    delivered: int = 0
    dropped: int = 0
    skipped: int = 0


@contextlib.contextmanager
def _stderr_dropped_on_failure():
    """OpenCV's backends (libav, V4L2) write their own lines to the descriptor when a file or a
    camera does not open; the CaptureError says it in one. What was written comes back out when
    the opening succeeds."""
    held = HeldStderr()
    try:
        yield
    except BaseException:
        held.release(keep=lambda line: False)
        raise
    held.release()


def _cv2():
    try:
        import cv2
    except ImportError as error:
        raise ImportError("kinfilter live --video and --camera read frames with OpenCV: "
                          "pip install 'kinfilter[mediapipe]'") from error
    return cv2


class VideoSession:
    """An opened video file or camera. Made by :func:`open_video` and :func:`open_camera`;
    ``start`` starts the reader, ``read`` takes a frame, ``stop``/``close`` end it (frames already
    queued stay readable after ``stop``)."""

    def __init__(self, capture, uri: str, is_file: bool, queue_capacity: int) -> None:
        self._capture = capture
        self._is_file = is_file
        self._capacity = queue_capacity
        self.uri = uri
        self.stats = VideoStats()
        self._queue: "collections.deque[VideoFrame]" = collections.deque()
        self._changed = threading.Condition()
        self._stopping = False
        self._ended = False  # the reader has given its last frame (set under the lock)
        self._failure: Optional[str] = None
        self._thread: Optional[threading.Thread] = None
        # A file's first frame, read when it was opened to see that it decodes: (BGR, t_s).
        self._first: Optional[tuple] = None

    @property
    def running(self) -> bool:
        return self._thread is not None and not self._ended

    def start(self) -> None:
        if self._thread is None:
            self._thread = threading.Thread(target=self._read_all, name=f"kinfilter video {self.uri}", daemon=True)
            self._thread.start()

    def _read_all(self) -> None:
        cv2 = _cv2()
        first_s = None
        while not self._stopping:
            if self._first is not None:
                (bgr, t_s), self._first = self._first, None
            else:
                ok, bgr = self._capture.read()
                if not ok:
                    # A file's end; a camera that stops giving frames has failed.
                    if not self._is_file:
                        self._failure = f"{self.uri}: the camera stopped delivering frames"
                    break
                if self._is_file:
                    t_s = _position_s(cv2, self._capture)
                else:
                    now_s = time.perf_counter()
                    first_s = now_s if first_s is None else first_s
                    t_s = now_s - first_s
            frame = VideoFrame(cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB), t_s)
            with self._changed:
                if self._is_file:
                    self._changed.wait_for(lambda: self._stopping or len(self._queue) < self._capacity)
                    if self._stopping:
                        break
                elif len(self._queue) == self._capacity:
                    self._queue.popleft()
                    self.stats.dropped += 1
                self._queue.append(frame)
                self.stats.captured += 1
                self._changed.notify_all()
        with self._changed:
            self._ended = True
            self._changed.notify_all()

    def read(self, timeout_s: float) -> Optional[VideoFrame]:
        """The next frame; None once a file has ended (or a stopped session is drained). Raises
        CaptureError when no frame comes within ``timeout_s`` and when a camera failed."""
        with self._changed:
            self._changed.wait_for(lambda: self._queue or self._ended, timeout=timeout_s)
            if self._queue:
                self.stats.delivered += 1
                frame = self._queue.popleft()
                self._changed.notify_all()
                return frame
            if self.running:
                raise CaptureError(f"{self.uri}: no frame within {timeout_s:g} s")
        if self._failure is not None:
            raise CaptureError(self._failure)
        return None

    def stop(self) -> None:
        with self._changed:
            self._stopping = True
            self._changed.notify_all()
        if self._thread is not None:
            self._thread.join()
        self._ended = True

    def close(self) -> None:
        self.stop()
        self._capture.release()

    def __enter__(self) -> "VideoSession":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def open_video(path: Union[str, os.PathLike], *, queue_capacity: int = 8) -> VideoSession:
    """A video file OpenCV reads. Raises CaptureError naming ``video=`` for a missing file and for
    one OpenCV cannot decode."""
    cv2 = _cv2()
    _check_capacity(queue_capacity)
    path = Path(path)
    if not path.is_file():
        raise CaptureError(f"video= {path}: no such file")
    capture = cv2.VideoCapture()
    try:
        with _stderr_dropped_on_failure():
            ok = capture.open(str(path)) and capture.isOpened()
            ok, bgr = capture.read() if ok else (False, None)
            if not ok:
                raise CaptureError(f"video= {path}: OpenCV cannot read it as a video (no container or codec it knows)")
    except CaptureError:
        capture.release()
        raise
    session = VideoSession(capture, str(path), True, queue_capacity)
    session._first = (bgr, _position_s(cv2, capture))
    return session


def open_camera(index: int, *, queue_capacity: int = 8) -> VideoSession:
    """Camera ``index`` as OpenCV numbers them (0 the first; /dev/videoN on Linux). Raises
    CaptureError naming ``camera=`` when none opens there or it gives no frame."""
    cv2 = _cv2()
    _check_capacity(queue_capacity)
    if isinstance(index, bool) or not isinstance(index, int) or index < 0:
        raise ValueError(f"camera= {index!r}: expected a camera index of 0 or more")
    capture = cv2.VideoCapture()
    try:
        with _stderr_dropped_on_failure():
            if not (capture.open(index) and capture.isOpened()):
                raise CaptureError(f"camera= {index}: no camera opens at this index")
            started_s = time.perf_counter()
            while not capture.grab():
                if time.perf_counter() - started_s > FIRST_FRAME_TIMEOUT_S:
                    raise CaptureError(f"camera= {index}: it opened but gave no frame in {FIRST_FRAME_TIMEOUT_S:g} s")
    except CaptureError:
        capture.release()
        raise
    return VideoSession(capture, f"camera {index}", False, queue_capacity)


def _position_s(cv2, capture) -> float:
    """The time of the frame just read, in the file's own clock."""
    return capture.get(cv2.CAP_PROP_POS_MSEC) / 1000.0


def _check_capacity(queue_capacity: int) -> None:
    if isinstance(queue_capacity, bool) or not isinstance(queue_capacity, int) or queue_capacity < 1:
        raise ValueError(f"queue_capacity: expected at least 1 frame, got {queue_capacity!r}")


__all__ = ["VideoFrame", "VideoSession", "VideoStats", "open_camera", "open_video"]
