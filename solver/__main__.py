"""Command line: `python -m solver run CONFIG.yaml --out OUT.nc [--set key.sub=value ...] [--resume]`,
`python -m solver draw CONFIG.yaml --out geometry.png`."""
import argparse
import logging
import sys

from .config import COMMON, ConfigError, describe, keys_markdown, load
from .logs import setup_logging
from .run import run
from .timestep import BlowUp
from .scenes import SCENES

EXIT_CONFIG, EXIT_BLOWUP = 2, 3


def parser():
    keys = "\n".join(describe(COMMON))
    scenes = "\n".join(f"scene.type = {name}:\n" + "\n".join(describe(m.SCHEMA, "scene."))
                       for name, m in SCENES.items())
    p = argparse.ArgumentParser(prog="python -m solver", formatter_class=argparse.RawDescriptionHelpFormatter,
                                description="heartpump immersed-boundary solver",
                                epilog="config keys:\n" + keys + "\n\n" + scenes)
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run one simulation and write a NetCDF file",
                       formatter_class=argparse.RawDescriptionHelpFormatter, epilog="config keys:\n" + keys)
    r.add_argument("config", help="YAML config file")
    r.add_argument("--out", required=True, help="output NetCDF path (written atomically at the end)")
    r.add_argument("--set", action="append", default=[], metavar="KEY.SUB=VALUE",
                   help="override a config key (value parsed as YAML); repeatable")
    r.add_argument("--resume", action="store_true", help="continue from OUT.nc.ckpt.npz if it exists")
    r.add_argument("--log", default=None, help="also write the log to this file")
    sub.add_parser("keys", help="print every config key as a markdown table")
    d = sub.add_parser("draw", help="draw the scene geometry")
    d.add_argument("config")
    d.add_argument("--out", required=True, help="PNG/PDF path")
    d.add_argument("--set", action="append", default=[], metavar="KEY.SUB=VALUE")
    mv = sub.add_parser("movie", help="a movie of a run that stored markers (and fields): tube, muscle activation, "
                        "vorticity, U*(t)")
    mv.add_argument("run", help="run NetCDF (output.markers: true; fields u, v, omega optional)")
    mv.add_argument("--out", required=True, help="beat.gif, or beat.mp4 (extra `movie`: imageio-ffmpeg)")
    mv.add_argument("--fps", type=int, default=12, help="frames per second")
    return p


def main(argv=None):
    args = parser().parse_args(argv)
    if args.command == "keys":
        print(keys_markdown())
        return 0
    if args.command == "movie":
        return movie(args)
    setup_logging(getattr(args, "log", None))
    try:
        cfg = load(args.config, args.set)
    except ConfigError as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_CONFIG
    except (OSError, ValueError) as e:
        print(f"error: config {args.config}: {e}", file=sys.stderr)
        return EXIT_CONFIG
    if args.command == "draw":
        from .draw import draw          # matplotlib is loaded only to draw
        draw(cfg, args.out)
        return 0
    try:
        run(cfg, args.out, resume=args.resume)
    except ConfigError as e:          # refused while building the scene, before the first step
        print(f"error: {e}", file=sys.stderr)
        return EXIT_CONFIG
    except BlowUp as e:
        logging.getLogger("solver").error("%s", e)
        print(f"error: {e}", file=sys.stderr)
        return EXIT_BLOWUP
    return 0


def movie(args):
    from . import movie as mv               # matplotlib is loaded only to draw
    from .picture import NoMarkers
    try:
        frames = mv.make(args.run, args.out, fps=args.fps)
    except (mv.NotARun, NoMarkers, mv.MissingExtra, ValueError, OSError) as e:
        print(f"error: {args.run}: {e}", file=sys.stderr)
        return EXIT_CONFIG
    print(f"wrote {args.out} ({frames} frames)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
