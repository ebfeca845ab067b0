import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from arkit import ARModel, fit_ar, plot, select_order  # noqa: E402


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def test_criteria_plot_draws_each_method_and_marks_choice(hip):
    table = select_order(hip, max_order=15)
    ax = plot.plot_criteria(table)
    labels = [line.get_label() for line in ax.lines]
    assert "Burg (PARCOR)" in labels and "least squares" in labels
    assert sum(lbl.startswith("chosen: p =") for lbl in labels) == 3
    assert ax.get_xlabel() == "AR order p" and "AIC" in ax.get_ylabel()
    burg = ax.lines[labels.index("Burg (PARCOR)")]
    np.testing.assert_allclose(burg.get_ydata(), table["burg"] - table["burg"].min())


def test_acf_and_pacf(hip):
    ax = plot.plot_acf(hip, nlags=20)
    assert len(ax.collections) == 2  # band + stems
    assert ax.get_ylabel() == "autocorrelation"
    ax = plot.plot_pacf(hip, nlags=20)
    stems = [c for c in ax.collections if c.get_label().startswith(("Levinson", "Burg"))]
    assert len(stems) == 2
    burg = next(c for c in stems if c.get_label().startswith("Burg"))
    tops = np.array([seg[1, 1] for seg in burg.get_segments()])
    np.testing.assert_allclose(tops, fit_ar(hip, order=20, method="burg").reflection)


def test_roots_plot_marks_unstable_roots():
    ax = plot.plot_roots(ARModel([1.2], 1.0))
    assert "pole (unstable)" in [line.get_label() for line in ax.lines]
    ax = plot.plot_roots(ARModel([0.5, 0.2], 1.0))
    stable = next(line for line in ax.lines if line.get_label() == "pole (stable)")
    assert len(stable.get_xdata()) == 2


def test_residual_plots(hip):
    fit = fit_ar(hip, method="burg")
    ax = plot.plot_residuals(fit)
    assert ax.get_xlabel() == "time (s)"
    assert len(ax.lines[0].get_xdata()) == len(hip) - fit.order
    ax = plot.plot_residual_hist(fit)
    assert ax.get_legend() is not None and len(ax.patches) == 30
    ax = plot.plot_ljungbox(fit)
    pvals = ax.lines[0].get_ydata()
    assert len(pvals) == 20 and np.all((pvals >= 0) & (pvals <= 1))
