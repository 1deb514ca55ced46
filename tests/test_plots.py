"""Figures: what a reader must be able to see (checked on the laid-out figures, not by eye)."""

import numpy as np
import pytest

import swmr

pytest.importorskip("matplotlib")
from swmr.front import plots  # noqa: E402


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


def test_fig8_odometry_spikes_do_not_flatten_the_commands(bench_log):
    import copy

    log = copy.deepcopy(bench_log)
    odo = log.data["twist_measured"] = log["twist_measured"].copy()
    odo[300, 0], odo[500, 1], odo[700, 2] = 13.0, -11.0, 40.0  # eq. (6) spikes of a lagging plant
    fig = plots.figure_fig8(log)
    lin, ang = fig.axes[0], fig.axes[1]
    des, ref = log["twist_des"], log["twist_ref"]
    top = max(np.abs(des[:, :2]).max(), np.abs(ref[:, :2]).max())
    assert lin.get_ylim()[1] < 2 * top and lin.get_ylim()[0] > -2 * top  # scaled to the commands
    assert ang.get_ylim()[1] < 2 * max(np.abs(des[:, 2]).max(), np.abs(ref[:, 2]).max())
    markers = {ln.get_marker() for ln in lin.get_lines()}
    assert {"^", "v"} <= markers and "beyond the axis" in lin.get_title()
    labels = [t.get_text() for t in lin.get_legend().get_texts()]
    assert any("= 13 m/s" in t for t in labels) and any("= 11 m/s" in t for t in labels)
    assert any("= 40 rad/s" in t for t in (t.get_text() for t in ang.get_legend().get_texts()))
    plots._pyplot().close(fig)
    fig = plots.figure_fig8(bench_log)  # no spike: no marker, no note
    assert "beyond" not in fig.axes[0].get_title()
    assert not {"^", "v"} & {ln.get_marker() for ln in fig.axes[0].get_lines()}
    plots._pyplot().close(fig)


def test_compare_figure_shows_wheel_slip_and_labels_bars_too_small_to_see():
    rows = [{"config": c, "scenario": "benchmark", "plant": "ideal", "frozen_fraction": f,
             "lateral_slip_rms": s, "lateral_slip_max": 10 * s}
            for c, f, s in (("a", 0.0, 0.0), ("b", 0.25, 0.03), ("c", 0.001, 2e-9))]
    fig = plots.figure_compare(rows)
    titles = [a.get_title() for a in fig.axes]
    assert titles[0].startswith("wheel slip RMS") and any(t.startswith("wheel slip max") for t in titles)
    slip = fig.axes[0]
    assert slip.get_yscale() == "log" and slip.get_ylim()[0] < 2e-9  # the 2e-9 bar is on the axis
    assert [t.get_text() for t in slip.texts] == ["0"]  # the zero slip of "a", at the floor
    frozen = next(a for a in fig.axes if a.get_title().startswith("share of steps frozen"))
    assert sorted(t.get_text() for t in frozen.texts) == ["0", "0.001"]  # 0 and < 2 % of 0.25
    plots._pyplot().close(fig)


def test_slip_figure_gives_every_configuration_its_own_panel(bench_log):
    names = [f"config{k}" for k in range(7)]
    logs = {(n, p): bench_log for n in names for p in ("ideal", "lag")}
    fig = plots.figure_slip(logs, "seven")
    panels = [a for a in fig.axes if a.get_title(loc="left")]
    assert len(panels) == 14
    assert sorted(a.get_title(loc="left").split(":")[0] for a in panels) == sorted(names * 2)
    assert len({a.get_ylim() for a in panels}) == 1  # the same axis in every panel
    colors = {a.get_lines()[0].get_color() for a in panels}
    assert len(colors) == 7
    for a in panels:  # no legend to cover the data: the panel's title names it
        assert a.get_legend() is None
    plots._pyplot().close(fig)


def test_animation_has_a_title_and_a_heading_marker(tmp_path, bench_log):
    pytest.importorskip("PIL")
    from PIL import Image

    assert plots._run_title(bench_log, swmr.robots.mpo700()) == (
        "mpo700: BenchmarkTrajectory, ideal plant, t_s = 0.025 s, config paper")
    frames = {}
    for title in (None, ""):
        out = plots.animate(bench_log, tmp_path / "a.gif", fps=2, start=12.0, end=13.0, dpi=60, title=title)
        with Image.open(out) as im:
            frames[title] = np.asarray(im.convert("RGB")).astype(int)
    green = (np.abs(frames[None] - np.array([44, 160, 44])).sum(axis=2) < 90).sum()  # C2, the heading
    assert green > 20
    top = slice(0, frames[None].shape[0] // 6)  # above the axes: where the title is drawn
    assert (np.abs(frames[None][top] - frames[""][top]).sum(axis=2) > 100).sum() > 50
