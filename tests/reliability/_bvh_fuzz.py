"""Malformed BVH files for fuzzing ``read_bvh``: mutations of a real file and synthetic ones.

Every generator takes a ``random.Random``, so the same code runs under hypothesis
(``st.randoms()``, which records and shrinks the choices) and in a plain seeded loop
(``benchmarks/fuzz_bvh.py`` and the fast 10,000-case test). :func:`check` reads one input
and classifies what happened; anything but a parse or a ``BVHFormatError`` naming a line
(or a ``DataFormatError``) is a failure.
"""

from __future__ import annotations

import random
import re
import time
from pathlib import Path

from arkit import datasets
from arkit.errors import BVHFormatError, DataFormatError
from arkit.io import read_bvh
from arkit.io.bvh import _decode

#: The bundled CMU 02_01 walk cut to its hierarchy and 4 frames (the full file is 326 kB).
_LINES = datasets.path("cmu_02_01").read_text().split("\n")
_MOTION = _LINES.index("MOTION")
BASE = "\n".join(_LINES[:_MOTION] + ["MOTION", "Frames: 4", "Frame Time: 0.008333"]
                 + _LINES[_MOTION + 3:_MOTION + 7]) + "\n"

CHANNELS = ("Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation")
JUNK = ("nan", "inf", "-inf", "1e999", "x", "", "-", "1_0", "0x1f", "{", "}", "{ {", "MOTION", "ROOT", "JOINT",
        "End", "Site", "End Site", "CHANNELS", "OFFSET", "Frames:", "Frame Time:", "\u0663", "\x00", "1.2.3",
        "+-1", "Xrotation", "Wrotation", "\t", "HIERARCHY", "#", "1,5", "١٢", "\ufeff", "\u2028", "\x85")
FRAME_COUNTS = ("0", "-1", "1", "3", "5", "4.0", "1e3", "abc", "", "10000000000000000", str(10**30), "+4", "٤")
FRAME_TIMES = ("0", "-1", "1e-300", "1e300", "nan", "inf", "x", "0.0083333", "1e-7", "0x1", "")


def _number(r: random.Random) -> str:
    return r.choice([f"{r.uniform(-400, 400):.6f}", str(r.randint(-10, 10)), f"{r.uniform(-1, 1):.3e}",
                     r.choice(JUNK) if r.random() < 0.05 else "0.0"])


def synthetic(r: random.Random) -> str:
    """A small BVH: a random tree (sometimes one deep chain), random channels, a few frames."""
    deep = r.random() < 0.03
    n_joints = r.randint(300, 2000) if deep else r.randint(1, 8)
    lines, columns, depth_open = ["HIERARCHY"], 0, 0
    for j in range(n_joints):
        kind = "ROOT" if j == 0 else "JOINT"
        if j and not deep:  # close some blocks: siblings instead of a chain
            for _ in range(r.randint(0, depth_open - 1)):
                lines.append("}")
                depth_open -= 1
        brace_inline = r.random() < 0.2
        lines.append(f"{kind} j{j}" + (" {" if brace_inline else ""))
        if not brace_inline:
            lines.append("{")
        depth_open += 1
        chans = r.sample(CHANNELS, r.randint(0 if j else 1, 6 if j == 0 else 3)) if not deep else ["Zrotation"]
        order = [f"OFFSET {_number(r)} {_number(r)} {_number(r)}", f"CHANNELS {len(chans)} {' '.join(chans)}"]
        if r.random() < 0.1:
            order.reverse()
        lines += order
        columns += len(chans)
        if r.random() < 0.3 and not deep:
            lines += ["End Site", "{", f"OFFSET {_number(r)} 1 0", "}"]
    lines += ["}"] * depth_open
    frames = r.randint(0, 5)
    header = frames if r.random() < 0.8 else r.choice([frames + 1, max(frames - 1, 0), 10**15])
    lines += ["MOTION", f"Frames: {header}", f"Frame Time: {r.choice(['0.0083333', '0.033333', '0.01'])}"]
    lines += [" ".join(_number(r) for _ in range(columns)) for _ in range(frames)]
    return "\n".join(lines) + ("\n" if r.random() < 0.9 else "")


def _tokens_line(r: random.Random, lines: list[str]) -> int:
    return r.randrange(len(lines)) if lines else 0


def mutate(r: random.Random, text: str) -> bytes:
    """One to three random mutations of ``text``; returns the bytes of the file."""
    lines = text.split("\n")
    for _ in range(r.randint(1, 3)):
        op = r.randrange(13)
        i = _tokens_line(r, lines)
        if op == 0:    # truncate at a character
            flat = "\n".join(lines)
            lines = flat[: r.randrange(len(flat) + 1)].split("\n")
        elif op == 1:  # truncate at a line
            lines = lines[: r.randrange(len(lines) + 1)]
        elif op == 2 and lines:  # drop a line
            del lines[i]
        elif op == 3 and lines:  # duplicate a line
            lines.insert(i, lines[i])
        elif op == 4 and len(lines) > 1:  # swap two lines
            j = _tokens_line(r, lines)
            lines[i], lines[j] = lines[j], lines[i]
        elif op == 5 and lines:  # replace a token
            toks = lines[i].split()
            if toks:
                toks[r.randrange(len(toks))] = r.choice(JUNK) if r.random() < 0.7 else _number(r)
                lines[i] = " ".join(toks)
        elif op == 6:  # lie about the frame count
            lines = [f"Frames: {r.choice(FRAME_COUNTS)}" if ln.startswith("Frames:") else ln for ln in lines]
        elif op == 7:  # a CHANNELS count that disagrees with its list
            cand = [k for k, ln in enumerate(lines) if ln.strip().startswith("CHANNELS")]
            if cand:
                k = r.choice(cand)
                toks = lines[k].split()
                if len(toks) < 2:  # an earlier mutation may have left "CHANNELS" without its count
                    toks.append("3")
                toks[1] = str(max(-1, int(toks[1]) + r.choice([-2, -1, 1, 2]))) if toks[1].lstrip("-").isdigit() \
                    else "3"
                lines[k] = " ".join(toks)
        elif op == 8:  # no MOTION section, or a brace gone
            target = r.choice(["MOTION", "{", "}"])
            cand = [k for k, ln in enumerate(lines) if ln.strip() == target]
            if cand:
                del lines[r.choice(cand)]
        elif op == 9:  # a junk line
            lines.insert(i, r.choice(JUNK) + (" " + _number(r) if r.random() < 0.5 else ""))
        elif op == 10:  # the frame time
            lines = [f"Frame Time: {r.choice(FRAME_TIMES)}" if ln.startswith("Frame Time") else ln for ln in lines]
        elif op == 11 and lines:  # a data line with one value more or fewer
            k = len(lines) - 1 - r.randrange(min(4, len(lines)))
            toks = lines[k].split()
            lines[k] = " ".join(toks[:-1] if toks and r.random() < 0.5 else toks + [_number(r)])
        else:  # flip bytes (may leave invalid UTF-8 or new line breaks)
            raw = bytearray("\n".join(lines).encode())
            for _ in range(r.randint(1, 4)):
                if raw:
                    raw[r.randrange(len(raw))] ^= 1 << r.randrange(8)
            return bytes(raw)
    return "\n".join(lines).encode()


def generate(r: random.Random) -> tuple[str, bytes]:
    """One fuzz input and the name of its source: mutated CMU, mutated synthetic, or synthetic."""
    u = r.random()
    if u < 0.45:
        return "mutated CMU 02_01", mutate(r, BASE)
    if u < 0.85:
        return "mutated synthetic", mutate(r, synthetic(r))
    return "synthetic", synthetic(r).encode()


_LINE = re.compile(r"^[^\n]+, line (\d+): ")


def check(raw: bytes, path: Path, *, time_limit: float = 1.0) -> str:
    """Read ``raw`` through ``read_bvh`` and return the outcome ("parsed" or the error's gist).

    Raises AssertionError for anything the issue forbids: another exception type, a
    BVHFormatError that names no line (or a line the file does not have), a parse with the
    wrong shape or non-finite values, or a read slower than ``time_limit`` seconds.
    """
    import numpy as np

    path.write_bytes(raw)
    n_lines = len(_decode(raw).split("\n"))
    start = time.perf_counter()
    try:
        frame = read_bvh(path)
        outcome = "parsed"
    except BVHFormatError as exc:
        match = _LINE.match(str(exc))
        assert match, f"BVHFormatError without a line: {exc}"
        assert 1 <= int(match.group(1)) <= n_lines, f"line {match.group(1)} of {n_lines}: {exc}"
        outcome = _gist(str(exc)[match.end():])
    except DataFormatError as exc:
        outcome = "DataFormatError: " + _gist(str(exc))
    elapsed = time.perf_counter() - start
    assert elapsed < time_limit, f"read_bvh took {elapsed:.2f} s"
    if outcome == "parsed":
        sk = frame.attrs["skeleton"]
        assert frame.shape[1] == len(sk.columns) and np.isfinite(frame.to_numpy()).all()
    return outcome


def _gist(message: str) -> str:
    """The kind of error, without the specifics (names, numbers) that make every message unique."""
    message = re.sub(r"'[^']*'|\"[^\"]*\"", "'...'", message)
    message = re.sub(r"\(line \d+\)|\(lines [\d-]+\)|line \d+", "line N", message)
    message = re.sub(r"-?\d+(\.\d+)?(e[+-]?\d+)?", "N", message)
    return message.split(";")[0].split(":")[0].strip()[:70]
