"""The scene the OpenNI2 test driver serves for the MediaPipe tests: scikit-image's `astronaut`
photograph (NASA's portrait of Eileen Collins, public domain; the file scikit-image's wheel
ships as ``skimage/data/astronaut.png``) as colour, and a depth map made for it
(registered to it, pixel for pixel): a wall behind, the person in front, the helmet she holds in
front of her, and a band of holes.

The landmarks were marked by hand on the image (x right, y down, pixels of the 512 x 512
photograph), looking at it zoomed with a 10-pixel grid, each joint where the suit shows it:
the shoulders at the top of the sleeve's seam, the right elbow where the sleeve's folds meet on
the arm's midline, the right wrist at the middle of the cuff where the glove's ring begins.
The suit is bulky, so these marks themselves are good to some 10 pixels. Her left elbow and
wrist are behind the helmet: not marked.
"""

from importlib import util
from pathlib import Path

import numpy as np

# Found beside the installed skimage package, which need not be imported for it.
IMAGE = Path(util.find_spec("skimage").submodule_search_locations[0]) / "data" / "astronaut.png"
IMAGE_SHA256 = "88431cd9653ccd539741b555fb0a46b61558b301d4110412b5bc28b5e3ea6cb5"  # scikit-image 0.26.0's
SIZE_PX = 512
# Her right side is the image's left.
MARKED_PX = {
    "right_shoulder": (108, 242),
    "left_shoulder": (305, 250),
    "right_elbow": (76, 414),
    "right_wrist": (143, 488),
}
HIDDEN = ("left_elbow", "left_wrist")
# At the driver's field of view (1.0 rad across 512 pixels) her shoulders, some 195 pixels apart,
# are 0.42 m wide at 1 m: the person stands at 1 m, the wall 1 m behind her.
WALL_MM = 2000
HELMET_MM = 800
HOLE_COLUMNS = 12  # the leftmost columns have no depth (the flag, as an absorbing surface would)
# The person's outline below the neck ring (her torso and right arm), clockwise from the ring.
BODY_OUTLINE_PX = ((100, 222), (70, 240), (45, 265), (30, 300), (18, 360), (14, 512), (370, 512),
                   (362, 330), (352, 292), (330, 262), (305, 238))


def person_mm(x_px):
    """The person's depth at column x: 1 m at her midline, rounding away to either side."""
    return 1000 + np.round(80.0 * ((np.asarray(x_px, dtype=np.float64) - 210.0) / 180.0) ** 2)


def depth_map_mm() -> np.ndarray:
    """(512, 512) uint16 millimetres, 0 = no depth."""
    from matplotlib.path import Path as Outline

    y, x = np.mgrid[0:SIZE_PX, 0:SIZE_PX]
    points = np.column_stack([x.ravel(), y.ravel()])
    body = Outline(BODY_OUTLINE_PX).contains_points(points).reshape(SIZE_PX, SIZE_PX)
    head = ((x - 222) / 78.0) ** 2 + ((y - 110) / 98.0) ** 2 <= 1.0
    ring = ((x - 210) / 100.0) ** 2 + ((y - 215) / 80.0) ** 2 <= 1.0
    helmet = (x - 395) ** 2 + (y - 470) ** 2 <= 125 ** 2
    depth = np.full((SIZE_PX, SIZE_PX), WALL_MM, dtype=np.float64)
    person = body | head | ring
    depth[person] = person_mm(x[person])
    depth[helmet] = HELMET_MM
    depth[:, :HOLE_COLUMNS] = 0
    return depth.astype(np.uint16)


def write_scene(folder: Path) -> tuple:
    """Writes the driver's files (binary PPM colour, 16-bit PGM depth) into folder; their paths."""
    import hashlib

    from PIL import Image

    # The landmarks were marked on this very file.
    assert hashlib.sha256(IMAGE.read_bytes()).hexdigest() == IMAGE_SHA256, f"{IMAGE}: not scikit-image 0.26.0's"
    rgb = np.asarray(Image.open(IMAGE).convert("RGB"))
    assert rgb.shape == (SIZE_PX, SIZE_PX, 3)
    color_path, depth_path = folder / "astronaut.ppm", folder / "astronaut_depth.pgm"
    color_path.write_bytes(b"P6\n%d %d\n255\n" % (SIZE_PX, SIZE_PX) + rgb.tobytes())
    depth_path.write_bytes(b"P5\n%d %d\n65535\n" % (SIZE_PX, SIZE_PX) + depth_map_mm().astype(">u2").tobytes())
    return color_path, depth_path


if __name__ == "__main__":  # examples/live_without_a_camera.sh: the scene's files into a folder
    import sys

    out = Path(sys.argv[1])
    out.mkdir(parents=True, exist_ok=True)
    for path in write_scene(out):
        print(path)
