"""Figures in the style of the paper's Fig. 8 and the ICR path. The only module importing matplotlib."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..core.types import Status
from ..core.errors import require
from ..simulation.metrics import steer_accelerations, wheel_slip
from ..core.model import RobotModel
from ..formats.log import SimLog

__all__ = [
    "animate", "ensure_available", "figure_compare", "figure_fig8", "figure_icr_path", "figure_icr_paths",
    "figure_slip", "frame_indices", "plot_compare", "plot_fig8", "plot_icr_path", "plot_icr_paths",
    "plot_slip",
]


def _pyplot():
    mpl = require("matplotlib", "plot", "Plotting")
    mpl.use("Agg")
    return require("matplotlib.pyplot", "plot", "Plotting")


def _titled(fig, title: str):
    """A figure made with ``layout="constrained"`` (which keeps the suptitle, the panel titles
    and the outside legends apart), with its title."""
    if title:
        fig.suptitle(title)
    return fig


def _save(fig, path: str | Path) -> Path:
    path = Path(path)
    fig.savefig(path, dpi=100)
    _pyplot().close(fig)
    return path


def ensure_available() -> None:
    """Raise :class:`swmr.MissingDependencyError` (with the pip command) without matplotlib."""
    _pyplot()


def _legend_outside(ax, **kw):
    """Legend to the right of the panel, where it cannot cover a trace or a limit line."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=8, **kw)


def _odometry_off_scale(ax, t, keep, odometry) -> list[bool]:
    """Scale ``ax`` to the signals in ``keep`` (desired and reference twist) with a margin, so
    a few odometry spikes (eq. 6 through a damped pseudo-inverse when the measured wheels are
    not concurrent) do not flatten them; each odometry sample beyond is marked by a triangle
    on the panel's edge. Returns, per odometry column, whether any sample is off scale."""
    vals = np.concatenate([np.ravel(k) for k in keep])
    vals = vals[np.isfinite(vals)]
    if vals.size == 0:
        return [False] * len(odometry)
    lo, hi = float(vals.min()), float(vals.max())
    pad = 0.15 * max(hi - lo, 1e-3)
    lo, hi = lo - pad, hi + pad
    ax.set_ylim(lo, hi)
    edge = ax.get_xaxis_transform()  # x in data, y in axes fraction
    off = []
    for y, color in odometry:
        with np.errstate(invalid="ignore"):
            above, below = y > hi, y < lo
        for mask, marker, at in ((above, "^", 0.985), (below, "v", 0.015)):
            if mask.any():
                ax.plot(t[mask], np.full(int(mask.sum()), at), marker, color=color, ms=4,
                        transform=edge, clip_on=False, zorder=4)
        off.append(bool(above.any() or below.any()))
    return off


def figure_fig8(log: SimLog, title: str = ""):
    """Fig. 8 style: (a) linear velocities, (b) angular velocity, (c) steer rates,
    (d) steer accelerations of the commands, (e) drive rates; limits dashed, legends beside
    the panels. The odometry twist (eq. 6) is drawn dashed on top of the reference it should
    match, and its largest deviation from it is in the legend. Panels (a) and (b) are scaled to
    the desired and reference twists: odometry samples beyond are triangles on the edge."""
    plt = _pyplot()
    model = RobotModel.from_dict(log.meta["model"])
    dt = float(log.meta["params"]["dt"])
    t = log.t
    des, ref, odo = log["twist_des"], log["twist_ref"], log["twist_measured"]
    rates = log["steer_rates_ref"]
    acc = steer_accelerations(rates, dt)
    drives = log["drive_rates_ref"]
    n = model.num_wheels
    with np.errstate(invalid="ignore"):
        dev = np.nanmax(np.abs(odo - ref), axis=0) if len(t) else np.zeros(3)
    fig, ax = plt.subplots(5, 1, figsize=(13, 16), sharex=True, layout="constrained")
    ref_style = dict(lw=3.5, alpha=0.5)  # a wide band the dashed odometry runs inside
    odo_style = dict(lw=1.0, ls=(0, (3, 2)), zorder=3)
    colors = ("navy", "saddlebrown", "darkgreen")
    off_lin = _odometry_off_scale(ax[0], t, [des[:, :2], ref[:, :2]],
                                  [(odo[:, 0], colors[0]), (odo[:, 1], colors[1])])
    off_ang = _odometry_off_scale(ax[1], t, [des[:, 2], ref[:, 2]], [(odo[:, 2], colors[2])])

    def odo_label(sym: str, j: int, unit: str) -> str:
        return rf"{sym} odometry (max |odo - ref| = {dev[j]:.2g} {unit})"

    def panel_title(text: str, off: list[bool]) -> str:
        return text + (" (▲ ▼: odometry beyond the axis)" if any(off) else "")

    ax[0].plot(t, des[:, 0], "k--", lw=1, label=r"$\dot x^*$ (desired)")
    ax[0].plot(t, des[:, 1], "k:", lw=1, label=r"$\dot y^*$ (desired)")
    ax[0].plot(t, ref[:, 0], "C0", label=r"$\dot x_{ref}$", **ref_style)
    ax[0].plot(t, ref[:, 1], "C1", label=r"$\dot y_{ref}$", **ref_style)
    ax[0].plot(t, odo[:, 0], color=colors[0], label=odo_label(r"$\dot x$", 0, "m/s"), **odo_style)
    ax[0].plot(t, odo[:, 1], color=colors[1], label=odo_label(r"$\dot y$", 1, "m/s"), **odo_style)
    ax[0].set(title=panel_title("(a) linear velocity: desired, reference and odometry", off_lin), ylabel="m/s")
    ax[1].plot(t, des[:, 2], "k--", lw=1, label=r"$\dot\theta^*$ (desired)")
    ax[1].plot(t, ref[:, 2], "C2", label=r"$\dot\theta_{ref}$", **ref_style)
    ax[1].plot(t, odo[:, 2], color=colors[2], label=odo_label(r"$\dot\theta$", 2, "rad/s"), **odo_style)
    ax[1].set(title=panel_title("(b) angular velocity: desired, reference and odometry", off_ang), ylabel="rad/s")
    for i in range(n):
        ax[2].plot(t, rates[:, i], lw=1, label=rf"$\dot\beta_{{{i + 1},ref}}$")
        ax[3].plot(t, acc[:, i], lw=1, label=rf"$\ddot\beta_{{{i + 1},ref}}$")
        ax[4].plot(t, drives[:, i], lw=1, label=rf"$\dot\varphi_{{{i + 1},ref}}$")
    for a, lim, unit in ((ax[2], model.steer_rate_max, "rad/s"), (ax[3], model.steer_accel_max, "rad/s²")):
        a.axhline(lim, color="k", ls="--", lw=0.8, label=f"limit ±{lim:g} {unit}")
        a.axhline(-lim, color="k", ls="--", lw=0.8)
    ax[2].set(title="(c) steer rate commands (limits dashed)", ylabel="rad/s")
    ax[3].set(title="(d) steer acceleration of the commands (finite difference; limits dashed)", ylabel="rad/s²")
    ax[4].set(title="(e) drive rate commands", ylabel="rad/s", xlabel="t [s]")
    for a in ax:
        a.grid(alpha=0.3)
        _legend_outside(a)
    return _titled(fig, title)


def plot_fig8(log: SimLog, path: str | Path, title: str = "") -> Path:
    """Write :func:`figure_fig8` as a PNG."""
    return _save(figure_fig8(log, title), path)


def figure_icr_path(log: SimLog, title: str = ""):
    """ICR_curr over time with the hips and their singular zones (zoom and full range, the
    latter with the box |X|, |Y| <= R_inf that bounds the ICR, eqs. 7 and 9)."""
    plt = _pyplot()
    model = RobotModel.from_dict(log.meta["model"])
    params = log.meta["params"]
    r_zone, r_inf = float(params["singular_zone_radius"]), float(params["icr_radius_max"])
    icr, icr_des = log["icr_current"], log["icr_desired"]
    t = log.t
    hips = np.array(model.hip_positions)
    span = float(np.abs(hips).max())
    fig, axs = plt.subplots(1, 2, figsize=(16, 7.5), layout="constrained")
    for k, ax in enumerate(axs):
        sc = ax.scatter(icr[:, 0], icr[:, 1], c=t, s=5, cmap="viridis", label="ICR_curr (from steer angles)", zorder=2)
        ax.scatter(icr_des[:, 0], icr_des[:, 1], c="r", s=2, label="ICR* (desired)", zorder=2)
        ax.plot(*np.vstack([hips, hips[:1]]).T, "k-", lw=0.6, zorder=1)
        # Hips as thin crosses under the zone circles, so the 15 mm circles stay visible.
        ax.plot(hips[:, 0], hips[:, 1], "k+", ms=6, mew=0.8, zorder=3, label="hips")
        for i, (hx, hy) in enumerate(model.hip_positions):
            ax.add_patch(plt.Circle((hx, hy), r_zone, color="r", fill=False, lw=1.2, zorder=4))
            if k == 0:
                ax.annotate(f"hip {i + 1}", (hx, hy), xytext=(6, 6), textcoords="offset points")
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
        ax.set(xlabel="X [m] (base frame)", ylabel="Y [m]")
        if k == 0:
            lim = 3.0 * span
            ax.set(xlim=(-lim, lim), ylim=(-lim, lim),
                   title=f"ICR path, zoom (red circles: singular zones, R_zone = {r_zone:g} m)")
            ax.legend(loc="lower left", fontsize=8)
        else:
            ax.add_patch(plt.Rectangle((-r_inf, -r_inf), 2 * r_inf, 2 * r_inf, fill=False, ls="--",
                                       lw=1.0, ec="0.3", zorder=1, label=f"|X|, |Y| <= R_inf = {r_inf:g} m"))
            lim = 1.08 * r_inf
            ax.set(xlim=(-lim, lim), ylim=(-lim, lim), title="ICR path, full range (dashed box: ±R_inf)")
            ax.legend(handles=[h for h in ax.patches if h.get_label().startswith("|X|")], loc="lower left", fontsize=8)
            fig.colorbar(sc, ax=ax, label="t [s]")
    return _titled(fig, title)


def plot_icr_path(log: SimLog, path: str | Path, title: str = "") -> Path:
    """Write :func:`figure_icr_path` as a PNG."""
    return _save(figure_icr_path(log, title), path)


def _config_colors(names: list[str]) -> dict[str, object]:
    """One colour per configuration, distinct for any number of them."""
    plt = _pyplot()
    if len(names) <= 10:
        return {n: f"C{k}" for k, n in enumerate(names)}
    cmap = plt.get_cmap("tab20" if len(names) <= 20 else "turbo")
    return {n: cmap(k / max(1, len(names) - 1)) if len(names) > 20 else cmap(k) for k, n in enumerate(names)}


def figure_compare(rows: list[dict], title: str = ""):
    """Bars of the headline metrics of :func:`swmr.front.compare.compare`, wheel slip first: in each
    panel one group of bars per run (scenario / plant), one bar per configuration, coloured as
    in the legend (so the labels do not grow with the number of configurations). A bar too
    small to see (a zero, or below 2 % of the panel's range) is labelled with its value; on a
    log axis a zero is a "0" at the floor. A settling-time bar with jumps that never settle is
    hatched and labelled with their count."""
    plt = _pyplot()
    panels = (
        ("lateral_slip_rms", "wheel slip RMS [m/s] (log)", True),
        ("lateral_slip_max", "wheel slip max [m/s] (log)", True),
        ("settle_time_sum", "benchmark: settling time sum [s]", False),
        ("steer_chatter_windows", "benchmark: steer chatter 6-8, 10-28 s [rad/s]", False),
        ("translation_end_error", "benchmark: pure translation end error [m/s]", False),
        ("frozen_fraction", "share of steps frozen while motion is desired", False),
        ("drive_rate_abs_max", "max |drive rate command| [rad/s] (log)", True),
        ("no_skid_residual_max", "max no-skid residual [m/s] (log)", True),
    )
    configs = list(dict.fromkeys(r["config"] for r in rows))
    colors = _config_colors(configs)
    width = 0.8 / len(configs)
    fig, axs = plt.subplots(2, 4, figsize=(20, 9), layout="constrained")
    for ax, (key, label, log_scale) in zip(axs.flat, panels):
        groups = list(dict.fromkeys((r["scenario"], r["plant"]) for r in rows if r.get(key) is not None))
        bars = []  # (x, value, row)
        for g, (scenario, plant) in enumerate(groups):
            for j, name in enumerate(configs):
                r = next((r for r in rows if (r["config"], r["scenario"], r["plant"]) == (name, scenario, plant)
                          and r.get(key) is not None), None)
                if r is not None:
                    bars.append((g + (j - (len(configs) - 1) / 2) * width, float(r[key]), r))
        values = [v for _, v, _ in bars]
        positive = [v for v in values if v > 0]
        floor = 0.0
        if log_scale:
            floor = 10 ** np.floor(np.log10(min(positive))) / 10 if positive else 1e-3
            ax.set_yscale("log")
            ax.set_ylim(bottom=floor, top=max(positive) * 10 if positive else 1.0)
        top = max(values, default=0.0)
        for x, value, r in bars:
            name = r["config"]
            never = key == "settle_time_sum" and r.get("unsettled_segments")
            height = max(value, floor) if log_scale else value
            ax.bar(x, height, width * 0.9, color=colors[name], hatch="//" if never else None,
                   edgecolor="k" if never else None, linewidth=0.5,
                   **({"bottom": floor} if log_scale else {}))
            small = value <= 0 or (not log_scale and value < 0.02 * top)
            if never:
                ax.annotate(f"{r['unsettled_segments']} never", (x, value), xytext=(0, 2),
                            textcoords="offset points", ha="center", va="bottom", fontsize=7, rotation=90)
            elif small:
                text = "0" if value == 0 else format(value, ".2g")
                ax.annotate(text, (x, floor if log_scale else max(value, 0.0)), xytext=(0, 2),
                            textcoords="offset points", ha="center", va="bottom", fontsize=7,
                            color=colors[name], fontweight="bold", rotation=90 if len(text) > 2 else 0)
        ax.set_xticks(range(len(groups)), [f"{s}\n{p}" for s, p in groups], fontsize=8)
        if not log_scale:
            ax.margins(y=0.15)  # room for the labels
            ax.set_ylim(bottom=0.0)
        ax.set_title(label, fontsize=10)
        ax.grid(alpha=0.3, axis="y")
    handles = [plt.Rectangle((0, 0), 1, 1, color=colors[n]) for n in configs]
    fig.legend(handles, configs, loc="outside lower center", ncol=min(len(configs), 8), fontsize=9,
               title="configuration")
    return _titled(fig, title)


def plot_compare(rows: list[dict], path: str | Path, title: str = "") -> Path:
    """Write :func:`figure_compare` as a PNG."""
    return _save(figure_compare(rows, title), path)


def figure_slip(logs: dict, title: str = ""):
    """Wheel slip over time for several runs (``logs[(config, plant)]``): RMS over wheels of
    the lateral contact velocity (:func:`swmr.simulation.metrics.wheel_slip`), small multiples — one row
    per configuration, one column per plant, the same axes everywhere — so any number of
    configurations stays readable; each panel names its configuration, the RMS, the curve's
    peak and the worst single wheel (the ``wheel slip max`` of ``swmr compare``'s table)."""
    plt = _pyplot()
    known = ["ideal", "lag", "mujoco"]
    plants = sorted({p for _, p in logs}, key=lambda p: (known.index(p) if p in known else len(known), p))
    names = list(dict.fromkeys(n for n, _ in logs))
    colors = _config_colors(names)
    fig = plt.figure(figsize=(6.5 * len(plants) + 1.0, 1.5 * len(names) + 1.3), layout="constrained")
    columns = np.atleast_1d(fig.subfigures(1, len(plants)))
    axes = []
    top = 1e-6
    for plant, sub in zip(plants, columns):
        sub.suptitle(f"{plant} plant", fontsize=11)
        axs = np.atleast_1d(sub.subplots(len(names), 1, sharex=True))
        for i, (name, ax) in enumerate(zip(names, axs)):
            axes.append(ax)
            log = logs.get((name, plant))
            ax.grid(alpha=0.3)
            if log is None:
                ax.text(0.5, 0.5, "not run", transform=ax.transAxes, ha="center", va="center", color="0.5")
                continue
            model = RobotModel.from_dict(log.meta["model"])
            with np.errstate(invalid="ignore", over="ignore"):
                lat, _ = wheel_slip(model, log)
                rms = np.sqrt(np.mean(lat**2, axis=1))
            finite = rms[np.isfinite(rms)]
            ax.plot(log.t, rms, lw=0.9, color=colors[name])
            ax.fill_between(log.t, 0.0, rms, color=colors[name], alpha=0.25, lw=0)
            if finite.size:
                top = max(top, float(finite.max()))
                worst = np.abs(lat[np.isfinite(lat)])
                summary = (f"{name}: RMS {np.sqrt(np.mean(finite**2)):.2g}, peak of the curve "
                           f"{finite.max():.2g}, worst wheel {worst.max():.2g} m/s")
            else:
                summary = f"{name}: no finite slip"
            ax.set_title(summary, loc="left", fontsize=8, color=colors[name], pad=2)
            ax.set_ylabel("m/s", fontsize=8)
        axs[-1].set_xlabel("t [s]")
    # The same axis everywhere, log-like above 1 um/s, so a controller slipping ~1e-8 m/s
    # stays visible next to one slipping 1e-3 (a linear axis draws both as the zero line).
    for ax in axes:
        ax.set_yscale("symlog", linthresh=1e-6, linscale=0.5)
        ax.set_ylim(0.0, 2.0 * top)
    subtitle = "lateral wheel slip, RMS over wheels [m/s] (symlog axis: linear below 1e-6)"
    return _titled(fig, f"{title}\n{subtitle}" if title else subtitle)


def plot_slip(logs: dict, path: str | Path, title: str = "") -> Path:
    """Write :func:`figure_slip` as a PNG."""
    return _save(figure_slip(logs, title), path)


def frame_indices(num_steps: int, dt: float, *, fps: float, speed: float, start: float, end: float) -> list[int]:
    """Log rows drawn by :func:`animate`: one every ``speed / (fps dt)`` rows (at least one)
    from ``start`` to ``end`` [s]."""
    step = max(1, int(round(speed / (fps * dt))))
    return [k for k in range(int(round(start / dt)), int(round(end / dt)) + 1, step) if k < num_steps]


def _run_title(log: SimLog, model: RobotModel) -> str:
    """Robot, trajectory, plant, control period and configuration of a log, from its meta."""

    from ..core.params import ControllerParams

    meta = log.meta
    params = dict(meta.get("params", {}))
    dt = float(params.get("dt", 0.0))
    config = "custom configuration"
    for name, preset in (("paper", ControllerParams()), ("robust", ControllerParams.robust())):
        if {**preset.to_dict(), "dt": dt} == params:
            config = f"config {name}"
    plant = meta.get("plant", {}).get("plant", "?")
    return f"{model.name}: {meta.get('trajectory', '?')}, {plant} plant, t_s = {dt:g} s, {config}"


def animate(
    log: SimLog,
    path: str | Path,
    *,
    fps: float = 20.0,
    speed: float = 1.0,
    start: float = 0.0,
    end: float | None = None,
    dpi: float = 100.0,
    progress: Callable[[int, int], None] | None = None,
    title: str | None = None,
) -> Path:
    """Top-view GIF of a log in the world frame: chassis and hips, each wheel as a segment
    along its heading (at the contact point h - d n(beta)), the path so far, ICR* (red cross)
    and ICR_curr (blue dot) and the hips' singular zones. Uses the ground-truth pose when the
    log has it (MuJoCo), else the odometry. Needs matplotlib and Pillow.

    One frame every ``speed / fps`` seconds of log (fewer frames: lower ``fps`` or higher
    ``speed``); the figure is 7 in x ``dpi`` square. The static parts (axes, grid, legend) are
    drawn once and each frame redraws only the moving artists onto a copy of them (blitting);
    frames are mapped onto one palette taken from a few sample frames and written by Pillow.
    ``progress(i, n)`` is called after each frame. A green triangle on the chassis points
    along the base's +x (its heading); ``title`` defaults to the robot, trajectory, plant,
    control period and configuration recorded in the log.
    """
    plt = _pyplot()
    pil = require("PIL.Image", "sim", "GIF animation (Pillow)")

    model = RobotModel.from_dict(log.meta["model"])
    params = log.meta["params"]
    r_zone = float(params["singular_zone_radius"])
    dt = float(params["dt"])
    t = log.t
    pose = log["pose_true"] if "pose_true" in log.data else log["pose_odom"]
    betas = log["steer_angles_meas"]
    icr_des, icr_cur = log["icr_desired"], log["icr_current"]
    end = t[-1] if end is None else min(end, t[-1])
    if not (0.0 <= start < end):
        from ..core.errors import ConfigError

        raise ConfigError(f"animate: need 0 <= start < end (got start={start}, end={end}; log ends at {t[-1]:.3f} s)")
    frames = frame_indices(len(t), dt, fps=fps, speed=speed, start=start, end=end)
    hips = np.array(model.hip_positions)
    span = float(np.linalg.norm(hips, axis=1).max()) + model.wheel_radius
    sel = pose[frames[0]: frames[-1] + 1]
    lo, hi = sel[:, :2].min(axis=0) - 1.5 * span, sel[:, :2].max(axis=0) + 1.5 * span
    size = float(max(hi - lo))
    centre = 0.5 * (lo + hi)
    fig, ax = plt.subplots(figsize=(7, 7), dpi=dpi)
    ax.set_aspect("equal")
    ax.set(xlim=(centre[0] - size / 2, centre[0] + size / 2), ylim=(centre[1] - size / 2, centre[1] + size / 2),
           xlabel="x [m] (world)", ylabel="y [m]")
    ax.grid(alpha=0.3)
    (trail,) = ax.plot([], [], "k-", lw=0.6, alpha=0.5, animated=True)
    (body,) = ax.plot([], [], "-", color="0.3", lw=1.5, animated=True)
    wheels = [ax.plot([], [], "-", color="C1", lw=3, animated=True)[0] for _ in model.hip_positions]
    # The zones are drawn after the body and the wheels so that no marker hides them.
    zones = [plt.Circle((0, 0), r_zone, color="r", fill=False, lw=0.8, animated=True, zorder=3)
             for _ in model.hip_positions]
    for z in zones:
        ax.add_patch(z)
    (p_des,) = ax.plot([], [], "rx", ms=9, label="ICR* (desired)", animated=True)
    (p_cur,) = ax.plot([], [], "bo", ms=5, label="ICR_curr (from steer angles)", animated=True)
    text = ax.text(0.02, 0.97, "", transform=ax.transAxes, va="top", fontsize=9, animated=True)
    # Heading: a triangle from the centre towards the base's +x, inside the chassis outline.
    reach = float(np.abs(hips[:, 0]).max()) or span
    arrow = np.array([[0.9 * reach, 0.0], [0.25 * reach, 0.22 * reach], [0.25 * reach, -0.22 * reach]])
    heading = plt.Polygon(arrow, closed=True, fc="C2", ec="darkgreen", alpha=0.8, animated=True,
                          zorder=5, label="heading (base +x)")
    ax.add_patch(heading)
    ax.legend(handles=[p_des, p_cur, heading], loc="lower right", fontsize=8)
    ax.set_title(_run_title(log, model) if title is None else title, fontsize=10)
    moving = [trail, body, heading, *wheels, *zones, p_des, p_cur, text]
    order = np.vstack([hips, hips[:1]])
    status = log["status"]
    steer_offset, wheel_radius = model.steer_offset, model.wheel_radius

    def to_world(k, pts):
        x, y, th = pose[k]
        c, s = np.cos(th), np.sin(th)
        pts = np.atleast_2d(pts)
        return np.column_stack([x + c * pts[:, 0] - s * pts[:, 1], y + s * pts[:, 0] + c * pts[:, 1]])

    def update(k):
        trail.set_data(pose[frames[0]: k + 1, 0], pose[frames[0]: k + 1, 1])
        body.set_data(*to_world(k, order).T)
        heading.set_xy(to_world(k, arrow))
        b = betas[k]
        tb = np.column_stack([np.cos(b), np.sin(b)])
        nb = np.column_stack([-np.sin(b), np.cos(b)])
        contact = hips - steer_offset * nb
        ends = to_world(k, np.vstack([contact - wheel_radius * tb, contact + wheel_radius * tb]))
        n = len(hips)
        hips_w = to_world(k, hips)
        for i, (line, zone) in enumerate(zip(wheels, zones)):
            line.set_data(ends[[i, n + i], 0], ends[[i, n + i], 1])
            zone.center = (hips_w[i, 0], hips_w[i, 1])
        p_des.set_data(*to_world(k, icr_des[k]).T)
        p_cur.set_data(*to_world(k, icr_cur[k]).T)
        text.set_text(f"t = {t[k]:.2f} s   status: {Status(int(status[k])).name}")

    canvas = fig.canvas
    canvas.draw()  # the static background, once
    background = canvas.copy_from_bbox(fig.bbox)

    def render(k):
        canvas.restore_region(background)
        update(k)
        for a in moving:
            ax.draw_artist(a)
        return pil.fromarray(np.asarray(canvas.buffer_rgba())[:, :, :3])

    try:
        return _write_gif(pil, render, frames, Path(path), fps, progress)
    finally:
        plt.close(fig)


def _write_gif(pil, render, frames, path: Path, fps: float, progress) -> Path:
    """Render ``frames`` with ``render(k) -> RGB image`` onto one palette (from a few frames
    spread over the run) and write them as a looping GIF at ``fps``."""
    samples = [render(frames[j]) for j in sorted({0, len(frames) // 3, 2 * len(frames) // 3, len(frames) - 1})]
    montage = pil.new("RGB", (samples[0].width, samples[0].height * len(samples)))
    for j, im in enumerate(samples):
        montage.paste(im, (0, j * im.height))
    palette = montage.quantize(colors=255, method=pil.Quantize.MEDIANCUT)
    images = []
    for j, k in enumerate(frames):
        images.append(render(k).quantize(palette=palette, dither=pil.Dither.NONE))
        if progress is not None:
            progress(j + 1, len(frames))
    images[0].save(path, save_all=True, append_images=images[1:], duration=round(1000.0 / fps), loop=0)
    return path


def figure_icr_paths(runs: dict, hips, length: float, title: str = ""):
    """The ICR_curr path of each run on the base plane and on the projective plane.

    ``runs``: {label: (t [s], icr_current [(X, Y)] as StepOutput reports it [m], forward speed
    [m/s])}. Panel (b) gives the ICR's angular distance from the base origin on the sphere
    (the unit vector (P, L) / |(P, L)| of a planar ICR P): 0 deg is a rotation about the
    base origin, 90 deg the line at infinity, a translation."""
    plt = _pyplot()
    fig, (ax_plane, ax_arc, ax_speed) = plt.subplots(1, 3, figsize=(15, 4.8))
    window = 8.0
    styles = [dict(lw=2.4), dict(lw=1.4, ls="--")]
    for (label, (t, icr, speed)), style in zip(runs.items(), styles * len(runs)):
        xy = np.asarray(icr, dtype=float)
        inside = np.all(np.abs(xy) <= window, axis=1)
        shown = np.where(inside[:, None], xy, np.nan)
        (line,) = ax_plane.plot(shown[:, 0], shown[:, 1], label=label, **style)
        r = np.sqrt(xy[:, 0] ** 2 + xy[:, 1] ** 2 + length ** 2)
        ax_arc.plot(t, np.degrees(np.arccos(length / r)), color=line.get_color(), label=label,
                    **style)
        ax_speed.plot(t, speed, color=line.get_color(), label=label, **style)
    hx, hy = zip(*hips)
    ax_plane.plot(list(hx) + [hx[0]], list(hy) + [hy[0]], "k.-", lw=0.8, ms=5, label="hips")
    ax_plane.set(xlim=(-window, window), ylim=(-window, window), aspect="equal",
                 xlabel="ICR X [m]", ylabel="ICR Y [m]",
                 title="(a) ICR_curr on the base plane (|X|, |Y| <= 8 m)")
    ax_arc.axhline(90.0, color="k", lw=0.8, ls=":")
    ax_arc.text(0.02, 91.0, "at infinity: translation", transform=ax_arc.get_yaxis_transform(),
                fontsize=8, va="bottom")
    ax_arc.text(0.02, 1.0, "at the base origin: spin", transform=ax_arc.get_yaxis_transform(),
                fontsize=8, va="bottom")
    ax_arc.set(xlabel="t [s]", ylabel="ICR distance from the base on the sphere [deg]",
               ylim=(0.0, 100.0), title="(b) ICR_curr on the projective plane")
    ax_speed.set(xlabel="t [s]", ylabel="forward speed [m/s]", title="(c) measured forward speed")
    ax_speed.set_ylim(bottom=0.0)
    for ax in (ax_plane, ax_arc, ax_speed):
        ax.grid(alpha=0.3)
    ax_plane.legend(loc="lower left", fontsize=8)
    ax_speed.legend(loc="lower right", fontsize=8)
    _titled(fig, title)
    fig.tight_layout()
    return fig


def plot_icr_paths(runs: dict, hips, length: float, path: str | Path, title: str = "") -> Path:
    """:func:`figure_icr_paths` saved as ``path``."""
    return _save(figure_icr_paths(runs, hips, length, title), path)
