"""Unreadable video in the tracker (issue 7): corrupt files give a DataFormatError, or frames.

Small MJPG (.avi) and MPEG-4 (.mp4) videos are written with OpenCV, then truncated, their
bytes flipped (in the header and anywhere), ranges zeroed, or their header replaced.
``read_frames`` (which ``GradientTracker.track`` and ``track_video`` use for paths) must return
(T, H, W) uint8 frames or raise DataFormatError naming the file, within two seconds.
"""

import random
import time

import numpy as np
import pytest

from _watchdog import watchdog  # noqa: F401 (autouse)

from arkit.errors import DataFormatError

cv2 = pytest.importorskip("cv2")

VIDEO_EXAMPLES = 80


@pytest.fixture(scope="module")
def videos(tmp_path_factory):
    d = tmp_path_factory.mktemp("video")
    out = {}
    for name, fourcc in (("ok.avi", "MJPG"), ("ok.mp4", "mp4v")):
        writer = cv2.VideoWriter(str(d / name), cv2.VideoWriter_fourcc(*fourcc), 30, (64, 48))
        for i in range(12):
            img = np.full((48, 64, 3), (i * 20) % 255, np.uint8)
            cv2.circle(img, (10 + 3 * i, 24), 6, (255, 255, 255), -1)
            writer.write(img)
        writer.release()
        out[name] = (d / name).read_bytes()
    return d, out


def _mutate(r: random.Random, raw: bytes) -> bytes:
    b = bytearray(raw)
    op = r.randrange(5)
    if op == 0:
        return bytes(b[: r.randrange(len(b))])
    if op == 1:  # flips in the header
        for _ in range(r.randint(1, 8)):
            b[r.randrange(min(len(b), 512))] ^= 1 << r.randrange(8)
    elif op == 2:  # flips anywhere
        for _ in range(r.randint(1, 40)):
            b[r.randrange(len(b))] ^= 1 << r.randrange(8)
    elif op == 3:  # a zeroed range
        i = r.randrange(len(b))
        b[i:i + r.randint(1, 2000)] = bytes(len(b[i:i + r.randint(1, 2000)]))
    else:  # another file's header
        b[:64] = r.choice([b"\x89PNG\r\n\x1a\n" * 8, b"RIFF" + bytes(60), bytes(64), b"HIERARCHY\n" * 7])[:64]
    return bytes(b)


def test_the_written_videos_read(videos):
    from arkit.tracking import read_frames

    d, _ = videos
    for name in ("ok.avi", "ok.mp4"):
        frames, rate = read_frames(d / name)
        assert frames.shape == (12, 48, 64) and frames.dtype == np.uint8 and rate == 30


def test_corrupt_videos_read_or_raise_a_named_error(videos):
    from arkit.tracking import read_frames

    d, raws = videos
    r = random.Random(11)
    outcomes = {"frames": 0, "DataFormatError": 0}
    for k in range(VIDEO_EXAMPLES):
        name = r.choice(sorted(raws))
        path = d / f"fuzz{k}{name[-4:]}"
        path.write_bytes(_mutate(r, raws[name]))
        start = time.perf_counter()
        try:
            frames, rate = read_frames(path)
        except DataFormatError as exc:
            assert path.name in str(exc)
            outcomes["DataFormatError"] += 1
        else:
            assert frames.ndim == 3 and frames.dtype == np.uint8 and len(frames) >= 1 and rate > 0
            outcomes["frames"] += 1
        assert time.perf_counter() - start < 2.0
    assert min(outcomes.values()) > 0, outcomes  # both outcomes were reached


def test_the_tracker_refuses_an_unreadable_video(videos):
    from arkit.tracking import Body, Camera, GradientTracker, track_video

    d, raws = videos
    bad = d / "broken.mp4"
    bad.write_bytes(raws["ok.mp4"][:200])
    body = Body.human()
    cam = Camera.side_view(body, (64, 48))
    with pytest.raises(DataFormatError, match="broken.mp4"):
        GradientTracker(body, cam, dofs=[("RightLeg", "Xrotation")]).track(bad, body.rest_pose())
    with pytest.raises(DataFormatError, match="broken.mp4"):
        track_video(bad, body, cam, body.rest_pose(), dofs=[("RightLeg", "Xrotation")])
