"""Matplotlib helpers for workspaces, gaits and servo frames.

matplotlib is the optional ``plot`` extra: it is imported when a function here
is called, never by the rest of the library. Positions follow the library's
shape rule (``(..., n_legs, 3)``, metres); figures show millimetres.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from ._scalars import positive, real
from .frames import rotation
from .gait import convex_hull
from .kinematics import in_workspace, inverse, leg_points
from .limits import MAX_ANIMATION_FRAMES, MAX_FPS, MAX_GRID_POINTS, MIN_FPS
from .robot import Robot

if TYPE_CHECKING:
    from types import ModuleType

    from matplotlib.animation import FuncAnimation
    from matplotlib.figure import Figure

    from .design import Servo
    from .gait import Trajectory

__all__ = [
    "plot_workspace",
    "plot_gait",
    "animate_walk",
    "plot_design_tradeoff",
    "plot_pose_envelope",
    "leg_colors",
    "world_leg_points",
]

_MM = 1000.0


def _pyplot() -> ModuleType:
    try:
        import matplotlib.pyplot as plt
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise ImportError(
            "plotting needs matplotlib: pip install 'pentapod-kin[plot]'"
        ) from exc
    return plt


def leg_colors(n_legs: int) -> list[Any]:
    """One distinct colour per leg (matplotlib's tab10 cycle)."""
    plt = _pyplot()
    cmap = plt.get_cmap("tab10")
    return [cmap(i % 10) for i in range(n_legs)]


def _workspace_resolution(robot: Robot, resolution: Any, span: float) -> float:
    """``resolution`` checked: positive, and its grids within ``MAX_GRID_POINTS``.

    The ground slice evaluates every leg at each point of a square grid of
    side ``2 span``; the side view a grid of half the step over the leg's
    plane. The finest accepted step follows from the geometry alone.
    """
    step = positive(resolution, "resolution")
    n = robot.n_legs
    per_leg = MAX_GRID_POINTS / n
    plane = (robot.coxa + robot.femur + robot.tibia + 0.04) * (2 * robot.femur + robot.tibia + 0.06)
    finest = max(2 * float(span) / (math.sqrt(per_leg) - 2), 2 * math.sqrt(plane / per_leg))
    if step < finest:
        unit = 10.0 ** (math.floor(math.log10(finest)) - 2)  # three digits, rounded up
        shown = math.ceil(finest / unit) * unit
        raise ValueError(f"resolution must be at least {shown:.3g} m for this robot (at most "
                         f"{MAX_GRID_POINTS} grid points, each leg counted), got {step:g}")
    return step


def plot_workspace(robot: Robot, resolution: float = 0.002, height: float | None = None) -> Figure:
    """Top and side views of each leg's reachable region.

    Parameters
    ----------
    robot : Robot
    resolution : float, default 0.002
        Grid step of the maps, metres.
    height : float, optional
        Height of the hip plane above the ground, metres; default
        ``robot.stand_height``. The top view is the slice at the ground.

    Returns
    -------
    matplotlib.figure.Figure
        Left: the ground slice seen from above, one colour per leg, with the
        body, the hips, the legs in their neutral pose and the neutral feet.
        Right: leg 0's vertical plane through its mount direction, with the
        ground line and the standing leg.

    Raises
    ------
    ValueError
        If ``resolution`` is not positive, or so fine that a grid would hold
        more than :data:`~pentapod_kin.limits.MAX_GRID_POINTS` points.
    """
    h = robot.stand_height if height is None else real(height, "height")
    n = robot.n_legs
    span = np.abs(robot.hip_positions[:, :2]).max() + robot.coxa + robot.femur + robot.tibia
    resolution = _workspace_resolution(robot, resolution, span)
    plt = _pyplot()
    colors = leg_colors(n)
    axis = np.arange(-span, span + resolution, resolution)
    gx, gy = np.meshgrid(axis, axis, indexing="xy")
    ground = np.stack([gx, gy, np.full_like(gx, -h)], -1)
    # every leg's mask on the same grid: feet (..., n_legs, 3) with all legs at each point
    masks = in_workspace(robot, np.broadcast_to(ground[..., None, :], (*gx.shape, n, 3)))
    neutral = inverse(robot, robot.neutral_feet)[0]
    points = leg_points(robot, neutral) * _MM

    fig, (top, side) = plt.subplots(1, 2, figsize=(13, 6), gridspec_kw={"width_ratios": [1, 1]})
    extent = (axis[0] * _MM, axis[-1] * _MM, axis[0] * _MM, axis[-1] * _MM)
    for leg in range(n):
        rgba = np.zeros((*gx.shape, 4))
        rgba[masks[..., leg]] = (*colors[leg][:3], 0.35)
        top.imshow(rgba, origin="lower", extent=extent, interpolation="nearest")
        top.contour(gx * _MM, gy * _MM, masks[..., leg].astype(float), levels=[0.5],
                    colors=[colors[leg]], linewidths=1.0)
        top.plot(points[leg, :, 0], points[leg, :, 1], "-o", color="k", lw=2, ms=3)
    body = plt.Circle((0, 0), robot.body_radius * _MM, fc="0.85", ec="k", zorder=2)
    top.add_patch(body)
    top.plot(*robot.hip_positions[:, :2].T * _MM, "ks", ms=5, zorder=3, label="hips")
    top.plot(*robot.neutral_feet[:, :2].T * _MM, "o", color="orange", mec="k", ms=9, zorder=4,
             label="neutral feet")
    top.set(aspect="equal", xlabel="x (mm, forward)", ylabel="y (mm, left)",
            title=f"Reachable feet on the ground ({h * _MM:.0f} mm below the hips)")
    top.legend(loc="upper right", fontsize=8)

    gamma = robot.mount_angles[0]
    direction = np.array([np.cos(gamma), np.sin(gamma)])
    reach_axis = np.arange(-0.02, robot.coxa + robot.femur + robot.tibia + 0.02, resolution / 2)
    z_axis = np.arange(-(robot.femur + robot.tibia) - 0.02, robot.femur + 0.04, resolution / 2)
    gr, gz = np.meshgrid(reach_axis, z_axis, indexing="xy")
    hip = robot.hip_positions[0]
    plane = np.empty((*gr.shape, n, 3))
    plane[...] = robot.neutral_feet
    plane[..., 0, 0] = hip[0] + gr * direction[0]
    plane[..., 0, 1] = hip[1] + gr * direction[1]
    plane[..., 0, 2] = hip[2] + gz
    side_mask = in_workspace(robot, plane)[..., 0]
    side.contourf(gr * _MM, gz * _MM, side_mask.astype(float), levels=[0.5, 1.5],
                  colors=[colors[0]], alpha=0.35)
    side.contour(gr * _MM, gz * _MM, side_mask.astype(float), levels=[0.5], colors=[colors[0]])
    rel = points[0] - hip * _MM
    side.plot(rel[:, :2] @ direction, rel[:, 2], "-o", color="k", lw=2.5, ms=4, label="leg 0")
    side.axhline(-h * _MM, color="saddlebrown", lw=2, label="ground")
    side.axhline((-h + 0.03) * _MM, color="saddlebrown", lw=1, ls="--",
                 label="30 mm swing lift")
    foot_rel = robot.neutral_feet[0] - hip
    side.plot(foot_rel[:2] @ direction * _MM, foot_rel[2] * _MM, "o", color="orange", mec="k",
              ms=9, label="neutral foot")
    side.set(aspect="equal", xlabel="distance from hip along the mount direction (mm)",
             ylabel="height above the hip (mm)",
             title="Leg 0 side view: reachable region inside the joint limits")
    side.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    return fig


def world_leg_points(robot: Robot, body: Any, angles: Any) -> np.ndarray:
    """Hip, femur joint, knee and foot of every leg in the world frame.

    Parameters
    ----------
    robot : Robot
    body : array-like, shape (..., 6)
        ``x, y, z, roll, pitch, yaw`` of the body in the world frame.
    angles : array-like, shape (..., n_legs, 3)
        Joint angles, radians.

    Returns
    -------
    points : ndarray, shape (..., n_legs, 4, 3)
        World positions, metres.
    """
    b = np.asarray(body, dtype=float)
    rot = rotation(b)
    pts = leg_points(robot, angles)
    return np.einsum("...ij,...nkj->...nki", rot, pts) + b[..., None, None, :3]


def _stance_hull(xy: np.ndarray) -> np.ndarray:
    """Convex hull of a few points, closed (first corner repeated), for drawing."""
    hull = convex_hull(xy)
    return np.concatenate([hull, hull[:1]])


def plot_gait(robot: Robot, traj: Trajectory, segments: Any = None) -> Figure:
    """Footfall diagram and body path with footprints of a simulated walk.

    Parameters
    ----------
    robot : Robot
    traj : Trajectory
        From :func:`pentapod_kin.gait.simulate`.
    segments : sequence of float, optional
        Times at which the command changed, seconds, drawn as dotted lines.

    Returns
    -------
    matplotlib.figure.Figure
        Top: stance (bars) and swing (gaps) of each leg over time, with the
        number of feet in the air. Bottom: the body path, every foothold
        coloured by leg, the body outline and heading every second.
    """
    plt = _pyplot()
    colors = leg_colors(robot.n_legs)
    dt = float(traj.t[1] - traj.t[0]) if traj.t.size > 1 else 0.01
    fig, (ax_fall, ax_path) = plt.subplots(2, 1, figsize=(9, 11),
                                           gridspec_kw={"height_ratios": [1, 2.2]})
    for leg in range(robot.n_legs):
        stance = traj.contact[:, leg].astype(int)
        edges = np.flatnonzero(np.diff(np.concatenate([[0], stance, [0]])))
        bars = [(traj.t[a], traj.t[b - 1] - traj.t[a] + dt) for a, b in edges.reshape(-1, 2)]
        ax_fall.broken_barh(bars, (leg - 0.4, 0.8), color=colors[leg])
    # a leg never down (disabled) is not counted as in the air
    in_air = (~traj.contact[:, traj.contact.any(axis=0)]).sum(axis=1)
    base = robot.n_legs + 0.2
    ax_fall.step(traj.t, base + 0.4 * in_air, where="post", color="k", lw=0.8)
    for b in () if segments is None else segments:
        ax_fall.axvline(b, color="grey", ls=":", lw=0.8)
    levels = base + 0.4 * np.arange(in_air.max() + 1)
    ax_fall.set_yticks([*range(robot.n_legs), *levels],
                       [f"leg {i}" for i in range(robot.n_legs)]
                       + [f"{k} in air" for k in range(levels.size)])
    ax_fall.set(xlabel="time (s)", xlim=(0, traj.t[-1]),
                title="Footfall diagram: bars are stance, gaps are swing")

    touchdown = traj.contact[1:] & ~traj.contact[:-1]
    for leg in range(robot.n_legs):
        first = [0] if traj.contact[0, leg] else []
        rows = np.concatenate([first, 1 + np.flatnonzero(touchdown[:, leg])]).astype(int)
        ax_path.plot(*traj.feet[rows, leg, :2].T, "o", ms=4, color=colors[leg], label=f"leg {leg}")
    ax_path.plot(traj.body[:, 0], traj.body[:, 1], "k-", lw=1.5, label="body centre")
    ring = np.linspace(0, 2 * np.pi, 60)
    for i in range(0, traj.t.size, max(1, int(round(1.0 / dt)))):
        x, y, yaw = traj.body[i, 0], traj.body[i, 1], traj.body[i, 5]
        ax_path.plot(x + robot.body_radius * np.cos(ring), y + robot.body_radius * np.sin(ring),
                     color="grey", lw=0.6)
        ax_path.arrow(x, y, 0.08 * np.cos(yaw), 0.08 * np.sin(yaw), width=0.004, color="grey")
    ax_path.set(aspect="equal", xlabel="x (m)", ylabel="y (m)",
                title="Body path, footprints and body every 1 s (arrow: heading); "
                f"min margin {1e3 * traj.margin.min():.0f} mm")
    ax_path.legend(loc="best", fontsize=8)
    fig.tight_layout()
    return fig


def animate_walk(
    robot: Robot,
    traj: Trajectory,
    fps: float = 20.0,
    terrain: Any = None,
) -> FuncAnimation:
    """Animate a simulated walk in 3-D, in the style of the report's Figures 14-19.

    Parameters
    ----------
    robot : Robot
    traj : Trajectory
        From :func:`pentapod_kin.gait.simulate`.
    fps : float, default 20
        Frames per second of the animation; rows of ``traj`` are skipped to match.
    terrain : callable, optional
        ``height(x, y)`` drawn as the ground; default flat at ``z = 0``.

    Returns
    -------
    matplotlib.animation.FuncAnimation
        Each frame draws the round body, each leg as its three segments, the
        neutral foot positions (orange, as in the report), the footprints so
        far, the support polygon of the stance feet (dashed) and the centre of
        mass projected on the ground (a cross, red when outside). Save it
        with ``anim.save("walk.gif", writer="pillow")``.

    Raises
    ------
    ValueError
        If ``fps`` is outside ``[MIN_FPS, MAX_FPS]`` or the animation would have
        more than ``MAX_ANIMATION_FRAMES`` frames (see :mod:`pentapod_kin.limits`).
    """
    fps = real(fps, "fps", low=MIN_FPS, high=MAX_FPS)
    dt = float(traj.t[1] - traj.t[0]) if traj.t.size > 1 else 1.0 / fps
    stride = max(1, int(round(1.0 / (fps * dt))))
    rows = np.arange(0, traj.t.size, stride)
    if rows.size > MAX_ANIMATION_FRAMES:
        raise ValueError(f"an animation has at most {MAX_ANIMATION_FRAMES} frames; this walk at "
                         f"fps {fps:g} has {rows.size}")
    plt = _pyplot()
    from matplotlib.animation import FuncAnimation

    world = world_leg_points(robot, traj.body[rows], traj.angles[rows]) * _MM
    rot = rotation(traj.body[rows])
    ring = np.linspace(0, 2 * np.pi, 41)
    disc = np.stack([robot.body_radius * np.cos(ring), robot.body_radius * np.sin(ring),
                     0 * ring], -1)
    body_ring = (np.einsum("fij,kj->fki", rot, disc) + traj.body[rows, None, :3]) * _MM
    neutral = (np.einsum("fij,nj->fni", rot, robot.neutral_feet)
               + traj.body[rows, None, :3]) * _MM
    touchdown = np.zeros_like(traj.contact)
    touchdown[1:] = traj.contact[1:] & ~traj.contact[:-1]
    touchdown[0] = traj.contact[0]
    if terrain is None:
        from .terrain import flat

        terrain = flat()
    ground = terrain
    colors = leg_colors(robot.n_legs)
    reach = float(np.abs(robot.neutral_feet[:, :2]).max()) * _MM * 1.25
    top = (robot.stand_height + robot.femur + 0.03) * _MM

    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")

    def draw(frame: int) -> tuple[()]:
        ax.cla()
        k = rows[frame]
        cx, cy = traj.body[k, :2] * _MM
        gx, gy = np.meshgrid(np.linspace(cx - reach, cx + reach, 12),
                             np.linspace(cy - reach, cy + reach, 12))
        ax.plot_wireframe(gx, gy, ground(gx / _MM, gy / _MM) * _MM, color="0.6", lw=0.5)
        ax.plot(*body_ring[frame].T, color="k", lw=2)
        for leg in range(robot.n_legs):
            ax.plot(*world[frame, leg].T, "-o", color=colors[leg], lw=2.5, ms=3)
            steps = traj.feet[: k + 1][touchdown[: k + 1, leg], leg] * _MM
            # 3-D axes do not clip: keep the footprints inside the view
            steps = steps[(np.abs(steps[:, 0] - cx) < reach) & (np.abs(steps[:, 1] - cy) < reach)]
            ax.scatter(*steps.T, color=colors[leg], s=8, alpha=0.5, depthshade=False)
        ax.scatter(*neutral[frame].T, color="orange", edgecolor="k", s=30, depthshade=False)
        stance = traj.contact[k]
        if stance.sum() >= 3:
            hull = _stance_hull(traj.feet[k, stance, :2]) * _MM
            hz = ground(hull[:, 0] / _MM, hull[:, 1] / _MM) * _MM
            ax.plot(hull[:, 0], hull[:, 1], hz, color="k", ls="--", lw=1.2)
        com_z = float(ground(traj.body[k, 0], traj.body[k, 1])) * _MM
        ax.scatter([cx], [cy], [com_z], marker="x", color="r" if traj.margin[k] < 0 else "k",
                   s=40, depthshade=False)
        ax.set(xlim=(cx - reach, cx + reach), ylim=(cy - reach, cy + reach),
               zlim=(com_z - 10, com_z + top), xlabel="x (mm)", ylabel="y (mm)",
               zlabel="z (mm)")
        ax.set_box_aspect((1, 1, (top + 10) / (2 * reach)))
        ax.set_title(f"t = {traj.t[k]:4.2f} s   margin {traj.margin[k] * _MM:5.1f} mm   "
                     f"feet in air {int((~stance).sum())}", fontsize=10)
        return ()

    return FuncAnimation(fig, draw, frames=rows.size, interval=1000.0 / fps, blit=False)


def plot_design_tradeoff(
    results: np.ndarray,
    default: np.ndarray,
    servos: Mapping[str, Servo] | None = None,
    label: str = "default robot",
) -> Figure:
    """Plot maximum speed against peak joint torque over a design sweep.

    Parameters
    ----------
    results : ndarray, structured
        The result of :func:`pentapod_kin.design.sweep`.
    default : ndarray, shape (), structured
        The :func:`pentapod_kin.design.design_metrics` record of the design to mark.
    servos : mapping of str to Servo, optional
        Servos whose stall torque is drawn; default :data:`pentapod_kin.design.SERVOS`.
    label : str, default "default robot"
        Legend entry of the marked design.

    Returns
    -------
    matplotlib.figure.Figure
        Every feasible design coloured by femur + tibia, the Pareto front
        (:func:`pentapod_kin.design.pareto_front`) as a staircase, a vertical
        line per stall torque (servos with the same rating share one) and the
        marked design as a star.
    """
    from .design import KGF_CM, SERVOS, pareto_front

    plt = _pyplot()
    servos = SERVOS if servos is None else servos
    ok = results["feasible"] & np.isfinite(results["max_speed"])
    torque, speed = results["peak_torque"][ok], results["max_speed"][ok]
    front = pareto_front(speed, torque)
    fig, ax = plt.subplots(figsize=(8.5, 5.5), layout="constrained")
    reach = (results["femur"] + results["tibia"])[ok] * _MM
    points = ax.scatter(torque, speed, c=reach, cmap="viridis", s=22, zorder=2)
    fig.colorbar(points, ax=ax, label="femur + tibia (mm)")
    order = np.argsort(torque[front])
    ax.step(torque[front][order], speed[front][order], where="post", color="tab:red",
            lw=1.5, zorder=3, label="Pareto front")
    ax.scatter(torque[front], speed[front], facecolor="none", edgecolor="tab:red", s=60,
               zorder=3)
    ax.scatter(default["peak_torque"], default["max_speed"], marker="*", s=260,
               color="gold", edgecolor="black", zorder=4,
               label=f"{label} (B={default['femur'] * _MM:.0f}, "
                     f"C={default['tibia'] * _MM:.0f} mm)")
    top = max(torque.max(), default["peak_torque"]) * 1.15
    stalls: dict[float, list[str]] = {}  # servos with the same rating share a line
    for servo in servos.values():
        if servo.stall_torque <= top * 3:
            stalls.setdefault(servo.stall_torque, []).append(servo.name)
    for stall, names in stalls.items():
        ax.axvline(stall, color="0.4", ls="--", lw=1, zorder=1)
        ax.text(stall, 0.98, f" {' / '.join(names)} stall\n {stall / KGF_CM:.1f} kgf cm",
                transform=ax.get_xaxis_transform(), va="top", ha="left", fontsize=8)
    ax.set_xlim(0, max([top, *stalls]) * 1.2)
    ax.set_ylim(0, max(speed.max(), default["max_speed"]) * 1.15)
    ax.set_xlabel("peak joint torque over the walks (N m)")
    ax.set_ylabel("max sustained speed, slowest heading (m/s)")
    ax.set_title(f"Leg length trade-off: {ok.sum()} designs, mass {default['mass']:.2g} kg")
    ax.legend(loc="lower right", fontsize=8)
    ax.grid(alpha=0.3)
    return fig


def plot_pose_envelope(robot: Robot, samples: int = 180,
                       min_margin: float | None = None) -> Figure:
    """Plot the body-pose workspace over the neutral feet planted on flat ground.

    Left: the roll-pitch envelope (the largest tilt in each direction of
    roll and pitch) at three body heights, halfway down its reach, standing
    and halfway up. Right: the reachable shift of the body in x-y at the
    standing height, by reach alone and with the stability margin.

    Parameters
    ----------
    robot : Robot
    samples : int, default 180
        Directions around each envelope.
    min_margin : float, optional
        The stability margin of the right panel's inner curve, metres; by
        default the gait's (:class:`~pentapod_kin.gait.GaitParams`).

    Returns
    -------
    Figure
    """
    from .gait import GaitParams
    from .workspace import pose_limits

    plt = _pyplot()
    h = robot.stand_height
    feet = robot.neutral_feet + [0.0, 0.0, h]
    stand = np.array([0.0, 0.0, h, 0.0, 0.0, 0.0])
    if min_margin is None:
        min_margin = GaitParams().for_robot(robot).min_margin
    angle = np.linspace(0.0, 2.0 * np.pi, samples + 1)
    ring = np.stack([np.cos(angle), np.sin(angle)], axis=-1)
    down, up = (float(pose_limits(robot, stand, feet, [0, 0, s, 0, 0, 0])) for s in (-1, 1))
    fig, (ax_tilt, ax_shift) = plt.subplots(1, 2, figsize=(11, 5.2))
    tilt = np.zeros((samples + 1, 6))
    tilt[:, 3:5] = ring
    for z, style in ((h - 0.5 * down, ":"), (h, "-"), (h + 0.5 * up, "--")):
        t = pose_limits(robot, stand + [0, 0, z - h, 0, 0, 0], feet, tilt)
        ax_tilt.plot(*np.degrees(t[:, None] * ring).T, style,
                     label=f"body at {z * _MM:.0f} mm")
    ax_tilt.set(xlabel="roll, degrees", ylabel="pitch, degrees", aspect="equal",
                title="Tilt over planted feet")
    shift = np.zeros((samples + 1, 6))
    shift[:, :2] = ring
    reach = pose_limits(robot, stand, feet, shift)[:, None] * ring * _MM
    held = pose_limits(robot, stand, feet, shift, min_margin=min_margin)[:, None] * ring * _MM
    ax_shift.fill(*reach.T, alpha=0.25, label="reach and joint limits")
    ax_shift.plot(*held.T, "k--", label=f"and margin {min_margin * _MM:.0f} mm")
    ax_shift.set(xlabel="body x shift, mm", ylabel="body y shift, mm", aspect="equal",
                 title=f"Body shift at {h * _MM:.0f} mm")
    for ax in (ax_tilt, ax_shift):
        ax.axhline(0.0, color="0.8", lw=0.8)
        ax.axvline(0.0, color="0.8", lw=0.8)
        ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    return fig
