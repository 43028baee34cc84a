"""``kinfilter capture list | record | info``: OpenNI2 devices and .oni recordings."""

from __future__ import annotations

import argparse


def _capture_list(args: argparse.Namespace) -> int:
    from kinfilter import capture

    if args.openni2:
        capture.use_openni2(args.openni2)
    found = capture.devices()
    print(f"OpenNI2: {capture.openni2_library()}")
    if not found:
        print("no OpenNI2 device attached")
    for d in found:
        print(f"{d.uri}\t{d.vendor}\t{d.name}")
    return 0


def _capture_record(args: argparse.Namespace) -> int:
    from kinfilter import capture

    if args.openni2:
        capture.use_openni2(args.openni2)
    held = capture.record(args.uri, args.out, args.frames, timeout_s=args.timeout, color=not args.no_color)
    print(f"recorded {held} depth frames from {args.uri or 'the first device'} to {args.out}")
    return 0


def _capture_info(args: argparse.Namespace) -> int:
    from kinfilter import capture

    if args.openni2:
        capture.use_openni2(args.openni2)
    rec = capture.info(args.file)
    print(f"{rec.path}: {rec.frame_count} depth frames, {rec.nominal_duration_s:.3f} s at the recorded rate")
    for sensor, width, height, fps, pixel_format, frames in rec.streams:
        print(f"  {sensor:6s} {width}x{height} @ {fps} Hz {pixel_format}, {frames} frames")
    return 0


def _timeout_s(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected seconds, got {text!r}") from None
    if not value >= 0.0:  # NaN too
        raise argparse.ArgumentTypeError(f"expected seconds >= 0, got {text}")
    return value


def _oni_path(text: str) -> str:
    if not text.lower().endswith(".oni"):
        raise argparse.ArgumentTypeError(f"expected a file name ending in .oni, got {text!r}")
    return text


def add_command(commands) -> None:
    """``kinfilter capture list | record URI OUT.oni --frames N | info FILE.oni``."""
    from kinfilter.cli_common import count_of

    group = commands.add_parser("capture", help="OpenNI2 devices and .oni recordings")
    sub = group.add_subparsers(dest="capture_command", required=True)
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--openni2", metavar="LIB", default=None,
                        help="libOpenNI2.so.0 to load (its drivers beside it); default: the system's")
    listing = sub.add_parser("list", parents=[common], help="list attached OpenNI2 devices")
    listing.set_defaults(run=_capture_list)
    rec = sub.add_parser("record", parents=[common], help="record depth (and colour) frames to .oni")
    rec.add_argument("uri", help="device URI ('' for the first device)")
    rec.add_argument("out", type=_oni_path, help="output .oni file")
    rec.add_argument("--frames", type=count_of("frame", "frames"), required=True, help="depth frames to record, at least 1")
    rec.add_argument("--timeout", type=_timeout_s, default=10.0, help="seconds to wait for each frame")
    rec.add_argument("--no-color", action="store_true", help="record depth only")
    rec.set_defaults(run=_capture_record)
    info = sub.add_parser("info", parents=[common], help="streams, modes, frame count and duration of .oni")
    info.add_argument("file", type=_oni_path, help="an .oni recording")
    info.set_defaults(run=_capture_info)
