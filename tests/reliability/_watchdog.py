"""A watchdog for the reliability tests, so that a hang fails its test instead of the run.

Imported by each test module (``from _watchdog import watchdog``): a conftest.py here would
clash with tests/io/conftest.py when both folders are named on the command line.
"""

import signal

import pytest

#: No single reliability case may take longer than this (seconds).
WATCHDOG = 30


@pytest.fixture(autouse=True)
def watchdog():
    if not hasattr(signal, "SIGALRM"):
        yield
        return

    def expire(signum, frame):
        raise TimeoutError(f"the call did not return within {WATCHDOG} s (a hang)")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.alarm(WATCHDOG)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
