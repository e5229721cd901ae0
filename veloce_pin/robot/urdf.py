"""URDF tree and loop-closure file of the VELOCE robot, generated from the parameters (Sec. II).

The mechanism is a closed chain; a URDF can only hold a tree, so the robot is described by two
files written side by side by :func:`write_urdf`:

* ``veloce.urdf``: the kinematic tree (z up, gravity along -z, all lengths in m, masses in kg,
  inertias in kg m^2, angles in rad)::

      base -> actuator_i (revolute about -t_i at B_i; angle = q_i of kinematics.py, same sign/zero)
             -> rear_arm_i -> rod_i_a_u1 (about t_i) -> rod_i_a_cross -> rod_i_a_u2 (perpendicular)
             -> rod_i_a -> (fixed) rod_i_a_end                     [same for rod b]
      base -> plate_tx, plate_ty, plate_tz (prismatic), plate_rx, plate_ry, plate_rz (revolute)
             -> plate_upper -> (fixed) plate_upper_sphere_i_{a,b}  [chains on the upper half]
             -> tool (revolute z, angle = alpha) -> (fixed) payload (the tool point)
             -> nut (HELICAL z, written as a ``continuous`` joint) -> plate_lower
             -> (fixed) plate_lower_sphere_i_{a,b}                 [chains on the lower half]

  Each rod's upper sphere is a universal joint made of two revolute joints (Pinocchio's
  ``JointModelUniversal`` of pin 4.1 has wrong derivatives); the rod's spin about
  its own axis is therefore not a coordinate, which is exact because a rod has no axial inertia.
  In the real motion the three plate rotations stay 0 and the nut angle is -alpha.

* ``veloce_closures.yaml``: what the URDF cannot say: the 8 loop closures (each rod end frame
  coincides with a sphere-centre frame on its plate half: a spherical joint, i.e. a 3-D point
  constraint), the helical pitch of the ``nut`` joint (the screw: the lower half rises by
  h = k alpha, k = lead / (2 pi), eqs. (2)-(3)), the actuated joints, gravity, and the forearm
  rod links with the two inertia modes (see :func:`rod_inertia_diag_kgm2`).

The committed files ``urdf/veloce.urdf`` / ``urdf/veloce_closures.yaml`` hold the default
parameters with **uniform rods** (the physical rod); the loader
(:func:`veloce_pin.robot.closed_chain.load_robot`) swaps the rod inertias to the point-mass mode on
request, so one URDF serves both. ``write_urdf(..., forearm="point-mass")`` writes a file with
point-mass rods for other tools.

Shapes of bodies whose rotation never occurs in the real motion (rear-arm inertia about axes other
than its own axis, plate halves, tool transverse inertia) do not influence the dynamics; they are
chosen physically valid (thin rod / disc) only so that URDF tools accept them.

Output is deterministic: floats are written with ``%.15g`` and -0 is written as 0.
"""

from __future__ import annotations

import math
import os
from typing import Any

import numpy as np
import yaml

from veloce_pin.dynamics.settings import FOREARM_MODES
from veloce_pin.exceptions import ArgumentError, ModelError
from veloce_pin.files import write_text
from veloce_pin.params import VeloceParams, default_params
from veloce_pin.robot.kinematics import chain_frames

URDF_NAME = "veloce.urdf"
CLOSURES_NAME = "veloce_closures.yaml"
ROD_TAGS = ("a", "b")  #: rod a sits at +spacing/2 along t_i, rod b at -spacing/2


def _f(x: float) -> str:
    """Deterministic float text (15 significant digits, no negative zero, tiny values -> 0)."""
    x = float(x)
    if not math.isfinite(x):
        raise ModelError(f"non-finite number {x} in the URDF")
    if abs(x) < 1e-15:
        x = 0.0
    s = f"{x:.15g}"
    return "0" if s in ("-0", "0") else s


def _v(xs) -> str:
    return " ".join(_f(x) for x in xs)


def check_forearm(forearm: str) -> str:
    if forearm not in FOREARM_MODES:
        raise ArgumentError(f"unknown forearm mode {forearm!r}; use one of {FOREARM_MODES}")
    return forearm


def rod_inertia_diag_kgm2(mass_kg: float, length_m: float, forearm: str) -> tuple[float, float, float]:
    """Diagonal inertia (Ixx, Iyy, Izz) [kg m^2] of one rod about its centre, rod along z.

    ``"uniform-rod"``: thin uniform rod, m L^2 / 12 transverse, 0 axial.
    ``"point-mass"``: m/2 at each end, m L^2 / 4 transverse, 0 axial: exactly the paper's
    assumption 2 (half of the forearm mass at the elbow, half at the plate), which makes the
    full model and model (7) the same Lagrangian.
    """
    check_forearm(forearm)
    it = mass_kg * length_m ** 2 / (12.0 if forearm == "uniform-rod" else 4.0)
    return (it, it, 0.0)


def rod_links(p: VeloceParams) -> list[str]:
    return [f"rod_{i + 1}_{r}" for i in range(4) for r in ROD_TAGS]


def sphere_points_local(p: VeloceParams) -> np.ndarray:
    """(4, 2, 3) [m]: sphere centre of rod (i, a/b) on its plate half, in the half's frame."""
    u, t, _ = chain_frames(p)
    g = p.geometry
    sgn = np.array([0.5, -0.5])
    return g.plate_radius_m * u[:, None, :] + g.forearm_spacing_m * sgn[None, :, None] * t[:, None, :]


def _half_name(p: VeloceParams, i: int) -> str:
    return "plate_lower" if p.lower_half_mask[i] else "plate_upper"


def _inertial(mass, com, diag, indent="    ") -> list[str]:
    return [f"{indent}<inertial>",
            f'{indent}  <origin xyz="{_v(com)}" rpy="0 0 0"/>',
            f'{indent}  <mass value="{_f(mass)}"/>',
            f'{indent}  <inertia ixx="{_f(diag[0])}" ixy="0" ixz="0" iyy="{_f(diag[1])}" iyz="0" izz="{_f(diag[2])}"/>',
            f"{indent}</inertial>"]


def _link(name, inertial=None) -> list[str]:
    if inertial is None:
        return [f'  <link name="{name}"/>']
    return [f'  <link name="{name}">', *_inertial(*inertial), "  </link>"]


def _joint(name, jtype, parent, child, xyz=(0, 0, 0), rpy=(0, 0, 0), axis=None, limit=None) -> list[str]:
    out = [f'  <joint name="{name}" type="{jtype}">',
           f'    <parent link="{parent}"/>',
           f'    <child link="{child}"/>',
           f'    <origin xyz="{_v(xyz)}" rpy="{_v(rpy)}"/>']
    if axis is not None:
        out.append(f'    <axis xyz="{_v(axis)}"/>')
    if limit is not None:
        lo, hi, eff, vel = limit
        out.append(f'    <limit lower="{_f(lo)}" upper="{_f(hi)}" effort="{_f(eff)}" velocity="{_f(vel)}"/>')
    out.append("  </joint>")
    return out


def urdf_text(p: VeloceParams | None = None, forearm: str = "uniform-rod") -> str:
    """The URDF tree (see module docstring) for parameters ``p`` as a string (deterministic)."""
    p = default_params() if p is None else p
    check_forearm(forearm)
    g, m = p.geometry, p.inertia
    u, t, B = chain_frames(p)
    La, Lf, s = g.rear_arm_length_m, g.forearm_length_m, g.forearm_spacing_m
    az = np.deg2rad(g.actuator_azimuth_deg)
    # rear arm: thin rod along its own x; inertia about the axis (y) = rear_arm_inertia_kgm2
    i_c = m.rear_arm_inertia_kgm2 - m.rear_arm_mass_kg * m.rear_arm_com_m ** 2
    rod_diag = rod_inertia_diag_kgm2(m.forearm_rod_mass_kg, Lf, forearm)
    w_max = p.actuator.max_speed_rpm * 2 * math.pi / 60
    L = ['<?xml version="1.0"?>',
         "<!-- VELOCE 4-DOF parallel robot (Saied et al., IROS 2018): kinematic TREE only.",
         "     Generated by veloce_pin.robot.urdf from the parameters; do not edit by hand (regenerate: veloce-pin "
         "urdf).",
         f"     Forearm rods: {forearm}. Loop closures, the screw pitch of joint 'nut' and the actuated",
         f"     joints are in {CLOSURES_NAME} next to this file. Units: m, kg, kg m^2, rad. -->",
         '<robot name="veloce">',
         *_link("base")]
    for i in range(4):
        c = i + 1
        L += [f"  <!-- chain {c}: azimuth {_f(g.actuator_azimuth_deg[i])} deg, on {_half_name(p, i)} -->"]
        L += _joint(f"actuator_{c}", "revolute", "base", f"rear_arm_{c}", xyz=B[i], rpy=(0, 0, az[i]),
                    axis=(0, -1, 0), limit=(-math.pi, math.pi, p.actuator.peak_torque_Nm, w_max))
        L += _link(f"rear_arm_{c}", (m.rear_arm_mass_kg, (m.rear_arm_com_m, 0, 0), (0.0, i_c, i_c)))
        for r, sg in zip(ROD_TAGS, (0.5, -0.5)):
            rod = f"rod_{c}_{r}"
            L += _joint(f"{rod}_u1", "continuous", f"rear_arm_{c}", f"{rod}_cross", xyz=(La, sg * s, 0), axis=(0, 1, 0))
            L += _link(f"{rod}_cross")
            L += _joint(f"{rod}_u2", "continuous", f"{rod}_cross", rod, axis=(1, 0, 0))
            L += _link(rod, (m.forearm_rod_mass_kg, (0, 0, -Lf / 2), rod_diag))
            L += _joint(f"{rod}_end_joint", "fixed", rod, f"{rod}_end", xyz=(0, 0, -Lf))
            L += _link(f"{rod}_end")
    L += ["  <!-- travelling plate: upper half on a 6-DOF chain (3 prismatic + 3 revolute) -->"]
    big = 10.0 * (La + Lf)
    prev = "base"
    for jn, ax in (("plate_tx", (1, 0, 0)), ("plate_ty", (0, 1, 0)), ("plate_tz", (0, 0, 1))):
        L += _joint(jn, "prismatic", prev, f"{jn}_link", axis=ax, limit=(-big, big, 0, 0))
        L += _link(f"{jn}_link")
        prev = f"{jn}_link"
    for jn, ax in (("plate_rx", (1, 0, 0)), ("plate_ry", (0, 1, 0)), ("plate_rz", (0, 0, 1))):
        child = "plate_upper" if jn == "plate_rz" else f"{jn}_link"
        L += _joint(jn, "continuous", prev, child, axis=ax)
        if child != "plate_upper":
            L += _link(child)
        prev = child
    rp = g.plate_radius_m
    disc = lambda mass: (mass * rp ** 2 / 4, mass * rp ** 2 / 4, mass * rp ** 2 / 2)  # noqa: E731
    L += _link("plate_upper", (m.plate_upper_mass_kg, (0, 0, 0), disc(m.plate_upper_mass_kg)))
    sph = sphere_points_local(p)
    for i in range(4):
        if not p.lower_half_mask[i]:
            for k, r in enumerate(ROD_TAGS):
                L += _joint(f"plate_upper_sphere_{i + 1}_{r}_joint", "fixed", "plate_upper",
                            f"plate_upper_sphere_{i + 1}_{r}", xyz=sph[i, k])
                L += _link(f"plate_upper_sphere_{i + 1}_{r}")
    lt = g.tool_length_m
    L += ["  <!-- tool shaft: revolute about the plate axis, angle alpha; payload point mass at the tool point -->"]
    L += _joint("tool", "continuous", "plate_upper", "tool", axis=(0, 0, 1))
    it_tr = m.tool_inertia_kgm2 / 2 + m.tool_mass_kg * lt ** 2 / 12
    L += _link("tool", (m.tool_mass_kg, (0, 0, -lt / 2), (it_tr, it_tr, m.tool_inertia_kgm2)))
    L += _joint("payload_joint", "fixed", "tool", "payload", xyz=(0, 0, -lt))
    L += _link("payload", (m.payload_kg, (0, 0, 0), (0.0, 0.0, 0.0)))
    L += ["  <!-- HELICAL joint (URDF has no such type): translation = pitch * angle along z,",
          f"       pitch = {_f(-p.screw_k_m_rad)} m/rad (see {CLOSURES_NAME}); nut angle = -alpha in the real motion "
          f"-->"]
    L += _joint("nut", "continuous", "tool", "plate_lower", xyz=(0, 0, -g.plate_half_offset_m), axis=(0, 0, 1))
    L += _link("plate_lower", (m.plate_lower_mass_kg, (0, 0, 0), disc(m.plate_lower_mass_kg)))
    for i in range(4):
        if p.lower_half_mask[i]:
            for k, r in enumerate(ROD_TAGS):
                L += _joint(f"plate_lower_sphere_{i + 1}_{r}_joint", "fixed", "plate_lower",
                            f"plate_lower_sphere_{i + 1}_{r}", xyz=sph[i, k])
                L += _link(f"plate_lower_sphere_{i + 1}_{r}")
    L += ["</robot>", ""]
    return "\n".join(L)


def _r(x: float) -> float:
    return float(_f(x))


def closures_dict(p: VeloceParams | None = None, forearm: str = "uniform-rod") -> dict[str, Any]:
    """The loop-closure / extension data of the URDF (what ``veloce_closures.yaml`` holds)."""
    p = default_params() if p is None else p
    check_forearm(forearm)
    g, m = p.geometry, p.inertia
    k = p.screw_k_m_rad
    pairs = []
    for i in range(4):
        for r in ROD_TAGS:
            pairs.append({"name": f"chain_{i + 1}_rod_{r}", "type": "point",
                          "frame1": f"rod_{i + 1}_{r}_end", "frame2": f"{_half_name(p, i)}_sphere_{i + 1}_{r}"})
    return {
        "format": "veloce_pin closures 1",
        "urdf": URDF_NAME,
        "robot": "veloce",
        "generated_from": "veloce_pin.robot.urdf.write_urdf (parameters: " + str(p.origin) + ")",
        "gravity_m_s2": [0.0, 0.0, -_r(m.gravity_m_s2)],
        "actuated_joints": [f"actuator_{i + 1}" for i in range(4)],
        "loop_closures": pairs,
        "helical_joints": [{"joint": "nut", "axis": [0.0, 0.0, 1.0], "pitch_m_rad": _r(-k),
                            "note": "URDF declares it continuous; translation along axis = pitch * angle"}],
        "screw": {"lead_m": _r(g.screw_lead_m), "k_m_rad": _r(k), "upper_half": "plate_upper",
                  "lower_half": "plate_lower",
                  "relation": "lower half rises by h = k * alpha relative to the upper half (nut angle = -alpha)"},
        "forearm_rods": {"links": rod_links(p), "mode_in_urdf": forearm, "mass_kg": _r(m.forearm_rod_mass_kg),
                         "length_m": _r(g.forearm_length_m), "axis": [0.0, 0.0, -1.0],
                         "modes": {"uniform-rod": "transverse m L^2/12 about the centre, axial 0",
                                   "point-mass": "transverse m L^2/4 about the centre, axial 0 (m/2 at each end)"}},
        "tool_point": "payload",
        "plate_frame": "plate_upper",
        "tool_frame": "tool",
    }


def closures_text(p: VeloceParams | None = None, forearm: str = "uniform-rod") -> str:
    head = ("# VELOCE loop closures and URDF extensions, generated by veloce_pin.robot.urdf; do not edit by hand.\n"
            "# Each loop closure is a spherical joint: frame1 and frame2 coincide (3-D point constraint).\n")
    return head + yaml.safe_dump(closures_dict(p, forearm), sort_keys=False, default_flow_style=None, width=120)



def write_urdf(p: VeloceParams | None = None, out_dir: str | os.PathLike = "urdf",
               forearm: str = "uniform-rod") -> tuple[str, str]:
    """Write ``veloce.urdf`` and ``veloce_closures.yaml`` into ``out_dir`` (atomic); return the paths.

    Both texts are generated in memory first, so nothing is written half way.
    """
    p = default_params() if p is None else p
    out_dir = os.fspath(out_dir)
    u_text, c_text = urdf_text(p, forearm), closures_text(p, forearm)
    os.makedirs(out_dir, exist_ok=True)
    up, cp = os.path.join(out_dir, URDF_NAME), os.path.join(out_dir, CLOSURES_NAME)
    write_text(up, u_text)
    write_text(cp, c_text)
    return up, cp
