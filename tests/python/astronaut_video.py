"""A short video made from the live tests' photograph (astronaut_scene: scikit-image's
``astronaut``): the photograph moved across a grey 640 x 480 canvas and scaled from 60 % to 90 %
of its size and back, as a person who walks across and toward a webcam, written as MJPG in an
.avi at 30 fps with OpenCV (the codec every OpenCV build writes and reads)."""

from pathlib import Path

import numpy as np

import astronaut_scene

WIDTH_PX, HEIGHT_PX = 640, 480
FPS = 30.0
SCALES = (0.6, 0.9)  # of the 512-pixel photograph: 307 to 461 pixels high, inside the canvas
BACKGROUND = 128


def frames_rgb(count: int) -> list:
    """``count`` (480, 640, 3) uint8 RGB frames: frame k has the photograph scaled by a triangle
    wave between SCALES and its top-left corner moving right, then back."""
    import cv2
    from PIL import Image

    photo = np.asarray(Image.open(astronaut_scene.IMAGE).convert("RGB"))
    out = []
    for k in range(count):
        phase = 1.0 - abs(1.0 - 2.0 * k / max(count - 1, 1))  # 0 -> 1 -> 0
        size_px = int(round(astronaut_scene.SIZE_PX * (SCALES[0] + (SCALES[1] - SCALES[0]) * phase)))
        scaled = cv2.resize(photo, (size_px, size_px), interpolation=cv2.INTER_AREA)
        left_px = int(round((WIDTH_PX - size_px) * phase))
        top_px = HEIGHT_PX - size_px  # she stands on the frame's bottom edge, as the photograph cuts her
        frame = np.full((HEIGHT_PX, WIDTH_PX, 3), BACKGROUND, np.uint8)
        frame[top_px:top_px + size_px, left_px:left_px + size_px] = scaled
        out.append(frame)
    return out


def write_video(path: Path, count: int = 30) -> Path:
    """The video of ``count`` frames at ``path`` (an .avi)."""
    import cv2

    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), FPS, (WIDTH_PX, HEIGHT_PX))
    assert writer.isOpened(), f"OpenCV cannot write MJPG to {path}"
    for frame in frames_rgb(count):
        writer.write(cv2.cvtColor(frame, cv2.COLOR_RGB2BGR))
    writer.release()
    return path
