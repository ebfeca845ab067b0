import pytest

from arkit.errors import ArkitTypeError, ArkitValueError
from arkit.tracking import Body, Camera, GradientTracker, TrackerOptions


def test_keywords_and_options_are_the_same():
    body = Body.human()
    cam = Camera.side_view(body, (160, 120))
    a = GradientTracker(body, cam, levels=3, iterations=(1, 2, 3), loss="tukey")
    b = GradientTracker(body, cam, options=TrackerOptions(levels=3, iterations=(1, 2, 3), loss="tukey"))
    assert a.options == b.options
    assert a.levels == 3 and a.iterations == (1, 2, 3)  # the options still read as attributes
    c = GradientTracker(body, cam, options=b.options, lose_support=0.3)
    assert c.options.lose_support == 0.3 and c.options.levels == 3


def test_options_are_frozen_and_checked():
    opts = TrackerOptions()
    with pytest.raises(AttributeError):
        opts.levels = 4
    with pytest.raises(ArkitValueError, match="lose_support"):
        TrackerOptions(lose_support=5)
    with pytest.raises(ArkitValueError, match="one count per level"):
        TrackerOptions(levels=3, iterations=(1, 2))
    with pytest.raises(ArkitTypeError, match="unknown tracker option"):
        opts.replace(level=3)
    assert opts.replace(levels=3).iterations == (3, 3, 3)


def test_unknown_keyword_is_named():
    body = Body.human()
    with pytest.raises(ArkitTypeError, match="levles"):
        GradientTracker(body, Camera.side_view(body, (160, 120)), levles=3)
