import numpy as np

from arkit.tracking.background import BackgroundModel


def test_threshold_is_recomputed_when_the_frame_or_the_background_changes():
    """threshold() keeps its last value for the same frame and background only: a changed frame, a
    background changed in place or by update(), or a new min_threshold give a fresh value."""
    rng = np.random.default_rng(5)
    bg = BackgroundModel((30, 40), margin=0)
    bg.update(rng.normal(100.0, 3.0, (30, 40)), np.full((30, 40), -1))
    frame = rng.normal(100.0, 20.0, (30, 40))

    def fresh(model, f):
        d = np.abs(np.asarray(f, np.float32) - model.image)
        d = d[np.isfinite(d)]
        return max(model.min_threshold, 3.0 * 1.4826 * float(np.median(d)))

    first = bg.threshold(frame)
    assert first == fresh(bg, frame) == bg.threshold(frame.copy())
    other = frame + 30.0 * (np.arange(40) % 2)
    assert bg.threshold(other) == fresh(bg, other) != first
    bg.image[:, :20] += 50.0  # changed in place
    assert bg.threshold(frame) == fresh(bg, frame) != first
    bg.update(frame, np.full((30, 40), -1))
    assert bg.threshold(frame) == fresh(bg, frame)
    bg.min_threshold = 500.0
    assert bg.threshold(frame) == 500.0
