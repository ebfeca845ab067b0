"""The ``arkit`` command line: thin wrappers over the library.

Exit codes: 0 success, 1 a data error (the message says what was wrong with
the input), 2 a usage error.
"""

from __future__ import annotations

import argparse
import logging
import sys

from ..errors import ArkitError

__all__ = ["build_parser", "main"]


def build_parser() -> argparse.ArgumentParser:
    from . import batch, demo, fit, predict, track

    parser = argparse.ArgumentParser(
        prog="arkit",
        description="Predict human joint angles through occlusion with AR models and Kalman filters.",
        epilog="run 'arkit COMMAND --help' for the options and an example of each command")
    parser.add_argument("-v", "--verbose", action="store_true", help="log progress details")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module in (demo, fit, predict, track, batch):
        module.add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``arkit`` command."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "run", None):
        parser.print_help(sys.stderr)
        return 2
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")
    try:
        return args.run(args)
    except ArkitError as exc:
        print(f"arkit {args.command}: error: {exc}", file=sys.stderr)
        return 1
    except BrokenPipeError:  # output piped into head and the like
        sys.stderr.close()
        return 0
    except KeyboardInterrupt:
        print(f"arkit {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
