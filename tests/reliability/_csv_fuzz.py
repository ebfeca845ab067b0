"""Malformed joint-angle CSV files for fuzzing ``read_angles_csv`` and the command line.

As in _bvh_fuzz.py, generators take a ``random.Random``. :func:`check` reads one input and
classifies the outcome; anything but a frame or a ``DataFormatError`` naming the file is a
failure.
"""

from __future__ import annotations

import random
import re
import time
from pathlib import Path

import numpy as np

from arkit.errors import DataFormatError
from arkit.io import read_angles_csv

JUNK = ("nan", "NaN", "inf", "-inf", "1e999", "x", "", " ", "1,5", '"', '"1"', "1_0", "0x1f", "True", "1+2j",
        "\x00", "\ufeff", "--", "1e-400", "١", "\t", "time", "a", ";", "NULL", "#1")
TIMES = ("0", "-1", "1e300", "1e-12", "nan", "x", "", "0.1", "1e9", "2e9")


def valid(r: random.Random) -> str:
    """A well-formed CSV: a time column in seconds and 1 to 4 angle columns."""
    k = r.randint(1, 4)
    n = r.randint(2, 30)
    dt = r.choice([1 / 120, 1 / 30, 0.01, 0.5])
    names = r.sample(["RightArm_Xrotation", "knee", "a", "b", "hip/Zrotation", "x y"], k)
    t0 = r.choice([0.0, 0.0, 1.5, -2.0])
    rows = [",".join(["time", *names])]
    for i in range(n):
        vals = [f"{r.uniform(-180, 180):.4f}" if r.random() > 0.03 else "" for _ in range(k)]
        rows.append(",".join([f"{t0 + i * dt:.9g}", *vals]))
    return "\n".join(rows) + ("\n" if r.random() < 0.9 else "")


def mutate(r: random.Random, text: str) -> bytes:
    lines = text.split("\n")
    for _ in range(r.randint(1, 3)):
        op = r.randrange(11)
        i = r.randrange(len(lines)) if lines else 0
        if op == 0:
            flat = "\n".join(lines)
            lines = flat[: r.randrange(len(flat) + 1)].split("\n")
        elif op == 1 and lines:  # a field replaced by junk
            fields = lines[i].split(",")
            fields[r.randrange(len(fields))] = r.choice(JUNK)
            lines[i] = ",".join(fields)
        elif op == 2 and lines:  # a field more or fewer
            fields = lines[i].split(",")
            lines[i] = ",".join(fields[:-1] if r.random() < 0.5 else fields + [r.choice(JUNK + ("1.0",))])
        elif op == 3 and lines:  # duplicate or drop a row
            if r.random() < 0.5:
                lines.insert(i, lines[i])
            else:
                del lines[i]
        elif op == 4 and len(lines) > 2:  # swap rows (unsorted time)
            j = r.randrange(1, len(lines))
            lines[i], lines[j] = lines[j], lines[i]
        elif op == 5 and lines:  # the header: a duplicated or missing name
            head = lines[0].split(",")
            head[r.randrange(len(head))] = r.choice(["time", head[-1], "", "Time", "t"])
            lines[0] = ",".join(head)
        elif op == 6 and len(lines) > 1:  # a time value
            k = r.randrange(1, len(lines))
            fields = lines[k].split(",")
            fields[0] = r.choice(TIMES)
            lines[k] = ",".join(fields)
        elif op == 7:  # another delimiter or line ending
            sep = r.choice([";", "\t", " ", ", "])
            lines = [ln.replace(",", sep) for ln in lines] if r.random() < 0.5 else [ln + "\r" for ln in lines]
        elif op == 8:  # blank or junk lines
            lines.insert(i, r.choice(["", " ", "#comment", ",,,", '"unterminated']))
        elif op == 9:  # scale the times
            factor = r.choice([1e-9, 1e-6, 1e6, 1e12])
            out = [lines[0]]
            for ln in lines[1:]:
                fields = ln.split(",")
                try:
                    fields[0] = repr(float(fields[0]) * factor)
                except ValueError:
                    pass
                out.append(",".join(fields))
            lines = out
        else:
            raw = bytearray("\n".join(lines).encode())
            for _ in range(r.randint(1, 4)):
                if raw:
                    raw[r.randrange(len(raw))] ^= 1 << r.randrange(8)
            return bytes(raw)
    return "\n".join(lines).encode()


def generate(r: random.Random) -> tuple[str, bytes]:
    if r.random() < 0.85:
        return "mutated", mutate(r, valid(r))
    return "valid", valid(r).encode()


def check(raw: bytes, path: Path, *, time_limit: float = 1.0) -> str:
    """Read ``raw`` through ``read_angles_csv``; return "parsed" or the error's gist.

    Raises AssertionError for another exception type, an error that does not name the file,
    a frame without a uniform increasing time index or with infinite values, or a slow read.
    """
    path.write_bytes(raw)
    start = time.perf_counter()
    try:
        frame = read_angles_csv(path)
        outcome = "parsed"
    except DataFormatError as exc:
        assert str(exc).startswith(path.name) or str(exc).startswith(str(path)), f"file not named: {exc}"
        outcome = _gist(str(exc).split(":", 1)[-1])
    elapsed = time.perf_counter() - start
    assert elapsed < time_limit, f"read_angles_csv took {elapsed:.2f} s"
    if outcome == "parsed":
        values = frame.to_numpy(dtype=float)
        assert not np.isinf(values).any()
        step = np.diff(frame.index.asi8)
        assert len(frame) >= 2 and (step > 0).all() and (step == step[0]).all()
        assert frame.attrs["frame_rate"] > 0
    return outcome


def _gist(message: str) -> str:
    message = re.sub(r"'[^']*'|\"[^\"]*\"|\([^)]*\)", "'...'", message)
    message = re.sub(r"-?\d+(\.\d+)?(e[+-]?\d+)?", "N", message)
    return message.split(";")[0].strip()[:70]
