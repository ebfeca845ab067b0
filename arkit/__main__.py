"""``python -m arkit``: the ``arkit`` command (arkit.cli installs its Ctrl-C handling on import)."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
