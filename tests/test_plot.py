import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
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
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert len(legend) == 3 and all(": chosen p = " in t for t in legend)  # one entry: line + its marker
    assert all(float(t).is_integer() for t in ax.get_xticks())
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


def _summary():
    import pandas as pd

    rows = []
    for name, scale in (("zero velocity", 2.0), ("AR burg", 1.0)):
        for gap in (6, 15, 30):
            r = scale * gap
            rows.append({"predictor": name, "gap": gap, "rmse": r, "rmse_lo": r - 1, "rmse_hi": r + 1})
    return pd.DataFrame(rows)


def test_error_horizon_from_a_summary():
    ax = plot.plot_error_horizon(_summary(), fps=30)
    assert [line.get_label() for line in ax.lines] == ["zero velocity", "AR burg"]
    np.testing.assert_allclose(ax.lines[1].get_xdata(), [0.2, 0.5, 1.0])
    np.testing.assert_allclose(ax.lines[0].get_ydata(), [12.0, 30.0, 60.0])
    assert len(ax.collections) == 2  # one interval band per predictor
    assert ax.get_xlabel() == "gap length (s)" and ax.get_ylabel() == "pooled RMSE (deg)"


def test_error_horizon_from_errors_pools_the_mse():
    import pandas as pd

    errors = pd.DataFrame({"predictor": ["a"] * 4, "gap": [6, 6, 15, 15], "window": [0, 1, 0, 1],
                           "mse": [1.0, 9.0, 4.0, 16.0], "rmse": [1.0, 3.0, 2.0, 4.0]})
    ax = plot.plot_error_horizon(errors, predictors=["a"])
    np.testing.assert_allclose(ax.lines[0].get_ydata(), [np.sqrt(5.0), np.sqrt(10.0)])
    assert ax.get_xlabel() == "gap length (frames)" and not ax.collections
    with pytest.raises(ValueError, match="no predictor"):
        plot.plot_error_horizon(errors, predictors=["b"])
    with pytest.raises(TypeError):
        plot.plot_error_horizon(errors[["gap"]])


def test_gap_forecast_draws_truth_prediction_band_and_gap():
    import pandas as pd

    n = 90
    truth = pd.Series(20 * np.sin(np.arange(n) / 6), index=pd.to_timedelta(np.arange(n) / 30, unit="s"),
                      name="r_elbow/Xrotation")
    mask = pd.Series((np.arange(n) >= 60) & (np.arange(n) < 75), index=truth.index)
    pred = truth + 2.0
    var = pd.Series(np.where(mask, 4.0, 0.0), index=truth.index)
    ax = plot.plot_gap_forecast(truth, pred, var, mask, label="AR burg")
    lines = {line.get_label(): line for line in ax.lines}
    assert set(lines) == {"truth", "AR burg"}
    drawn = lines["AR burg"].get_ydata()
    np.testing.assert_allclose(drawn[mask.to_numpy()], pred[mask])
    assert np.isnan(drawn[~mask.to_numpy()]).all()
    np.testing.assert_allclose(lines["truth"].get_xdata(), np.arange(n) / 30)
    band = next(c for c in ax.collections if c.get_label() == "95% band")
    ys = band.get_paths()[0].vertices[:, 1]
    assert ys.max() == pytest.approx(pred[mask].max() + 1.959964 * 2.0, rel=1e-5)
    shaded = [p for p in ax.patches if p.get_label() == "occluded"]
    assert len(shaded) == 1
    assert ax.get_xlabel() == "time (s)" and ax.get_ylabel() == "angle (degrees)"


def test_gap_forecast_takes_a_gap_prediction_and_zooms_on_the_gap():
    from arkit import predict_gaps

    n = 400
    index = pd.to_timedelta(np.arange(n) / 100, unit="s")
    frame = pd.DataFrame({"a": ARModel([1.6, -0.8], 1.0).simulate(n, seed=2),
                          "b": ARModel([0.5], 1.0).simulate(n, seed=3)}, index=index)
    hidden = frame.copy()
    hidden.iloc[200:250] = np.nan
    gp = predict_gaps(hidden, method="burg")
    ax = plot.plot_gap_forecast(gp, frame, channel="b", context=0.5)
    drawn = {line.get_label(): line for line in ax.lines}
    np.testing.assert_allclose(drawn["truth"].get_ydata(), frame["b"])  # the truth given, not the observed
    np.testing.assert_allclose(drawn["AR-Kalman prediction"].get_ydata()[200:250], gp.values["b"].iloc[200:250])
    assert ax.get_xlim() == pytest.approx((1.5, 2.99))  # the gap 2.00-2.49 s with 0.5 s either side
    observed = plot.plot_gap_forecast(gp, channel="a").lines[0].get_ydata()
    assert np.isnan(observed[200:250]).all() and np.isfinite(observed[:200]).all()
    with pytest.raises(ValueError, match="channel="):
        plot.plot_gap_forecast(gp)
    with pytest.raises(ValueError, match=r"unknown channel .aa.; did you mean \[.a."):
        plot.plot_gap_forecast(gp, channel="aa")


def test_overlay_draws_outlines_bones_and_joints_over_the_frame():
    from arkit.tracking import Body, Camera

    body = Body.human()
    cam = Camera.side_view(body, (160, 120))
    pose = body.rest_pose()
    pose[("RightForeArm", "Xrotation")] = -60.0
    frame = np.full((120, 160), 90, np.uint8)
    status = pd.Series(["tracked", "predicted"], index=pd.MultiIndex.from_tuples(
        [("RightLeg", "Xrotation"), ("RightForeArm", "Xrotation")]))
    ax = plot.plot_overlay(frame, body, cam, pose, predicted=status)
    assert len(ax.images) == 1 and ax.images[0].get_array().shape == (120, 160)
    labels = [c.get_label() for c in ax.collections]
    assert labels == ["segments (tracked)", "segments (predicted)", "bones", "joints"]
    tracked, predicted, bones, joints = ax.collections
    n_arm = sum(body.segments[s] == "RightForeArm" for s in body.shape_segment)
    assert len(predicted.get_segments()) == n_arm and len(tracked.get_segments()) == len(body.shapes) - n_arm
    assert len(joints.get_offsets()) == len(body.names)
    assert len(bones.get_segments()) == len(body.bones)
    # the drawn outline of the forearm is its projected ellipsoid: (x - x0)' S^-1 (x - x0) = 1
    centres, E = body.ellipsoids(pose)
    x0, S, _ = cam.project_ellipsoids(centres, E)
    s = int(np.flatnonzero([body.segments[i] == "RightForeArm" for i in body.shape_segment])[0])
    d = predicted.get_segments()[0] - x0[s]
    np.testing.assert_allclose(np.einsum("ni,ij,nj->n", d, np.linalg.inv(S[s]), d), 1.0, rtol=1e-9)
    np.testing.assert_allclose(joints.get_offsets(), cam.project(body.joint_positions(pose).to_numpy()))
    assert ax.get_xlabel() == "u (pixels)" and ax.get_ylabel() == "v (pixels)"
    assert ax.get_ylim() == (119.5, -0.5)  # image rows downwards
    assert [t.get_text() for t in ax.get_legend().get_texts()] == labels


def test_overlay_only_some_segments_and_a_bgr_frame():
    from arkit.errors import ShapeError
    from arkit.tracking import Body, Camera

    body = Body.human()
    cam = Camera.side_view(body, (160, 120))
    frame = np.zeros((120, 160, 3), np.uint8)
    frame[..., 0] = 255  # blue in BGR
    ax = plot.plot_overlay(frame, body, cam, body.rest_pose(), segments=["RightLeg", "RightUpLeg"], title="leg")
    assert [c.get_label() for c in ax.collections] == ["segments (tracked)", "bones", "joints"]
    assert len(ax.collections[0].get_segments()) == 2 and ax.get_title() == "leg"
    assert tuple(ax.images[0].get_array()[0, 0]) == (0, 0, 255)  # shown as RGB
    with pytest.raises(ShapeError, match="frame_image"):
        plot.plot_overlay(np.zeros((4, 4, 2)), body, cam, body.rest_pose())
