"""Full closed-chain rigid-body dynamics of VELOCE in Pinocchio (checks model (7) of the paper).

The URDF tree of :mod:`veloce_pin.robot.urdf` (28 one-DOF joints: 4 actuators, 8 rods x 2 universal
angles, 6 plate coordinates, tool, nut) plus 8 point loop closures (24 rows) give a closed chain of
mobility 4. With actuated velocities v_a (the motor rates q' of eq. (7)):

* position (:func:`assemble`): kinematics.forward_kinematics gives X, the passive coordinates follow
  in closed form (rod directions, plate pose, nut = -alpha); a Newton step on the closure gap over
  the passive coordinates is taken only if the gap exceeds ``tol_m``;
* velocity (:func:`velocity_map`): v = G v_a with G[a] = I, G[p] = -J_p^-1 J_a (J G = 0);
* acceleration (:func:`full_motion`): a = G a_a - J_p^-1 gamma, gamma = J' v (closure drift);
* inverse dynamics (:func:`inverse_dynamics`): tau_a = G^T rnea(q, v, a) (virtual work: the exact
  projection of the tree dynamics onto the closed chain; the closure forces do no work on G);
* forward dynamics (:func:`forward_dynamics`): ``pin.constraintDynamics`` with tau = S^T tau_a (the
  verified reference), or the reduced form M_r a_a = tau_a - h_r with M_r = G^T M G,
  h_r = G^T rnea(q, v, a_p0), a_p0 = -J_p^-1 gamma (``method="reduced"``).

Where J_p is rank deficient (a closure set with redundant rows, or a singular pose), the solves use
a rank-revealing least squares (``numpy.linalg.lstsq``) instead of LU.

Rotor inertia (eq. (8)'s J): ``load_robot(..., rotor_inertia_kgm2=J)`` (one value or one per actuated
joint, [kg m^2]) sets ``model.armature`` on the 4 actuated joints when the robot is built (a built model is
never written into afterwards). Checked on pin 4.1.0: ``rnea``, ``crba``, ``aba`` and ``constraintDynamics``
all include ``model.armature`` (a tau += armature * a on the diagonal), so tau_a = G^T rnea includes
J q'' and forward/inverse dynamics stay consistent (tests/test_closed_chain.py checks FD(ID) with
armature).

Units: lengths m, angles rad, velocities m/s or rad/s, torques N m, forces N.
"""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
import pinocchio as pin
import scipy.linalg as sla

from veloce_pin.exceptions import ArgumentError, ConvergenceError, DataError, ModelError, SingularityError
from veloce_pin.files import read_document
from veloce_pin.params import VeloceParams, default_params
from veloce_pin.robot import kinematics as kin
from veloce_pin.robot.urdf import CLOSURES_NAME, check_forearm, closures_dict, rod_inertia_diag_kgm2, urdf_text
from veloce_pin.robot.urdf_check import check_urdf_tree

__all__ = ["FD_METHODS", "VeloceRobot", "Workspace", "check_closures", "build_model", "load_robot", "load_robot_files",
           "make_workspace",
           "analytic_configuration", "closure_gap_m", "closure_jacobian", "closure_gap_and_jacobian",
           "configuration_from_pose", "assemble", "platform_pose", "velocity_map", "closure_drift", "full_motion",
           "inverse_dynamics", "inverse_dynamics_cartesian", "tree_acceleration", "forward_dynamics",
           "kinetic_energy_J", "potential_energy_J"]

FD_METHODS = ("constraint", "reduced")


# --------------------------------------------------------------------------------------------
# model building: walk the URDF ourselves so that the 'nut' joint becomes a helical joint
# --------------------------------------------------------------------------------------------
def _floats(text: str | None, n: int, what: str, default=None) -> np.ndarray:
    if text is None:
        if default is None:
            raise ModelError(f"{what}: missing attribute")
        return np.array(default, dtype=float)
    try:
        vals = np.array([float(x) for x in text.split()], dtype=float)
    except ValueError:
        raise ModelError(f"{what}: not numbers: {text!r}") from None
    if vals.shape != (n,) or not np.all(np.isfinite(vals)):
        raise ModelError(f"{what}: expected {n} finite numbers, got {text!r}")
    return vals


def _origin(el, what: str) -> pin.SE3:
    o = el.find("origin")
    if o is None:
        return pin.SE3.Identity()
    xyz = _floats(o.get("xyz"), 3, f"{what} origin xyz", (0, 0, 0))
    rpy = _floats(o.get("rpy"), 3, f"{what} origin rpy", (0, 0, 0))
    return pin.SE3(pin.rpy.rpyToMatrix(*rpy), xyz)


def _link_inertia(link, what: str) -> pin.Inertia:
    ine = link.find("inertial")
    if ine is None:
        return pin.Inertia.Zero()
    M = _origin(ine, what)
    mass = float(ine.find("mass").get("value"))  # numbers checked by check_urdf_tree
    iel = ine.find("inertia")
    I = np.zeros((3, 3))
    for (r, c), key in zip([(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)],
                           ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]):
        I[r, c] = I[c, r] = float(iel.get(key))
    # inertia about the com, expressed in the inertial frame -> link frame
    return M.act(pin.Inertia(mass, np.zeros(3), I))


def _joint_model(jtype: str, axis: np.ndarray, helical_pitch: float | None, what: str):
    ax = axis / np.linalg.norm(axis)
    unit = {(1, 0, 0): "X", (0, 1, 0): "Y", (0, 0, 1): "Z"}.get(tuple(np.round(ax, 15)))
    if helical_pitch is not None:
        if jtype not in ("revolute", "continuous"):
            raise ModelError(f"{what}: a helical joint must be written as revolute/continuous in the URDF, "
                             f"got {jtype!r}")
        if unit:
            return getattr(pin, f"JointModelH{unit}")(helical_pitch)
        return pin.JointModelHelicalUnaligned(ax, helical_pitch)
    if jtype in ("revolute", "continuous"):
        return getattr(pin, f"JointModelR{unit}")() if unit else pin.JointModelRevoluteUnaligned(ax)
    if jtype == "prismatic":
        return getattr(pin, f"JointModelP{unit}")() if unit else pin.JointModelPrismaticUnaligned(ax)
    raise ModelError(f"{what}: unsupported joint type {jtype!r} "
                     "(the VELOCE tree uses revolute, continuous, prismatic, fixed)")


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def check_closures(closures, source: str) -> None:
    """Check the layout of a closure file (:func:`veloce_pin.robot.urdf.closures_dict`); :class:`ModelError`
    naming the key if wrong. Required: ``actuated_joints`` (list of joint names), ``loop_closures`` (list of
    mappings with ``name``, ``frame1``, ``frame2``); optional: ``helical_joints`` (mappings with ``joint`` and a
    finite ``pitch_m_rad`` [m/rad]), ``gravity_m_s2`` (3 finite numbers), ``forearm_rods`` (``links``,
    ``length_m`` > 0 [m], ``mode_in_urdf``), ``plate_frame`` / ``tool_frame`` / ``tool_point`` (frame names)."""
    def names(key, val):
        if not isinstance(val, list) or not all(isinstance(x, str) for x in val):
            raise ModelError(f"{source}: '{key}' must be a list of names, got {val!r}")

    if not isinstance(closures, dict):
        raise ModelError(f"{source}: top level must be a mapping")
    for key in ("actuated_joints", "loop_closures"):
        if key not in closures:
            raise ModelError(f"{source}: missing key '{key}'")
    names("actuated_joints", closures["actuated_joints"])
    lc = closures["loop_closures"]
    if not isinstance(lc, list):
        raise ModelError(f"{source}: 'loop_closures' must be a list of mappings, got {lc!r}")
    for i, c in enumerate(lc):
        if not isinstance(c, dict) or not all(isinstance(c.get(k), str) for k in ("name", "frame1", "frame2")):
            raise ModelError(f"{source}: 'loop_closures' entry {i + 1} must be a mapping with the names 'name', "
                             f"'frame1', 'frame2', got {c!r}")
        if not isinstance(c.get("type", "point"), str):
            raise ModelError(f"{source}: 'loop_closures' entry {i + 1}: 'type' must be a name")
    hj = closures.get("helical_joints", [])
    if hj is not None:
        if not isinstance(hj, list):
            raise ModelError(f"{source}: 'helical_joints' must be a list of mappings, got {hj!r}")
        for i, h in enumerate(hj):
            if not isinstance(h, dict) or not isinstance(h.get("joint"), str) or not _is_number(h.get("pitch_m_rad")):
                raise ModelError(f"{source}: 'helical_joints' entry {i + 1} must be a mapping with a joint name "
                                 f"'joint' and a finite 'pitch_m_rad' [m/rad], got {h!r}")
    if "gravity_m_s2" in closures:
        g = closures["gravity_m_s2"]
        if not isinstance(g, list) or len(g) != 3 or not all(_is_number(x) for x in g):
            raise ModelError(f"{source}: 'gravity_m_s2' must be 3 finite numbers [m/s^2], got {g!r}")
    fr = closures.get("forearm_rods", {})
    if not isinstance(fr, dict):
        raise ModelError(f"{source}: 'forearm_rods' must be a mapping, got {fr!r}")
    if "links" in fr:
        names("forearm_rods.links", fr["links"])
        if not (_is_number(fr.get("length_m")) and fr["length_m"] > 0):
            raise ModelError(f"{source}: 'forearm_rods.length_m' must be a positive number [m], got "
                             f"{fr.get('length_m')!r}")
    for key in ("plate_frame", "tool_frame", "tool_point"):
        if key in closures and not isinstance(closures[key], str):
            raise ModelError(f"{source}: '{key}' must be a frame name, got {closures[key]!r}")


def build_model(urdf_xml: str, closures: dict, source: str = "<urdf>") -> pin.Model:
    """Pinocchio model of the URDF tree, with the closure file's helical joints and gravity.

    Joints are added depth first in document order; every URDF link becomes a BODY frame (its
    placement in the parent joint), so closure frames are found by link name.
    """
    try:
        root = ET.fromstring(urdf_xml)
    except ET.ParseError as exc:
        raise ModelError(f"{source}: not valid XML: {exc}") from None
    check_urdf_tree(root, source)
    links = {el.get("name"): el for el in root.findall("link")}
    joints = root.findall("joint")
    children: dict[str, list] = {}
    child_links = set()
    for j in joints:
        name = j.get("name")
        par, chi = j.find("parent"), j.find("child")
        if par is None or chi is None:
            raise ModelError(f"{source}: joint '{name}' needs <parent> and <child>")
        for ln in (par.get("link"), chi.get("link")):
            if ln not in links:
                raise ModelError(f"{source}: joint '{name}' names unknown link '{ln}'")
        children.setdefault(par.get("link"), []).append(j)
        child_links.add(chi.get("link"))
    roots = [n for n in links if n not in child_links]
    if len(roots) != 1:
        raise ModelError(f"{source}: expected one root link, found {roots}")
    helical = {}
    for h in closures.get("helical_joints", []) or []:
        helical[h["joint"]] = float(h["pitch_m_rad"])
    jnames = {j.get("name") for j in joints}
    for hj in helical:
        if hj not in jnames:
            raise ModelError(f"{source}: helical joint '{hj}' of the closure file is not a joint of the URDF")

    model = pin.Model()
    model.name = root.get("name", "robot")
    model.gravity = pin.Motion(np.array(closures.get("gravity_m_s2", [0, 0, -9.81]), dtype=float), np.zeros(3))
    root_name = roots[0]
    f0 = model.addFrame(pin.Frame(root_name, 0, 0, pin.SE3.Identity(), pin.FrameType.BODY))
    model.appendBodyToJoint(0, _link_inertia(links[root_name], f"{source}: link '{root_name}'"), pin.SE3.Identity())

    # depth first, document order (Pinocchio's crba / constraintDynamics need every subtree's
    # velocity indices to be contiguous, i.e. joints numbered in depth-first order)
    def visit(lname: str, jid: int, M_link: pin.SE3, fid: int) -> None:
        for j in children.get(lname, []):
            name, jtype = j.get("name"), j.get("type")
            child = j.find("child").get("link")
            what = f"{source}: joint '{name}'"
            M_j = M_link * _origin(j, what)
            if jtype == "fixed":
                cf = model.addFrame(pin.Frame(child, jid, fid, M_j, pin.FrameType.BODY))
                model.appendBodyToJoint(jid, _link_inertia(links[child], f"{source}: link '{child}'"), M_j)
                visit(child, jid, M_j, cf)
                continue
            ax_el = j.find("axis")
            axis = _floats(ax_el.get("xyz") if ax_el is not None else None, 3, f"{what} axis", (1, 0, 0))
            if np.linalg.norm(axis) < 1e-12:
                raise ModelError(f"{what}: zero axis")
            jm = _joint_model(jtype, axis, helical.get(name), what)
            nj = model.addJoint(jid, jm, M_j, name)
            jf = model.addJointFrame(nj, fid)
            cf = model.addBodyFrame(child, nj, pin.SE3.Identity(), jf)
            model.appendBodyToJoint(nj, _link_inertia(links[child], f"{source}: link '{child}'"), pin.SE3.Identity())
            visit(child, nj, pin.SE3.Identity(), cf)

    visit(root_name, 0, pin.SE3.Identity(), f0)
    return model


# --------------------------------------------------------------------------------------------
# the robot (immutable) and its workspace (per-call data)
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class VeloceRobot:
    """Immutable closed-chain model: Pinocchio tree + 8 point loop closures.

    ``actuated_v`` (4,) / ``passive_v`` (24,) index v (nq == nv: q uses the same indices).
    ``frame1_ids`` / ``frame2_ids`` (8,): the closure frame pairs (rod end, sphere centre on the
    plate half), in the order of ``closure_names``.
    """

    params: VeloceParams
    forearm: str
    model: pin.Model
    constraint_models: tuple
    actuated_v: np.ndarray
    passive_v: np.ndarray
    closure_names: tuple = ()
    frame1_ids: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    frame2_ids: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    rod_v: np.ndarray = field(default_factory=lambda: np.zeros(0, int))  # (4, 2, 2): chain, rod a/b, (u1, u2)
    plate_v: np.ndarray = field(default_factory=lambda: np.zeros(0, int))  # (6,): tx ty tz rx ry rz
    tool_v: int = -1
    nut_v: int = -1
    plate_frame_id: int = -1
    tool_frame_id: int = -1
    tool_point_frame_id: int = -1
    helical_pitch_m_rad: float = 0.0
    rotor_inertia_kgm2: float | tuple = 0.0  # [kg m^2]: as given to load_robot, one value or 4 (actuated joints)
    closures: dict = field(default_factory=dict)

    @property
    def _fid_list(self) -> list:
        return self.frame1_ids.tolist() + self.frame2_ids.tolist()

    @property
    def nv(self) -> int:
        return self.model.nv


def _frame_id(model: pin.Model, name: str, source: str) -> int:
    if not model.existFrame(name, pin.FrameType.BODY):
        raise ModelError(f"{source}: frame '{name}' named in the closure file is not a link of the URDF")
    return model.getFrameId(name, pin.FrameType.BODY)


def _joint_v(model: pin.Model, name: str, source: str) -> int:
    if not model.existJointName(name):
        raise ModelError(f"{source}: joint '{name}' not found in the URDF")
    return model.joints[model.getJointId(name)].idx_v


def _make_robot(p: VeloceParams, urdf_xml: str, closures: dict, forearm: str, rotor_inertia_kgm2,
                source: str) -> VeloceRobot:
    check_forearm(forearm)
    J = np.asarray(rotor_inertia_kgm2, dtype=float)
    if J.shape not in ((), (4,)) or not (np.all(J >= 0) and np.all(np.isfinite(J))):
        raise ArgumentError(f"rotor_inertia_kgm2 must be one or 4 finite values >= 0 [kg m^2], "
                            f"got {rotor_inertia_kgm2}")
    model = build_model(urdf_xml, closures, source)
    if model.nq != model.nv:
        raise ModelError(f"{source}: nq = {model.nq} != nv = {model.nv} (the VELOCE tree uses 1-DOF joints only)")
    # forearm mode: replace each rod link's inertia (mass, com kept) by the requested rod model
    fr = closures.get("forearm_rods", {})
    if fr.get("mode_in_urdf") != forearm:
        for ln in fr.get("links", []):
            fid = _frame_id(model, ln, source)
            jid = model.frames[fid].parentJoint
            old = model.inertias[jid]
            if not np.allclose(model.frames[fid].placement.homogeneous, np.eye(4)):
                raise ModelError(f"{source}: rod link '{ln}' is not the body of its joint")
            d = rod_inertia_diag_kgm2(old.mass, float(fr["length_m"]), forearm)
            model.inertias[jid] = pin.Inertia(old.mass, old.lever, np.diag(d))
    act = [_joint_v(model, n, source) for n in closures["actuated_joints"]]
    if len(act) != 4:
        raise ModelError(f"{source}: expected 4 actuated joints, got {closures['actuated_joints']}")
    for v, Jv in zip(act, np.broadcast_to(J, (4,))):
        model.armature[v] = Jv
    names, f1, f2 = [], [], []
    for c in closures["loop_closures"]:
        if c.get("type", "point") != "point":
            raise ModelError(f"{source}: closure '{c.get('name')}': only type 'point' is supported")
        names.append(c["name"])
        f1.append(_frame_id(model, c["frame1"], source))
        f2.append(_frame_id(model, c["frame2"], source))
    # constraints only after the WHOLE tree is built (they capture model.nv)
    cms = []
    for name, a, b in zip(names, f1, f2):
        fa, fb = model.frames[a], model.frames[b]
        cm = pin.RigidConstraintModel(pin.ContactType.CONTACT_3D, model, fa.parentJoint, fa.placement,
                                      fb.parentJoint, fb.placement, pin.ReferenceFrame.LOCAL)
        cm.name = name
        cms.append(cm)
    passive = np.array(sorted(set(range(model.nv)) - set(act)))
    rod_v = np.array([[[_joint_v(model, f"rod_{i + 1}_{r}_u{k}", source) for k in (1, 2)] for r in ("a", "b")]
                      for i in range(4)])
    plate_v = np.array([_joint_v(model, n, source)
                        for n in ("plate_tx", "plate_ty", "plate_tz", "plate_rx", "plate_ry", "plate_rz")])
    hel = (closures.get("helical_joints") or [None])[0]
    if hel is None:
        raise ModelError(f"{source}: 'helical_joints' must give the screw joint 'nut' and its pitch_m_rad [m/rad]")
    robot = VeloceRobot(
        params=p, forearm=forearm, model=model, constraint_models=tuple(cms),
        actuated_v=np.array(act), passive_v=passive, closure_names=tuple(names),
        frame1_ids=np.array(f1), frame2_ids=np.array(f2), rod_v=rod_v, plate_v=plate_v,
        tool_v=_joint_v(model, "tool", source), nut_v=_joint_v(model, "nut", source),
        plate_frame_id=_frame_id(model, closures.get("plate_frame", "plate_upper"), source),
        tool_frame_id=_frame_id(model, closures.get("tool_frame", "tool"), source),
        tool_point_frame_id=_frame_id(model, closures.get("tool_point", "payload"), source),
        helical_pitch_m_rad=float(hel.get("pitch_m_rad", 0.0)),
        rotor_inertia_kgm2=float(J) if J.ndim == 0 else tuple(float(x) for x in J),
        closures=closures)
    for arr in (robot.actuated_v, robot.passive_v, robot.frame1_ids, robot.frame2_ids, robot.rod_v, robot.plate_v):
        arr.setflags(write=False)
    return robot


def load_robot(params: VeloceParams | None = None, forearm: str = "point-mass",
               rotor_inertia_kgm2: float | Sequence[float] = 0.0) -> VeloceRobot:
    """Closed-chain robot built in memory from ``params`` (default parameters if None).

    The URDF text is exactly :func:`veloce_pin.robot.urdf.urdf_text` (the committed ``urdf/veloce.urdf``
    for default parameters, uniform rods); ``forearm`` selects the rod inertias ("point-mass":
    assumption 2 of the paper, exact; "uniform-rod"). ``rotor_inertia_kgm2`` [kg m^2], one value for all or one
    per actuated joint (I..IV), goes into ``model.armature`` of the actuated joints (0: no rotor inertia).
    """
    p = default_params() if params is None else params
    return _make_robot(p, urdf_text(p), closures_dict(p), forearm, rotor_inertia_kgm2, "<generated URDF>")


def load_robot_files(urdf_path, closures_path=None, params: VeloceParams | None = None, forearm: str = "point-mass",
                     rotor_inertia_kgm2: float | Sequence[float] = 0.0) -> VeloceRobot:
    """Closed-chain robot from a URDF file and its closure file (default: ``veloce_closures.yaml`` next to it).

    ``params`` (default parameters if None) are used for the analytic assembly (kinematics.py);
    they must describe the same robot as the files (:func:`assemble` then checks the closure gap).
    """
    urdf_path = os.fspath(urdf_path)
    if closures_path is None:
        closures_path = os.path.join(os.path.dirname(urdf_path), CLOSURES_NAME)
    closures_path = os.fspath(closures_path)
    try:
        with open(urdf_path) as fh:
            xml = fh.read()
    except OSError as exc:
        raise ModelError(f"{urdf_path}: cannot read URDF ({exc.strerror})") from None
    except UnicodeDecodeError:
        raise ModelError(f"{urdf_path}: not a text (UTF-8) URDF file") from None
    closures = read_document(closures_path, "closure file", ModelError)
    check_closures(closures, closures_path)
    p = default_params() if params is None else params
    return _make_robot(p, xml, closures, forearm, rotor_inertia_kgm2, urdf_path)


class Workspace:
    """Per-call data of a :class:`VeloceRobot`: pin.Data, constraint datas, warm starts, buffers."""

    def __init__(self, robot: VeloceRobot, mu: float = 1e-10, accuracy: float = 1e-14, max_iter: int = 20):
        self.robot = robot
        self.data = robot.model.createData()
        self.constraint_datas = tuple(cm.createData() for cm in robot.constraint_models)
        self._cm_vec = pin.StdVec_RigidConstraintModel()
        for cm in robot.constraint_models:
            self._cm_vec.append(cm)
        self._cd_vec = pin.StdVec_RigidConstraintData()
        for cd in self.constraint_datas:
            self._cd_vec.append(cd)
        pin.initConstraintDynamics(robot.model, self.data, self._cm_vec, self._cd_vec)
        # mu > 0: proximal regularisation, needed when closure rows are redundant (notes, pin 4.1)
        self.settings = pin.ProximalSettings(accuracy, accuracy, mu, max_iter)
        self.last_X = kin.home_pose(robot.params)
        self.tau = np.zeros(robot.nv)
        self.zeros_v = np.zeros(robot.nv)
        self._jac_cache = None  # (q, gap, J) of the last closure Jacobian
        self._maps_cache = None  # (G, J_p solver, J) at that q


def make_workspace(robot: VeloceRobot, **kw) -> Workspace:
    return Workspace(robot, **kw)


# --------------------------------------------------------------------------------------------
# configuration
# --------------------------------------------------------------------------------------------
def _rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def analytic_configuration(robot: VeloceRobot, X: np.ndarray, q_a: np.ndarray) -> np.ndarray:
    """Full q (28,) in closed form from the pose X and the motor angles q_a (kinematics.py, Sec. II-B).

    Rod direction d_i = (P_i - E_i) / L_f, expressed in rear-arm frame i (R = Rz(theta_i) Ry(-q_i)),
    gives the universal angles (a, b) with d = Ry(a) Rx(b) (0, 0, -1): b = asin(d_y),
    a = atan2(-d_x, -d_z); plate coordinates [x, y, z, 0, 0, 0], tool = alpha, nut = -alpha.
    """
    p = robot.params
    X = np.asarray(X, dtype=float)
    q_a = np.asarray(q_a, dtype=float)
    d = (kin.attachment_points(p, X) - kin.elbow_points(p, q_a)) / p.geometry.forearm_length_m  # (4, 3)
    th = np.deg2rad(p.geometry.actuator_azimuth_deg)
    c, s = np.cos(th), np.sin(th)
    # R^T d with R = Rz(th) Ry(-q): first Rz^T, then Ry(-q)^T = Ry(q)
    dx1 = c * d[:, 0] + s * d[:, 1]
    dy1 = -s * d[:, 0] + c * d[:, 1]
    dz1 = d[:, 2]
    cq, sq = np.cos(q_a), np.sin(q_a)
    dx = cq * dx1 + sq * dz1
    dz = -sq * dx1 + cq * dz1
    b = np.arcsin(np.clip(dy1, -1.0, 1.0))
    a = np.arctan2(-dx, -dz)
    q = np.zeros(robot.nv)
    q[robot.actuated_v] = q_a
    q[robot.rod_v[:, :, 0]] = a[:, None]
    q[robot.rod_v[:, :, 1]] = b[:, None]
    q[robot.plate_v[:3]] = X[:3]
    q[robot.tool_v] = X[3]
    q[robot.nut_v] = -X[3]
    return q


def _frames_and_jacobian(robot: VeloceRobot, ws: Workspace, q: np.ndarray, jacobian: bool):
    """Closure-frame positions (16, 3) [m] and, if asked, their LOCAL_WORLD_ALIGNED point Jacobians (16, 3, nv)."""
    model, data = robot.model, ws.data
    fl = robot._fid_list
    if jacobian:
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
    else:
        pin.framesForwardKinematics(model, data, q)
    P = np.array([data.oMf[f].translation for f in fl])
    if not jacobian:
        return P, None
    Jf = np.array([pin.getFrameJacobian(model, data, f, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)[:3] for f in fl])
    return P, Jf


def closure_gap_m(robot: VeloceRobot, ws: Workspace, q: np.ndarray) -> float:
    """max over the 8 closure pairs of |p1 - p2| [m] at configuration q."""
    P, _ = _frames_and_jacobian(robot, ws, np.asarray(q, dtype=float), False)
    n = len(robot.frame1_ids)
    return float(np.max(np.linalg.norm(P[:n] - P[n:], axis=1)))


def closure_jacobian(robot: VeloceRobot, ws: Workspace, q: np.ndarray) -> np.ndarray:
    """(24, 28): d(p1 - p2)/dq of the 8 closure pairs, LOCAL_WORLD_ALIGNED position rows (3 per pair)."""
    return closure_gap_and_jacobian(robot, ws, np.asarray(q, dtype=float))[1].copy()


def closure_gap_and_jacobian(robot: VeloceRobot, ws: Workspace, q: np.ndarray):
    """(gap (24,) [m], J (24, nv)) at q: p1 - p2 of the 8 closure pairs and its LOCAL_WORLD_ALIGNED
    position Jacobian from one forward pass; the last result is cached in ``ws`` (keyed by the values of q),
    so that assemble -> forward/inverse dynamics at the same q computes the Jacobian once."""
    c = ws._jac_cache
    if c is not None and np.array_equal(c[0], q):
        return c[1], c[2]
    P, Jf = _frames_and_jacobian(robot, ws, q, True)
    n = len(robot.frame1_ids)
    e, J = (P[:n] - P[n:]).reshape(-1), (Jf[:n] - Jf[n:]).reshape(3 * n, robot.nv)
    ws._jac_cache = (np.array(q, dtype=float), e, J)
    ws._maps_cache = None
    return e, J


def _newton_passive(robot, ws, q, tol_m, max_iter=20):
    gap = np.inf
    for _ in range(max_iter):
        e, J = closure_gap_and_jacobian(robot, ws, q)
        gap = float(np.max(np.abs(e)))
        if gap <= tol_m:
            return q, gap
        dq, *_ = np.linalg.lstsq(J[:, robot.passive_v], e, rcond=None)
        q = q.copy()
        q[robot.passive_v] -= dq
    e, _ = closure_gap_and_jacobian(robot, ws, q)
    gap = float(np.max(np.abs(e)))
    if gap > tol_m:
        raise ConvergenceError(f"loop-closure assembly: gap {gap:.3g} m > {tol_m:.1g} m after {max_iter} Newton steps")
    return q, gap


def configuration_from_pose(robot: VeloceRobot, X: np.ndarray, q_a: np.ndarray | None = None,
                            ws: Workspace | None = None, tol_m: float = 1e-12) -> np.ndarray:
    """Full q (28,) from the pose X = [x, y, z, alpha] (IK of kinematics.py if q_a is None),
    analytic passive coordinates polished by Newton (on the passive coordinates) to ``tol_m`` [m]."""
    X = np.asarray(X, dtype=float)
    q_a = kin.inverse_kinematics(robot.params, X) if q_a is None else np.asarray(q_a, dtype=float)
    ws = make_workspace(robot) if ws is None else ws
    q = analytic_configuration(robot, X, q_a)
    e, _ = closure_gap_and_jacobian(robot, ws, q)  # also caches J for the dynamics at this q
    if np.max(np.abs(e)) > tol_m / math.sqrt(3.0):
        q, _ = _newton_passive(robot, ws, q, tol_m / math.sqrt(3.0))
    return q


def assemble(robot: VeloceRobot, ws: Workspace, q_a: np.ndarray, X_guess: np.ndarray | None = None,
             tol_m: float = 1e-12) -> tuple[np.ndarray, np.ndarray]:
    """(q_full (28,), X (4,)) for motor angles q_a [rad]: forward kinematics of kinematics.py (warm
    started from ``X_guess`` or the last assembled pose), analytic passive coordinates, Newton
    polish only if the closure gap exceeds ``tol_m`` [m] (default 1e-12 m)."""
    X0 = ws.last_X if X_guess is None else X_guess
    X = kin.forward_kinematics(robot.params, np.asarray(q_a, dtype=float), X0)
    q = configuration_from_pose(robot, X, q_a, ws, tol_m)
    ws.last_X = X
    return q, X


def platform_pose(robot: VeloceRobot, ws: Workspace, q: np.ndarray) -> np.ndarray:
    """X = [x, y, z, alpha] read from the Pinocchio frames: upper-half position [m] and the tool's
    rotation about the plate axis relative to the upper half [rad]."""
    model, data = robot.model, ws.data
    pin.forwardKinematics(model, data, np.asarray(q, dtype=float))
    Mp = pin.updateFramePlacement(model, data, robot.plate_frame_id)
    Mt = pin.updateFramePlacement(model, data, robot.tool_frame_id)
    R = Mp.rotation.T @ Mt.rotation
    return np.array([*Mp.translation, math.atan2(R[1, 0], R[0, 0])])


# --------------------------------------------------------------------------------------------
# velocity / acceleration maps
# --------------------------------------------------------------------------------------------
class _PassiveSolver:
    """Solves J_p x = b: LU when J_p is square and well conditioned, else rank-revealing lstsq."""

    def __init__(self, Jp: np.ndarray, rcond: float = 1e-10):
        self.lu = None
        if Jp.shape[0] == Jp.shape[1]:
            lu = sla.lu_factor(Jp, check_finite=False)
            d = np.abs(np.diag(lu[0]))
            if d.min() > rcond * d.max():
                self.lu = lu
        self.Jp, self.rcond = Jp, rcond

    def solve(self, b: np.ndarray) -> np.ndarray:
        if self.lu is not None:
            return sla.lu_solve(self.lu, b, check_finite=False)
        return np.linalg.lstsq(self.Jp, b, rcond=self.rcond)[0]


def _kinematic_maps(robot, ws, q):
    """(G (nv, 4), solver of J_p, J) at q (cached in ``ws`` for the last q)."""
    _, J = closure_gap_and_jacobian(robot, ws, q)
    if ws._maps_cache is not None:
        return ws._maps_cache
    Jp, Ja = J[:, robot.passive_v], J[:, robot.actuated_v]
    sol = _PassiveSolver(Jp)
    G = np.zeros((robot.nv, 4))
    G[robot.actuated_v] = np.eye(4)
    G[robot.passive_v] = -sol.solve(Ja)
    G.setflags(write=False)
    ws._maps_cache = (G, sol, J)
    return ws._maps_cache


def velocity_map(robot: VeloceRobot, ws: Workspace, q: np.ndarray) -> np.ndarray:
    """G (28, 4) with v = G v_a and J G = 0 (J: :func:`closure_jacobian`)."""
    return _kinematic_maps(robot, ws, np.asarray(q, dtype=float))[0].copy()


def closure_drift(robot: VeloceRobot, ws: Workspace, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """gamma (24,) [m/s^2] = J'(q, v) v: classical acceleration of p1 - p2 at zero joint acceleration."""
    model, data = robot.model, ws.data
    pin.forwardKinematics(model, data, q, v, ws.zeros_v)
    acc = np.array([pin.getFrameClassicalAcceleration(model, data, f, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED).linear
                    for f in robot._fid_list])
    n = len(robot.frame1_ids)
    return (acc[:n] - acc[n:]).reshape(-1)


def full_motion(robot: VeloceRobot, ws: Workspace, q: np.ndarray, v_a: np.ndarray, a_a: np.ndarray):
    """(v, a) (28,) each: v = G v_a, a = G a_a - J_p^-1 gamma (passive rows) on an assembled q."""
    q = np.asarray(q, dtype=float)
    G, sol, _ = _kinematic_maps(robot, ws, q)
    v = G @ np.asarray(v_a, dtype=float)
    a = G @ np.asarray(a_a, dtype=float)
    a[robot.passive_v] -= sol.solve(closure_drift(robot, ws, q, v))
    return v, a


def _check_state(name, x, n):
    x = np.asarray(x, dtype=float)
    if x.shape != (n,):
        raise ArgumentError(f"{name} must have shape ({n},), got {x.shape}")
    if not np.all(np.isfinite(x)):
        raise DataError(f"{name} contains NaN or inf: {x}")
    return x


# --------------------------------------------------------------------------------------------
# dynamics
# --------------------------------------------------------------------------------------------
def inverse_dynamics(robot: VeloceRobot, ws: Workspace, q: np.ndarray, v_a: np.ndarray, a_a: np.ndarray) -> np.ndarray:
    """Actuated torques tau_a (4,) [N m] for motor rates v_a [rad/s], accelerations a_a [rad/s^2] at
    the assembled configuration q (28,): tau_a = G^T rnea(q, G v_a, G a_a - J_p^-1 gamma).

    Exact projection (virtual work) of the tree dynamics onto the closed chain; the full-model
    counterpart of Gamma of eq. (7) (plus J q'' of eq. (8) when the robot has rotor armature).
    """
    q = _check_state("q", q, robot.nv)
    v_a, a_a = _check_state("v_a", v_a, 4), _check_state("a_a", a_a, 4)
    G, sol, _ = _kinematic_maps(robot, ws, q)
    v = G @ v_a
    a = G @ a_a
    a[robot.passive_v] -= sol.solve(closure_drift(robot, ws, q, v))
    tau = pin.rnea(robot.model, ws.data, q, v, a)
    return G.T @ tau


def inverse_dynamics_cartesian(robot: VeloceRobot, ws: Workspace, X, Xd, Xdd) -> np.ndarray:
    """tau_a (4,) [N m] for a Cartesian state (X, X', X'') (IK + kinematics.joint_motion + :func:`inverse_dynamics`)."""
    q_a, qd, qdd, _, _ = kin.joint_motion(robot.params, X, Xd, Xdd)
    q = configuration_from_pose(robot, X, q_a, ws)
    return inverse_dynamics(robot, ws, q, qd, qdd)


def tree_acceleration(robot: VeloceRobot, ws: Workspace, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """Tree acceleration a (nv,) of ``pin.constraintDynamics`` with the closures as constraints, the joint
    torques ``tau`` (nv,) [N m] and the workspace's proximal settings, at ANY state (q, v) (nq,), (nv,):
    no projection, no checks (the plant's integrator calls it at unprojected RK4 stages)."""
    return pin.constraintDynamics(robot.model, ws.data, q, v, tau, ws._cm_vec, ws._cd_vec, ws.settings)


def forward_dynamics(robot: VeloceRobot, ws: Workspace, q: np.ndarray, v_a: np.ndarray, tau_a: np.ndarray,
                     method: str = "constraint") -> np.ndarray:
    """Actuated accelerations a_a (4,) [rad/s^2] for torques tau_a [N m] on an assembled state (q, v_a).

    ``"constraint"`` (reference): ``pin.constraintDynamics`` of the tree with tau = S^T tau_a and the
    8 point closures (proximal, mu > 0). ``"reduced"``: M_r a_a = tau_a - h_r, M_r = G^T M G,
    h_r = G^T rnea(q, v, a_p0) with a_p0 = -J_p^-1 gamma in the passive rows (0 elsewhere).
    """
    q = _check_state("q", q, robot.nv)
    v_a, tau_a = _check_state("v_a", v_a, 4), _check_state("tau_a", tau_a, 4)
    model, data = robot.model, ws.data
    G, sol, _ = _kinematic_maps(robot, ws, q)
    v = G @ v_a
    if method == "constraint":
        tau = ws.tau
        tau[:] = 0.0
        tau[robot.actuated_v] = tau_a
        a = tree_acceleration(robot, ws, q, v, tau)
        if not np.all(np.isfinite(a)):
            raise SingularityError(f"constraintDynamics returned non-finite accelerations at q = {q.tolist()}")
        return np.array(a[robot.actuated_v])
    if method == "reduced":
        a0 = np.zeros(robot.nv)
        a0[robot.passive_v] = -sol.solve(closure_drift(robot, ws, q, v))
        h = pin.rnea(model, data, q, v, a0)
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        Mr = G.T @ M @ G
        return np.linalg.solve(Mr, tau_a - G.T @ h)
    raise ArgumentError(f"unknown forward-dynamics method {method!r}; use one of {FD_METHODS}")


def kinetic_energy_J(robot: VeloceRobot, ws: Workspace, q, v) -> float:
    """Kinetic energy [J] of the tree at (q, v) (Pinocchio), incl. armature 1/2 J v_a^2."""
    T = pin.computeKineticEnergy(robot.model, ws.data, q, v)
    return float(T + 0.5 * np.sum(robot.model.armature * v * v))


def potential_energy_J(robot: VeloceRobot, ws: Workspace, q) -> float:
    """Gravity potential energy [J] of the tree at q (Pinocchio)."""
    return float(pin.computePotentialEnergy(robot.model, ws.data, q))
