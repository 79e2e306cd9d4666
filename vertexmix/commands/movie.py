"""``vertexmix movie TRAJ.h5 --out movie.mp4|movie.gif``: a trajectory as a movie.

Cells are coloured by type or by a per-cell quantity (shape index, area, local DP) on a
colour scale fixed for the whole movie; each frame shows the simulated time. GIF needs
only imageio; MP4 uses the ffmpeg binary of imageio-ffmpeg. Both come with
``pip install "vertexmix[movie]"``. See docs/export.md.
"""

from __future__ import annotations

import sys

from .common import add_json_flag, emit
from .export import add_frames_arg


def register(sub) -> None:
    p = sub.add_parser("movie", help="a trajectory as an MP4 or GIF movie",
                       description=__doc__.split("\n\n")[0])
    p.add_argument("trajectory", metavar="TRAJ.h5", help="a vertexmix trajectory file")
    p.add_argument("--out", required=True, metavar="FILE",
                   help="the movie: .mp4 (H.264, needs imageio-ffmpeg) or .gif")
    p.add_argument("--color-by", default="type", choices=("type", "q", "area", "local_dp"),
                   help="cell colours: type, shape index q = P/sqrt(A), area, or local DP "
                        "(default type)")
    add_frames_arg(p)
    p.add_argument("--fps", type=float, default=10.0, metavar="F",
                   help="frames per second of the movie (default 10)")
    p.add_argument("--width", type=int, default=720, metavar="PX",
                   help="width in pixels, rounded up to a multiple of 16 (default 720)")
    p.add_argument("--range", type=float, nargs=2, default=None, metavar=("LO", "HI"),
                   help="colour scale of q or area (default: 1st to 99th percentile over "
                        "the frames shown; local DP is always -1 to 1)")
    p.add_argument("--no-progress", action="store_true", help="no progress line on stderr")
    add_json_flag(p)
    p.set_defaults(func=main)


def main(args) -> int:
    from ..movie import write_movie

    summary = write_movie(args.trajectory, args.out, color_by=args.color_by,
                          frames=args.frames, fps=args.fps, width=args.width,
                          value_range=args.range,
                          progress=not (args.no_progress or args.json) and sys.stderr.isatty())
    emit(summary, args.json, title=f"movie of {args.trajectory}")
    return 0
