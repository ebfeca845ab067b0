"""``python -m arkit``: the ``arkit`` command."""

import sys

if __name__ == "__main__":
    try:
        from .cli import main
    except KeyboardInterrupt:  # Ctrl-C in the instant before main() takes over
        sys.stderr.write("arkit: interrupted\n")
        sys.exit(130)
    sys.exit(main())
