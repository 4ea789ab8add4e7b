"""``servotraj animate DIR``: a GIF of a coop, mintime or program plan, the machines moving and the path traced."""
from __future__ import annotations

import argparse
import json

from ..animate import DEFAULT_FPS, DEFAULT_MAX_FRAMES, animate_dir
from ..errors import InputError


def _positive_int(flag: str):
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{flag} must be a whole number, got {text!r}") from None
        if value <= 0:
            raise argparse.ArgumentTypeError(f"{flag} must be > 0, got {value}")
        return value
    return parse


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``animate`` subcommand to ``sub``."""
    p = sub.add_parser("animate", help="write a GIF of a coop, mintime or program plan",
                       description="Animate the plan in DIR (written by `servotraj coop`, `servotraj mintime` or "
                                   "`servotraj program`): the arms, or the tool and the workpiece, moving, and the "
                                   "relative path traced. trajectory.csv is read a piece at a time; a long plan is "
                                   "drawn through every k-th sample (at most 65 536 of them).")
    p.add_argument("dir", metavar="DIR", help="a plan folder written by coop, mintime or program")
    p.add_argument("--out", metavar="FILE.gif", default=None, help="GIF to write (default DIR/animation.gif)")
    p.add_argument("--fps", type=_positive_int("--fps"), default=DEFAULT_FPS,
                   help=f"frames per second of the GIF (default {DEFAULT_FPS})")
    p.add_argument("--max-frames", type=_positive_int("--max-frames"), default=DEFAULT_MAX_FRAMES,
                   help=f"at most this many frames, spread evenly in time (default {DEFAULT_MAX_FRAMES})")
    p.add_argument("--quiet", action="store_true", help="print nothing but errors")
    p.add_argument("--json", action="store_true", help="print what was written as JSON on stdout")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Write the GIF and say where it is."""
    if args.max_frames < 2:
        raise InputError(f"--max-frames: need at least 2 frames, got {args.max_frames}")
    path = animate_dir(args.dir, args.out, fps=args.fps, max_frames=args.max_frames, quiet=args.quiet or args.json)
    from PIL import Image

    with Image.open(path) as im:
        frames, size = getattr(im, "n_frames", 1), im.size
    if args.json:
        print(json.dumps({"gif": str(path), "frames": frames, "fps": args.fps, "size_px": list(size)}, indent=2))
    elif not args.quiet:
        print(f"wrote {path} ({frames} frames at {args.fps} fps, {size[0]}x{size[1]} px)")
    return 0
