"""What every figure shares: a fresh ``Axes`` when none is given, whole-number ticks on order and
lag axes, and one colour and marker per estimator."""

from __future__ import annotations

_METHOD_STYLE = {"levinson": ("tab:blue", "o"), "lsq": ("tab:orange", "s"), "burg": ("tab:green", "^")}
_LABEL = {"levinson": "Levinson-Durbin (Yule-Walker)", "lsq": "least squares", "burg": "Burg (PARCOR)"}


def _axes(ax):
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(7, 4), layout="constrained")
    return ax


def _integer_ticks(ax) -> None:
    """Whole-number ticks on an axis of orders or lags (no tick at 2.5)."""
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
