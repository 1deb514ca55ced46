"""Figures: what a reader must be able to see (checked on the laid-out figures, not by eye)."""

import numpy as np
import pytest

import swmr

pytest.importorskip("matplotlib")
from swmr import plots  # noqa: E402


def _boxes_overlap(a, b) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


@pytest.fixture(scope="module")
def bench_log():
    model = swmr.robots.mpo700()
    return swmr.simulate(model, swmr.BenchmarkTrajectory(model))


def _render(fig):
    fig.canvas.draw()
    return fig.canvas.get_renderer()


def test_fig8_title_legends_and_odometry_are_readable(bench_log):
    fig = plots.figure_fig8(bench_log, "a long suptitle: mpo700, BenchmarkTrajectory, ideal plant, paper")
    r = _render(fig)
    ax = fig.axes
    assert not _boxes_overlap(fig._suptitle.get_window_extent(r), ax[0].title.get_window_extent(r))
    for a in ax[2:4]:  # the panels with limit lines: the legend sits beside the plotting area
        assert not _boxes_overlap(a.get_legend().get_window_extent(r), a.get_window_extent(r))
        assert any("limit" in t.get_text() for t in a.get_legend().get_texts())
    # Odometry drawn after (above) the reference, dashed, with its deviation in the label.
    lines = {ln.get_label(): ln for ln in ax[0].get_lines()}
    odo = next(ln for k, ln in lines.items() if "odometry" in k and "x" in k)
    ref = lines[r"$\dot x_{ref}$"]
    assert odo.get_zorder() > ref.get_zorder() and odo.get_linestyle() != "-"
    dev = np.max(np.abs(bench_log["twist_measured"][:, 0] - bench_log["twist_ref"][:, 0]))
    assert f"{dev:.2g}" in odo.get_label()
    plots._pyplot().close(fig)


def test_icr_path_draws_its_box_and_visible_zones(bench_log):
    fig = plots.figure_icr_path(bench_log)
    zoom, full = fig.axes[:2]
    r_inf = bench_log.meta["params"]["icr_radius_max"]
    boxes = [p for p in full.patches if type(p).__name__ == "Rectangle"]
    assert len(boxes) == 1 and boxes[0].get_width() == boxes[0].get_height() == 2 * r_inf
    assert "R_inf" in full.get_title()
    circles = [p for p in zoom.patches if type(p).__name__ == "Circle"]
    hips = next(ln for ln in zoom.get_lines() if ln.get_label() == "hips")
    assert len(circles) == 4 and all(c.get_zorder() > hips.get_zorder() for c in circles)
    assert hips.get_marker() == "+"  # a thin cross, not a filled square hiding the 15 mm circle
    plots._pyplot().close(fig)


@pytest.mark.parametrize("n", [2, 5, 12])
def test_compare_figure_has_a_legend_and_no_overlapping_labels(n):
    scen = [("benchmark", "ideal"), ("benchmark", "lag"), ("stress", "ideal"), ("stress", "lag")]
    rows = [
        {"config": f"config{k}", "scenario": s, "plant": p, "settle_time_sum": 10.0 + k if s == "benchmark" else None,
         "unsettled_segments": 1 if k == 0 else 0, "steer_chatter_windows": 100.0 + k,
         "translation_end_error": 0.01 * (k + 1), "frozen_fraction": 0.0, "drive_rate_abs_max": 4.0 + k,
         "no_skid_residual_max": 10.0 ** -k}
        for k in range(n) for s, p in scen
    ]
    fig = plots.figure_compare(rows, "title")
    r = _render(fig)
    legend = fig.legends[0]
    assert [t.get_text() for t in legend.get_texts()] == [f"config{k}" for k in range(n)]
    colors = {tuple(h.get_facecolor()) for h in legend.legend_handles}
    assert len(colors) == n
    boxes = [t.get_window_extent(r) for a in fig.axes for t in a.get_xticklabels() if t.get_text()]
    boxes += [a.title.get_window_extent(r) for a in fig.axes] + [legend.get_window_extent(r)]
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            assert not _boxes_overlap(a, b)
    plots._pyplot().close(fig)


def test_animate_reports_progress_per_frame(tmp_path, bench_log):
    pytest.importorskip("PIL")
    calls = []
    out = plots.animate(bench_log, tmp_path / "a.gif", fps=4, end=2.0, dpi=40,
                        progress=lambda i, n: calls.append((i, n)))
    from PIL import Image

    with Image.open(out) as im:
        assert im.n_frames == 9 and im.size == (280, 280)
    assert calls == [(i, 9) for i in range(1, 10)]


def test_compare_figure_draws_zero_as_zero_on_linear_panels():
    rows = [{"config": c, "scenario": "benchmark", "plant": "ideal", "frozen_fraction": f}
            for c, f in (("a", 0.0), ("b", 0.25))]
    fig = plots.figure_compare(rows)
    frozen = next(a for a in fig.axes if a.get_title().startswith("share of steps frozen"))
    assert sorted(p.get_height() for p in frozen.patches) == [0.0, 0.25]
    plots._pyplot().close(fig)
