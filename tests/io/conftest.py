"""Fixtures for the io tests."""

from pathlib import Path

import pytest


@pytest.fixture
def write_bvh(tmp_path):
    """Write BVH text to a temporary file and return its path."""

    def write(text: str, name: str = "test.bvh") -> Path:
        path = tmp_path / name
        path.write_bytes(text.encode())
        return path

    return write
