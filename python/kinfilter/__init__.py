"""kinfilter: skeleton-tracker output made physically possible (Calderita et al., Sensors 2013)."""

from importlib import metadata as _metadata

from kinfilter import capture
from kinfilter._core import CaptureError, DepthImage, DepthIntrinsics, profile_names
from kinfilter.config import Config
from kinfilter.filter import Filter, Pose, Trajectory
from kinfilter.formats import OUTPUT_FORMATS, Recording, read, write
from kinfilter.multi import MultiFilter
from kinfilter.performer import load_performer, save_performer

__all__ = ["CaptureError", "Config", "DepthImage", "DepthIntrinsics", "Filter", "MultiFilter", "OUTPUT_FORMATS",
           "Pose", "Recording", "Trajectory", "capture", "profile_names", "load_performer", "read", "save_performer", "write"]
__version__ = _metadata.version("kinfilter")  # from CMakeLists.txt, through the package metadata


def __getattr__(name: str):
    # kinfilter 0.1's name of DepthImage, until 0.3.
    if name == "DepthFrame":
        from kinfilter._renamed import warn_renamed

        warn_renamed("kinfilter.DepthFrame", "kinfilter.DepthImage")
        return DepthImage
    raise AttributeError(f"module 'kinfilter' has no attribute {name!r}")
