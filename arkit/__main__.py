"""``python -m arkit``: the ``arkit`` command."""

import sys

if __name__ == "__main__":
    try:  # run() handles Ctrl-C itself; this covers the instants before its first statement
        from .cli import run

        code = run()
    except KeyboardInterrupt:
        sys.stderr.write("arkit: interrupted\n")
        code = 130
    sys.exit(code)
