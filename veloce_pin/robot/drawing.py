"""3-D drawing of the VELOCE robot from the Pinocchio closed-chain model (matplotlib, Agg).

The drawing is the model, not a re-derivation: the pose X = [x, y, z, alpha] is turned into the
full configuration by :func:`veloce_pin.robot.closed_chain.configuration_from_pose` (inverse kinematics
of Sec. II-B, analytic passive coordinates, loop closures polished by Newton) and every point drawn
is a frame placement ``data.oMf`` of the Pinocchio model built from the URDF of
:mod:`veloce_pin.robot.urdf`:

* base: the circle through the actuator joint frames ``actuator_i`` (radius = their distance to
  the z axis, i.e. R of the model);
* actuators: short segments along each actuator joint's rotation axis (t_i, the frame's y axis,
  the URDF axis is -y), centred at B_i;
* rear arms: ``actuator_i`` -> centre of the parallelogram's upper edge (frames ``rod_i_{a,b}_cross``,
  the elbow E_i), plus that upper edge;
* parallelogram forearms: both rods ``rod_i_{a,b}_cross`` -> ``rod_i_{a,b}_end`` and the lower edge
  between the two sphere centres on the plate half;
* plate halves: one polygon per half through its sphere-centre frames ``plate_upper_sphere_*`` /
  ``plate_lower_sphere_*`` (different colours);
* tool: the axis from the upper half's frame ``plate_upper`` through ``plate_lower`` down to the
  tool point ``payload``, which is marked.

Lengths are in m (axes labelled in m), the pose angle alpha in rad. An unreachable pose raises the
package's :class:`veloce_pin.exceptions.UnreachablePoseError` (naming the chain).
"""

from __future__ import annotations

import math
import os

import numpy as np
import pinocchio as pin

from veloce_pin.exceptions import ArgumentError, UnreachablePoseError
from veloce_pin.files import save_figure
from veloce_pin.params import VeloceParams, default_params
from veloce_pin.robot import closed_chain as cc
from veloce_pin.robot import kinematics as kin

#: drawing-only sizes (not physical parameters): actuator segment length as a fraction of the
#: base radius, and the number of points of the base circle
ACTUATOR_SEGMENT_FRACTION = 0.35
BASE_CIRCLE_POINTS = 120

UPPER_COLOUR = "tab:blue"
LOWER_COLOUR = "tab:orange"
ARM_COLOUR = "tab:green"
ROD_COLOUR = "dimgray"
ACTUATOR_COLOUR = "black"
BASE_COLOUR = "tab:purple"
TOOL_COLOUR = "tab:red"

#: frames labelled with ``frames=True``
KEY_FRAMES = ("actuator_1", "actuator_2", "actuator_3", "actuator_4", "plate_upper", "plate_lower", "tool", "payload")


def _fid(model: pin.Model, name: str) -> int:
    """Frame id by name, BODY frame preferred (``tool`` is both a joint and a body frame)."""
    for ftype in (pin.FrameType.BODY, pin.FrameType.JOINT):
        if model.existFrame(name, ftype):
            return model.getFrameId(name, ftype)
    from veloce_pin.exceptions import ModelError
    raise ModelError(f"drawing: frame '{name}' is not a frame of the Pinocchio model")


def _check_pose(X) -> np.ndarray:
    X = np.asarray(X, dtype=float)
    if X.shape != (4,):
        raise UnreachablePoseError(f"pose must be 4 numbers [x_m, y_m, z_m, alpha_rad], got shape {X.shape}")
    if not np.all(np.isfinite(X)):
        raise UnreachablePoseError(f"pose X = {X.tolist()} contains NaN or inf")
    return X


def robot_geometry(robot: cc.VeloceRobot, X, ws: cc.Workspace | None = None) -> dict:
    """Points [m] of everything drawn, read from the model's frame placements at pose X.

    Returns a dict with ``q`` (28,) the full configuration and arrays (all in the base frame, m):
    ``base_circle`` (n, 3), ``actuator_axes`` (4, 2, 3), ``rear_arms`` (4, 2, 3) (B_i -> E_i),
    ``upper_edges`` (4, 2, 3), ``rods`` (4, 2, 2, 3) (chain, rod a/b, top/bottom), ``lower_edges``
    (4, 2, 3), ``plate_upper`` / ``plate_lower`` (polygons (m, 3) through the half's sphere
    centres, ordered by azimuth), ``tool_axis`` (3, 3) (plate_upper, plate_lower, tool point),
    ``tool_point`` (3,), ``frames`` {name: (3,)} of :data:`KEY_FRAMES`, ``lower_half_chains``.
    """
    X = _check_pose(X)
    ws = cc.make_workspace(robot) if ws is None else ws
    q = cc.configuration_from_pose(robot, X, ws=ws)
    model, data = robot.model, ws.data
    pin.framesForwardKinematics(model, data, q)

    def pos(name: str) -> np.ndarray:
        return data.oMf[_fid(model, name)].translation.copy()

    act_axes, arms, up_edges, rods, low_edges = [], [], [], [], []
    upper_pts, lower_pts = [], []
    lower_chains = []
    B = []
    for i in range(1, 5):
        M = data.oMf[_fid(model, f"actuator_{i}")]
        Bi = M.translation.copy()
        B.append(Bi)
        t = M.rotation[:, 1]  # URDF axis of actuator_i is -y of its frame: y is t_i
        tops = [pos(f"rod_{i}_{r}_cross") for r in ("a", "b")]
        ends = [pos(f"rod_{i}_{r}_end") for r in ("a", "b")]
        half = "plate_lower" if model.existFrame(f"plate_lower_sphere_{i}_a", pin.FrameType.BODY) else "plate_upper"
        spheres = [pos(f"{half}_sphere_{i}_{r}") for r in ("a", "b")]
        (lower_pts if half == "plate_lower" else upper_pts).extend(spheres)
        if half == "plate_lower":
            lower_chains.append(i)
        E = 0.5 * (tops[0] + tops[1])
        arms.append([Bi, E])
        up_edges.append(tops)
        rods.append([[tops[0], ends[0]], [tops[1], ends[1]]])
        low_edges.append(spheres)
        act_axes.append([Bi, t])
    B = np.array(B)
    radius_m = float(np.mean(np.linalg.norm(B[:, :2], axis=1)))
    seg = ACTUATOR_SEGMENT_FRACTION * radius_m
    act_axes = np.array([[b - 0.5 * seg * t, b + 0.5 * seg * t] for b, t in act_axes])
    th = np.linspace(0.0, 2.0 * math.pi, BASE_CIRCLE_POINTS + 1)
    z0 = float(np.mean(B[:, 2]))
    circle = np.stack([radius_m * np.cos(th), radius_m * np.sin(th), np.full_like(th, z0)], axis=1)

    def polygon(points, centre):
        P = np.array(points)
        ang = np.arctan2(P[:, 1] - centre[1], P[:, 0] - centre[0])
        return P[np.argsort(ang)]

    c_up, c_low, tip = pos("plate_upper"), pos("plate_lower"), pos("payload")
    return {
        "q": q,
        "base_circle": circle,
        "actuator_axes": act_axes,
        "rear_arms": np.array(arms),
        "upper_edges": np.array(up_edges),
        "rods": np.array(rods),
        "lower_edges": np.array(low_edges),
        "plate_upper": polygon(upper_pts, c_up) if upper_pts else np.zeros((0, 3)),
        "plate_lower": polygon(lower_pts, c_low) if lower_pts else np.zeros((0, 3)),
        "tool_axis": np.array([c_up, c_low, tip]),
        "tool_point": tip,
        "frames": {n: pos(n) for n in KEY_FRAMES},
        "lower_half_chains": tuple(lower_chains),
    }


def _line(ax, P, **kw):
    P = np.asarray(P)
    return ax.plot(P[..., 0], P[..., 1], P[..., 2], **kw)


def draw_robot(X=None, *, params: VeloceParams | None = None, robot: cc.VeloceRobot | None = None, ax=None,
               frames: bool = False, title: str | None = None, elev_deg: float = 22.0, azim_deg: float = -60.0,
               focus: str = "robot"):
    """Draw VELOCE at pose X = [x_m, y_m, z_m, alpha_rad] (default: ``kinematics.home_pose``).

    ``robot``: a :class:`closed_chain.VeloceRobot` (built from ``params`` if None); ``ax``: an existing
    3-D axes (a new figure otherwise); ``frames``: label the frames of :data:`KEY_FRAMES`;
    ``focus``: "robot" (whole robot) or "plate" (axes limits around the travelling plate and the
    lower ends of the rods, to see the two halves and the screw offset).
    Returns ``(fig, ax, geometry)`` with ``geometry`` of :func:`robot_geometry`.
    Raises :class:`UnreachablePoseError` if X is outside the workspace.
    """
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    if robot is None:
        robot = cc.load_robot(default_params() if params is None else params)
    X = kin.home_pose(robot.params) if X is None else X
    g = robot_geometry(robot, X)
    if ax is None:
        from matplotlib.figure import Figure  # no pyplot: a notebook shows the returned Figure inline

        fig = Figure(figsize=(7, 6))
        ax = fig.add_subplot(projection="3d")
    else:
        fig = ax.figure

    _line(ax, g["base_circle"], color=BASE_COLOUR, lw=1.5, label="base (actuator circle)")
    for i in range(4):
        _line(ax, g["actuator_axes"][i], color=ACTUATOR_COLOUR, lw=5, solid_capstyle="butt",
              label="actuator axes t_i" if i == 0 else None)
        _line(ax, g["rear_arms"][i], color=ARM_COLOUR, lw=4, label="rear arms" if i == 0 else None)
        _line(ax, g["upper_edges"][i], color=ARM_COLOUR, lw=2)
        for r in range(2):
            _line(ax, g["rods"][i, r], color=ROD_COLOUR, lw=1.5, label="forearm rods" if (i == 0 and r == 0) else None)
        _line(ax, g["lower_edges"][i], color=ROD_COLOUR, lw=1.0, ls=":")
    for key, colour, label in (("plate_upper", UPPER_COLOUR, "upper plate half"),
                               ("plate_lower", LOWER_COLOUR, "lower plate half")):
        P = g[key]
        if len(P) >= 3:
            poly = Poly3DCollection([P], facecolor=colour, edgecolor=colour, alpha=0.55, lw=1.5)
            ax.add_collection3d(poly)
            _line(ax, np.vstack([P, P[:1]]), color=colour, lw=2, label=label)
    _line(ax, g["tool_axis"], color=TOOL_COLOUR, lw=2.5, label="tool axis")
    tp = g["tool_point"]
    ax.scatter([tp[0]], [tp[1]], [tp[2]], color=TOOL_COLOUR, s=40, depthshade=False, label="tool point")
    if frames:
        for name, P in g["frames"].items():
            ax.text(P[0], P[1], P[2], " " + name, fontsize=7, color="black")

    if focus == "robot":
        pts = np.concatenate([g["base_circle"], g["rods"].reshape(-1, 3), g["tool_axis"],
                              g["actuator_axes"].reshape(-1, 3)])
    elif focus == "plate":
        pts = np.concatenate([g["plate_upper"], g["plate_lower"], g["tool_axis"], g["lower_edges"].reshape(-1, 3)])
    else:
        raise ArgumentError(f"draw_robot: focus must be 'robot' or 'plate', got {focus!r}")
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    mid, half = 0.5 * (lo + hi), 0.5 * float(np.max(hi - lo)) * 1.05
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(mid[2] - half, mid[2] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.view_init(elev=elev_deg, azim=azim_deg)
    Xv = np.asarray(X, dtype=float)
    ax.set_title(title if title is not None else
                 f"VELOCE at x = {Xv[0]:.3f} m, y = {Xv[1]:.3f} m, z = {Xv[2]:.3f} m, alpha = "
                 f"{math.degrees(Xv[3]):.1f} deg",
                 fontsize=9)
    ax.legend(loc="upper left", fontsize=7)
    return fig, ax, g


def save_drawing(path, X=None, *, params: VeloceParams | None = None, frames: bool = False, dpi: int = 100) -> str:
    """Draw the robot at pose X (see :func:`draw_robot`) and write a PNG to ``path`` atomically.

    The pose is checked before anything is written; returns the path.
    """
    # no pyplot: no backend switch, no global figure
    from matplotlib.figure import Figure

    path = os.fspath(path)
    if not path.lower().endswith(".png"):
        raise ArgumentError(f"{path}: the drawing is written as PNG; give a file name ending in .png")
    robot = cc.load_robot(default_params() if params is None else params)
    X = kin.home_pose(robot.params) if X is None else X
    robot_geometry(robot, X)  # raises UnreachablePoseError before any file is touched
    fig = Figure(figsize=(7, 6))
    draw_robot(X, robot=robot, ax=fig.add_subplot(projection="3d"), frames=frames)
    save_figure(fig, path, dpi=dpi)
    return path
