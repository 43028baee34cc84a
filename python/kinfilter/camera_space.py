"""The camera space of the live skeletons: Kinect v2's, on the depth path and on the video path.

The core's body model is chiral: its anatomical axes are right-handed (forward = up x right,
right = the right hip minus the left; cpp/src/place_limbs.cpp), and its left side mirrors the
right's ``out``. A skeleton given in a left-handed frame is the mirror image of the performer
with its labels kept, which no valid pose fits: the filter then corrects it badly (its forward
points out of the performer's back, and each side has the other's limits). So every frame a
live path gives the filter is a rotation of the real world: **Kinect v2's camera space**, x to
the camera's left (as the camera looks out: an unmirrored image's left), y up, z away from the
camera along its optical axis, metres; right-handed, as Kinect v2's and Azure Kinect's are.

- Depth path: OpenNI2's world coordinates of an unmirrored depth map (x to the image's right,
  y up, z away) are left-handed, so x is negated (``FROM_OPENNI2_WORLD``). A device that mirrors
  its images (OpenNI2's stream mirroring) gives MediaPipe a mirror image, whose left and right
  it labels as the mirror person's: that body is mirrored too, so kinfilter's capture asks a
  device to stop mirroring and refuses one that will not (docs/guide/live.md).
- Video path: MediaPipe's world landmarks (x to the image's right, y down, z away; right-handed)
  turned 180 degrees about z (``FROM_MEDIAPIPE_WORLD``), rather than about x (x right, y up, z
  toward the camera): z stays the depth away from the camera, so both paths have the same axes
  (they differ only in the origin: the camera there, the hips here) and the view one convention.
- The depth check (``DepthIntrinsics``) projects in OpenNI2's frame, u = cx + fx x / z. In a
  frame whose x is to the left the same camera counts its columns from the right: the depth
  map mirrored (as a Kinect v2's own depth map is) with the optical axis at column
  W - 1 - cx, where u' = (W - 1 - cx) + fx x' / z is exactly column W - 1 - u
  (``depth_image``), so the check reads the pixels the landmarks were lifted from.
"""

from __future__ import annotations

import numpy as np

from kinfilter import _core

# Per-axis signs, applied as `positions * FROM_...`: both are diagonal.
# OpenNI2's world (x image-right, y up, z away; left-handed) to Kinect v2's camera space.
FROM_OPENNI2_WORLD = np.array([-1.0, 1.0, 1.0])
# MediaPipe's world landmarks (x image-right, y down, z away) to it: 180 degrees about z.
FROM_MEDIAPIPE_WORLD = np.array([-1.0, -1.0, 1.0])


def mirrored_intrinsics(intrinsics: _core.DepthIntrinsics) -> _core.DepthIntrinsics:
    """The depth camera ``intrinsics`` (OpenNI2's frame) for Kinect v2's camera space and the
    depth map mirrored left to right: the same focal lengths and row, the optical axis's column
    counted from the right."""
    return _core.DepthIntrinsics(width_px=intrinsics.width_px, height_px=intrinsics.height_px,
                                 fx_px=intrinsics.fx_px, fy_px=intrinsics.fy_px,
                                 cx_px=intrinsics.width_px - 1 - intrinsics.cx_px, cy_px=intrinsics.cy_px)


def depth_image(depth: _core.DepthImage) -> _core.DepthImage:
    """The depth check's frame for skeletons in Kinect v2's camera space: ``depth``, a depth map
    as the camera gave it (unmirrored) with its OpenNI2 intrinsics (``Session.depth_image``),
    mirrored left to right (a copy: the check needs a C-contiguous map)."""
    mirrored = np.ascontiguousarray(np.asarray(depth.depth_mm)[:, ::-1])
    return _core.DepthImage(mirrored, mirrored_intrinsics(depth.intrinsics))


__all__ = ["FROM_MEDIAPIPE_WORLD", "FROM_OPENNI2_WORLD", "depth_image", "mirrored_intrinsics"]
