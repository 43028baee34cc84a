"""``kinfilter live [URI | file.oni | --video FILE | --camera N] [--view] [--save OUT.rrd] [--out
FILE]``: capture, MediaPipe skeletons, a filter per person, and the view or a file, with the rate,
each stage's time and the dropped frames on stderr while it runs. Ctrl-C stops it and still writes
the output whole."""

from __future__ import annotations

import argparse
import signal
import sys
import threading
from pathlib import Path


def _live(args: argparse.Namespace) -> int:
    from kinfilter import capture, live
    from kinfilter.config import Config
    from kinfilter.view import has_display

    if args.openni2:
        capture.use_openni2(args.openni2)
    view, save = None, None
    if args.save is not None:
        view, save = "save", Path(args.save)
    elif args.view:
        # As `kinfilter view`: without a display the recording goes to a file instead.
        view, save = ("spawn", None) if has_display() else ("save", Path("kinfilter_live.rrd"))
    stop = threading.Event()
    # Ctrl-C asks the loop to stop between frames, so the filters are flushed and the file written.
    previous = signal.signal(signal.SIGINT, lambda signum, frame: stop.set())
    interactive = sys.stderr.isatty()

    def show(status) -> None:
        end = "\r" if interactive else "\n"
        print(f"live: {status.line()}", end=end, file=sys.stderr, flush=True)

    try:
        result = live.run(args.uri, video=args.video, camera=args.camera, out=None if args.out is None else Path(args.out), view=view, save=save,
                          config=None if args.config is None else Config.load(args.config),
                          queue_capacity=args.queue, stop=stop, on_status=show)
    finally:
        signal.signal(signal.SIGINT, previous)
    if interactive:
        print(file=sys.stderr)
    s = result.status
    how = "stopped by Ctrl-C" if stop.is_set() else "the video ended" if args.video else "the recording ended"
    print(f"live: {how} after {s.elapsed_s:.1f} s: {s.frames} frames read, {s.with_person} with a person, "
          f"{s.poses} filtered poses; captured {s.captured}, dropped {s.dropped} (full queue), skipped {s.skipped} (device)")
    for path in result.written:
        print(f"wrote {path}")
    if save is not None:
        print(f"saved {save}: open it with `rerun {save}`")
    if args.out is not None and not result.written:
        print(f"kinfilter: error: nobody was found in {s.frames} frames: nothing written to {args.out}", file=sys.stderr)
        return 2
    return 0


def add_command(commands) -> None:
    from kinfilter.cli_common import count_of

    def camera_index(text: str) -> int:
        if not text.isdigit():
            raise argparse.ArgumentTypeError(f"expected a camera index of 0 or more, got {text!r}")
        return int(text)

    command = commands.add_parser("live", help="filter an OpenNI2 camera, .oni recording, video or webcam live "
                                  "(MediaPipe skeletons)")
    source = command.add_mutually_exclusive_group()
    source.add_argument("uri", nargs="?", default="", help="OpenNI2 device URI or .oni file (default: the first device)")
    source.add_argument("--video", metavar="FILE", help="a video file instead (OpenCV reads it; no depth: "
                        "MediaPipe's world landmarks)")
    source.add_argument("--camera", metavar="N", type=camera_index,
                        help="an ordinary camera instead, by OpenCV's index (0 the first; no depth)")
    command.add_argument("--view", action="store_true", help="show the raw and filtered skeletons in the Rerun viewer")
    command.add_argument("--save", metavar="OUT.rrd", help="write the view to a Rerun recording instead")
    command.add_argument("--out", metavar="FILE", help="write the filtered poses (.csv .npz .json)")
    command.add_argument("--config", help="a kinfilter config TOML file")
    command.add_argument("--queue", type=count_of("frame", "frames"), default=8,
                         help="frames the capture queue holds before it drops the oldest (default 8)")
    command.add_argument("--openni2", metavar="LIB", default=None,
                         help="libOpenNI2.so.0 to load (its drivers beside it); default: the system's")
    command.set_defaults(run=_live)
