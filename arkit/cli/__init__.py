"""The ``arkit`` command line: thin wrappers over the library.

Exit codes: 0 success, 1 a data or output error (one line says what was wrong with the
input or which output path could not be written), 2 a usage error, 130 interrupted (Ctrl-C).

Start-up is kept short: this module imports only the standard library, and only the
module of the command being run is imported (``arkit --help`` imports none of them).
"""

from __future__ import annotations

import os
import sys

# Ctrl-C: Python's own SIGINT handler raises KeyboardInterrupt, and main() catches it around
# everything it does (the command's imports included), after the output plan has removed its
# staging folder: one line, exit 130. No handler is installed here, so that importing arkit.cli
# (in Jupyter, in tests) leaves the host's Ctrl-C alone.

__all__ = ["COMMANDS", "build_parser", "main", "run"]

#: each command, its module and its one-line help (the module is imported only when it runs)
COMMANDS = {
    "demo": "run the main job on the bundled CMU walk",
    "fit": "compare Levinson, least squares and Burg by an information criterion",
    "predict": "predict channels through a gap (causal AR-Kalman or vector AR)",
    "track": "track joint angles through a video with the gradient tracker",
    "batch": "fit AR models to every BVH/CSV/.mot file in a folder",
}


def _command_in(argv: list[str]) -> str | None:
    """The command word of ``argv`` (the first word that is not an option of ``arkit`` itself)."""
    for word in argv:
        if word == "--":
            return None
        if not word.startswith("-"):
            return word if word in COMMANDS else None
    return None


def build_parser(commands=tuple(COMMANDS)):
    """The parser of ``arkit``, with the full parsers of ``commands`` (their modules are imported)
    and the other commands as one-line entries of ``arkit --help``."""
    import argparse
    import importlib

    parser = argparse.ArgumentParser(
        prog="arkit",
        description="Predict human joint angles through occlusion with AR models and Kalman filters.",
        epilog="run 'arkit COMMAND --help' for the options and an example of each command")
    parser.add_argument("-v", "--verbose", action="store_true", help="log progress details and show "
                        "the traceback of an unexpected error")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, text in COMMANDS.items():
        if name in commands:
            importlib.import_module(f".{name}", __name__).add_parser(sub)
        else:
            sub.add_parser(name, help=text, add_help=False)
    return parser


def _interrupted(exc: BaseException) -> bool:
    """Whether ``exc`` is, or was raised while handling, a Ctrl-C (numpy, for one, turns a
    KeyboardInterrupt during its import into an ImportError)."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return False


def run() -> int:
    """The ``arkit`` process (the console script and ``python -m arkit``): :func:`main`, and after
    a Ctrl-C, exit 130 without the interpreter's shutdown.

    A Ctrl-C that lands while a C extension is imported (scipy's, matplotlib's) can make CPython's
    shutdown end the process by SIGINT (status -2), or abort it, although :func:`main` handled the
    interrupt and printed its line. So once the streams are flushed the process leaves through
    ``os._exit(130)`` -- unless it started worker processes (``arkit batch``), whose clean-up needs
    the normal exit. In-process callers use :func:`main`, which only returns the code.
    """
    code = main()
    if code == 130 and "multiprocessing" not in sys.modules:
        import os

        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except (OSError, ValueError):
                pass
        os._exit(130)
    return code


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``arkit`` command."""
    label = "arkit"
    try:  # first thing: a Ctrl-C from here on is one line and exit 130
        argv = sys.argv[1:] if argv is None else list(argv)
        command = _command_in(argv)
        label = f"arkit {command}" if command else "arkit"
        return _main(argv, command, label)
    except BaseException as exc:
        if not _interrupted(exc):
            raise
        try:
            sys.stderr.write(f"{label}: interrupted\n")
            sys.stderr.flush()
        except (OSError, ValueError):
            pass
        return 130


def _main(argv: list[str], command: str | None, label: str) -> int:
    parser = build_parser((command,) if command else ())
    args = parser.parse_args(argv)
    if not getattr(args, "run", None):
        parser.print_help(sys.stderr)
        return 2
    import logging

    from ..errors import ArkitError

    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")
    try:
        return args.run(args)
    except ArkitError as exc:
        print(f"{label}: error: {exc}", file=sys.stderr)
        return 1
    except BrokenPipeError:  # output piped into head and the like
        try:
            sys.stdout = open(os.devnull, "w")  # no second error when Python flushes stdout at exit
        except OSError:
            pass
        return 0
    except OSError as exc:  # a file the command reads or writes, named by the OS error
        text = f"{exc.filename}: {exc.strerror}" if exc.filename and exc.strerror else str(exc)
        print(f"{label}: error: {text}", file=sys.stderr)
        return 1
    except (MemoryError, RecursionError) as exc:
        print(f"{label}: error: out of memory ({type(exc).__name__}); try a shorter input", file=sys.stderr)
        return 1
    except Exception as exc:  # a bug: one line, and the traceback with -v
        if args.verbose or _interrupted(exc):
            raise
        print(f"{label}: internal error: {type(exc).__name__}: {exc} (rerun with -v for the traceback, "
              "and please report it)", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
