"""One source of truth for the VELOCE parameters.

Every number the toolkit uses about the robot lives in :data:`SPEC` below, with its unit and its
source: ``published`` (the paper's table or section) or ``ASSUMED`` (the paper does not publish
it; the value is a Par4/Heli4-class choice consistent with the published inertias). A user replaces any of
them with a YAML or TOML file of the same layout (``veloce-pin params --write FILE`` writes the defaults as a
starting point).

Layout of a parameter file (sections and keys of :data:`SPEC`)::

    geometry:  {base_radius_m: 0.2, ...}
    inertia:   {rear_arm_mass_kg: 0.28, ...}
    actuator:  {rotor_inertia_kgm2: 0.0041, ...}
    friction:  {coulomb_Nm: [..4..], viscous_Nms_rad: [..4..], offset_Nm: [..4..], ...}
    control:   {kp_Nm_rad: 4000, ...}
    model_terms: {arm_inertia_extra_kgm2: [..4..], ...}   # per-joint terms found by identification / diagnosis

With ``model_terms`` and the Stribeck entries at their defaults (zeros, unit gain) the models are
exactly the paper's (7), (9), (11); identification and diagnosis write their findings there.

Joints / chains are numbered 1..4 in messages (the paper's I..IV); arrays are 0-based.
"""

from __future__ import annotations

import copy
import math
import os
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np
import yaml

from veloce_pin.exceptions import ParameterError
from veloce_pin.files import read_document, write_text

PUBLISHED = "published"
ASSUMED = "ASSUMED"


@dataclass(frozen=True)
class Entry:
    """One parameter: default value, unit, source and meaning."""

    default: Any
    unit: str
    source: str  # "published: <where>" or "ASSUMED: <why>"
    doc: str
    per_joint: bool = False  # a list of 4 values, one per chain I..IV
    positive: bool = False  # must be > 0
    nonnegative: bool = False  # must be >= 0
    integer: bool = False  # must be a whole number (a count)


#: The parameter table: section -> key -> Entry. THE single source of truth.
SPEC: dict[str, dict[str, Entry]] = {
    "geometry": {
        "base_radius_m": Entry(0.20, "m", "ASSUMED: not published",
                               "radius of the circle of the actuator axes (horizontal axes, tangent to the circle)",
                               positive=True),
        "actuator_azimuth_deg": Entry([0.0, 90.0, 180.0, 270.0], "deg", "ASSUMED: not published",
                                      "azimuth of chain i's vertical plane; rear arm i swings in it", per_joint=True),
        "rear_arm_length_m": Entry(0.30, "m", "ASSUMED: not published",
                                   "actuator axis to elbow (centre of the parallelogram's upper edge)", positive=True),
        "forearm_length_m": Entry(0.70, "m", "ASSUMED: not published",
                                  "length of each parallelogram rod, sphere centre to sphere centre", positive=True),
        "forearm_spacing_m": Entry(0.06, "m", "ASSUMED: not published",
                                   "distance between the two rods of a parallelogram (along the actuator axis)",
                                   positive=True),
        "plate_radius_m": Entry(0.06, "m", "ASSUMED: not published",
                                "plate axis to the centre of chain i's lower parallelogram edge", positive=True),
        "plate_half_offset_m": Entry(0.02, "m", "ASSUMED: not published",
                                     "height of the lower plate half below the upper one at alpha = 0",
                                     nonnegative=True),
        "screw_lead_m": Entry(0.05, "m/turn", "ASSUMED: not published",
                              "lead of the screw between the plate halves: alpha = 2 pi h / lead", positive=True),
        "tool_length_m": Entry(0.05, "m", "ASSUMED: not published",
                               "tool (and payload) point below the upper plate half, on the screw axis",
                               nonnegative=True),
        "lower_half_chains": Entry([2, 4], "-", "ASSUMED: not published (Par4/Heli4-class choice)",
                                   "chains attached to the lower plate half (the others to the upper half)"),
    },
    "inertia": {
        "rear_arm_mass_kg": Entry(0.28, "kg", "ASSUMED: consistent with the published 0.0085 kg m^2",
                                  "mass of one rear arm", positive=True),
        "rear_arm_com_m": Entry(0.15, "m", "ASSUMED: not published",
                                "actuator axis to the rear arm's centre of mass (r_a of eq. (4))", nonnegative=True),
        "rear_arm_inertia_kgm2": Entry(0.0085, "kg m^2", "published: Sec. V-A",
                                       "rear-arm inertia about the actuator axis (I_a of eq. (5))", positive=True),
        "forearm_rod_mass_kg": Entry(0.05, "kg", "ASSUMED: not published",
                                     "mass of ONE parallelogram rod (two rods per chain)", positive=True),
        "plate_upper_mass_kg": Entry(0.20, "kg", "ASSUMED: not published",
                                     "upper plate half (carries the tool's revolute bearing)", positive=True),
        "plate_lower_mass_kg": Entry(0.20, "kg", "ASSUMED: not published", "lower plate half (the nut of the screw)",
                                     positive=True),
        "tool_mass_kg": Entry(0.05, "kg", "ASSUMED: not published",
                              "tool shaft (turns by alpha, moves with the upper half)", nonnegative=True),
        "tool_inertia_kgm2": Entry(1.0e-4, "kg m^2", "ASSUMED: not published", "tool inertia about the screw axis",
                                   positive=True),
        "payload_kg": Entry(0.0, "kg", "published: scenario 2 uses 0.2 kg (Sec. V-D); 0 by default",
                            "payload on the tool point (a point mass on the axis)", nonnegative=True),
        "gravity_m_s2": Entry(9.81, "m/s^2", "published: Sec. II-C", "gravity acceleration g (along -z of the base)",
                              positive=True),
    },
    "actuator": {
        "rotor_inertia_kgm2": Entry(0.0041, "kg m^2", "published: Sec. V-A",
                                    "rotor inertia of one ETEL TMB0140-100-3RBS", positive=True),
        "total_inertia_as_published_kgm2": Entry(0.0126, "kg m^2", "published: Sec. V-A (rotor + rear arm)",
                                                 "J of eq. (8) as the paper uses it (counts the rear arm twice)",
                                                 positive=True),
        "damping_Nms_rad": Entry(0.0024, "N m s/rad", "published: Sec. V-A", "rotor damping B of eq. (8)",
                                 nonnegative=True),
        "peak_torque_Nm": Entry(127.0, "N m", "published: Sec. V", "peak motor torque (saturation)", positive=True),
        "max_speed_rpm": Entry(550.0, "rpm", "published: Sec. V", "maximum motor speed", positive=True),
        "encoder_pulses_per_rev": Entry(5000, "pulses/rev", "published: Sec. V",
                                        "optical encoder resolution (x4 quadrature is ASSUMED in the plant)",
                                        positive=True, integer=True),
    },
    "friction": {
        "coulomb_Nm": Entry([0.3019, 0.8879, 0.0584, 0.7104], "N m", "published: Table I", "f_c of eq. (10) per joint",
                            per_joint=True, nonnegative=True),
        "viscous_Nms_rad": Entry([0.1198, 0.2252, 0.2354, 0.3269], "N m s/rad",
                                 "published: Table I, except joint III: ASSUMED +0.2354 (Table I's -0.2354 is "
                                 "non-physical)", "f_v of eq. (10) per joint", per_joint=True, nonnegative=True),
        "offset_Nm": Entry([0.1811, -0.5834, 0.3194, -0.5891], "N m", "published: Table I",
                           "zero drift d of eq. (10) per joint", per_joint=True),
        "coulomb_smoothing_rad_s": Entry(0.0, "rad/s", "ASSUMED: exact sign by default",
                                         "0: sign(qdot) exactly (sign(0) = 0); > 0: tanh(qdot / width) in feedforward "
                                         "and C", nonnegative=True),
        "stribeck_extra_Nm": Entry([0.0, 0.0, 0.0, 0.0], "N m", "ASSUMED: 0 (not in eq. (10)); set by diagnosis",
                                   "f_s - f_c: static friction above Coulomb, "
                                   "(f_s - f_c) exp(-(qdot/v_s)^2) sign(qdot)",
                                   per_joint=True),
        "stribeck_velocity_rad_s": Entry([0.1, 0.1, 0.1, 0.1], "rad/s", "ASSUMED: not published",
                                         "Stribeck velocity v_s", per_joint=True, positive=True),
    },
    "model_terms": {
        "arm_inertia_extra_kgm2": Entry([0.0, 0.0, 0.0, 0.0], "kg m^2", "ASSUMED: 0; set by identification / diagnosis",
                                        "per-joint addition to I_a of eq. (5) (inseparable from the rotor inertia J)",
                                        per_joint=True),
        "arm_first_moment_extra_kgm": Entry([0.0, 0.0, 0.0, 0.0], "kg m",
                                            "ASSUMED: 0; set by identification / diagnosis",
                                            "per-joint addition to m_a r_a of eq. (4)", per_joint=True),
        "torque_gain": Entry([1.0, 1.0, 1.0, 1.0], "-", "ASSUMED: 1 (ideal drive); set by diagnosis",
                             "drive torque gain k: applied = k x commanded; the feedforward commands Gamma / k",
                             per_joint=True, positive=True),
        "ripple_amplitude_Nm": Entry([0.0, 0.0, 0.0, 0.0], "N m", "ASSUMED: 0; set by diagnosis",
                                     "position ripple (cogging) A sin(2 pi q / P) added to Gamma^2", per_joint=True),
        "ripple_period_rad": Entry([0.12566370614359174] * 4, "rad", "ASSUMED: 2 pi / 50", "ripple period P",
                                   per_joint=True, positive=True),
    },
    "control": {
        "kp_Nm_rad": Entry(4000.0, "N m/rad", "published: Sec. V", "proportional gain K_p of eqs. (12)-(14)",
                           positive=True),
        "kv_Nms_rad": Entry(6.0, "N m s/rad", "published: Sec. V", "derivative gain K_v of eqs. (12)-(14)",
                            positive=True),
        "period_s": Entry(0.001, "s", "ASSUMED: not published", "control (sampling) period", positive=True),
    },
}

#: Table I of the paper exactly as published (joint III viscous is negative: non-physical).
TABLE_I = {
    "coulomb_Nm": (0.3019, 0.8879, 0.0584, 0.7104),
    "viscous_Nms_rad": (0.1198, 0.2252, -0.2354, 0.3269),
    "offset_Nm": (0.1811, -0.5834, 0.3194, -0.5891),
}

N_CHAINS = 4


class _Section:
    """Read-only attribute view of one section (values as floats or float arrays)."""

    def __init__(self, name: str, values: Mapping[str, Any]):
        object.__setattr__(self, "_name", name)
        object.__setattr__(self, "_values", dict(values))

    def __getattr__(self, key: str):
        try:
            v = self._values[key]
        except KeyError:
            raise AttributeError(f"parameter section '{self._name}' has no key '{key}'") from None
        if isinstance(v, list):
            return np.array(v, dtype=float)
        return v

    def __setattr__(self, key, value):
        raise AttributeError("VeloceParams is immutable; use with_overrides()")

    def __repr__(self):
        return f"{self._name}({self._values})"


class VeloceParams:
    """Immutable, validated VELOCE parameters (the model), built from :data:`SPEC`.

    Access as ``p.geometry.base_radius_m``, ``p.friction.coulomb_Nm`` (numpy array of 4), ...
    Derived quantities used by several models are properties (see below).
    """

    def __init__(self, values: Mapping[str, Mapping[str, Any]] | None = None, *, origin: str = "defaults"):
        raw = defaults_dict() if values is None else copy.deepcopy(dict(values))
        _validate(raw, origin)
        self._raw = raw
        self.origin = origin
        for sec in SPEC:
            object.__setattr__(self, sec, _Section(sec, raw[sec]))
        _check_home_pose(self, origin)

    def cached(self, name: str, build):
        """Memoise a quantity derived from these (immutable) parameters, e.g. kinematic frames."""
        cache = self.__dict__.setdefault("_derived_cache", {})
        if name not in cache:
            cache[name] = build()
        return cache[name]

    # ---- serialisation -------------------------------------------------------------------
    def to_dict(self) -> dict[str, dict[str, Any]]:
        return copy.deepcopy(self._raw)

    def with_overrides(self, overrides: Mapping[str, Mapping[str, Any]], origin: str = "overrides") -> "VeloceParams":
        """A new parameter set: this one with ``overrides`` (partial, same layout) applied."""
        raw = self.to_dict()
        for sec, entries in (overrides or {}).items():
            if sec not in SPEC:
                raise ParameterError(f"{origin}: unknown section '{sec}' (known: {', '.join(SPEC)})")
            if not isinstance(entries, Mapping):
                raise ParameterError(f"{origin}: section '{sec}' must be a mapping of key: value")
            for key, val in entries.items():
                if key not in SPEC[sec]:
                    raise ParameterError(f"{origin}: unknown key '{sec}.{key}' (known: {', '.join(SPEC[sec])})")
                raw[sec][key] = val
        return VeloceParams(raw, origin=f"{self.origin} + {origin}")

    def save(self, path: str | os.PathLike) -> None:
        """Write in the format of the file's suffix, the one :func:`load_params` reads back: YAML (default) or TOML
        (``.toml``) with a comment per entry (unit and source), JSON (``.json``, no comments); atomic."""
        import json

        suffix = os.path.splitext(os.fspath(path))[1].lower()
        if suffix == ".json":
            write_text(path, json.dumps(self._raw, indent=2) + "\n")
            return
        toml = suffix == ".toml"
        lines = ["# VELOCE parameter file for veloce_pin. Units in the key names; source after '#'.",
                 "# ASSUMED = not published in Saied et al. (IROS 2018); replace with your robot's values."]
        for sec, entries in SPEC.items():
            lines.append(f"[{sec}]" if toml else f"{sec}:")
            for key, e in entries.items():
                val = self._raw[sec][key]  # numbers and lists of numbers: JSON's notation is TOML's
                flow = (json.dumps(val) if toml else
                        yaml.safe_dump(val, default_flow_style=True).strip().removesuffix('...').strip())
                lines.append(f"{'' if toml else '  '}{key}{' =' if toml else ':'} {flow}  # [{e.unit}] {e.source}")
        write_text(path, "\n".join(lines) + "\n")

    def __eq__(self, other):
        return isinstance(other, VeloceParams) and self._raw == other._raw

    def __repr__(self):
        return f"VeloceParams(origin={self.origin!r})"

    # ---- derived quantities (used by kinematics, models and the URDF) --------------------
    @property
    def screw_k_m_rad(self) -> float:
        """k = lead / (2 pi) [m/rad]: lower-half rise per radian of tool rotation (h = k alpha)."""
        return self.geometry.screw_lead_m / (2.0 * math.pi)

    @property
    def lower_half_mask(self) -> np.ndarray:
        """Boolean (4,): True for chains on the lower plate half."""
        m = np.zeros(N_CHAINS, dtype=bool)
        for c in self._raw["geometry"]["lower_half_chains"]:
            m[int(c) - 1] = True
        return m

    @property
    def arm_inertia_kgm2(self) -> np.ndarray:
        """I_a of eq. (5) per joint (4,), consistent: rear arm about its axis + half of each rod at
        the elbow [kg m^2], plus ``model_terms.arm_inertia_extra_kgm2``.

        With point-mass rods, half of each rod's mass sits at its upper sphere, at the distance
        L_a from the actuator axis: I_a = I_ra + m_rod * L_a^2 (2 rods x m_rod/2).
        """
        g, i = self.geometry, self.inertia
        return (i.rear_arm_inertia_kgm2 + i.forearm_rod_mass_kg * g.rear_arm_length_m ** 2
                + self.model_terms.arm_inertia_extra_kgm2)

    @property
    def arm_first_moment_kgm(self) -> np.ndarray:
        """m_a r_a of eq. (4) per joint (4,), consistent: m_ra r_ra + (m_forearm / 2) L_a [kg m],
        plus ``model_terms.arm_first_moment_extra_kgm``."""
        g, i = self.geometry, self.inertia
        return (i.rear_arm_mass_kg * i.rear_arm_com_m + i.forearm_rod_mass_kg * g.rear_arm_length_m
                + self.model_terms.arm_first_moment_extra_kgm)

    @property
    def has_model_terms(self) -> bool:
        """True if any model-side term beyond the paper's (7)-(11) is non-default (no rigid-body twin in the URDF)."""
        d = defaults_dict()
        return self._raw["model_terms"] != d["model_terms"] or any(
            self._raw["friction"][k] != d["friction"][k] for k in ("stribeck_extra_Nm",))

    @property
    def arm_first_moment_as_written_kgm(self) -> float:
        """m_a r_a as eq. (4) literally reads: (m_ra + m_forearm/2) * r_ra [kg m] (a trap; audit only)."""
        i = self.inertia
        return (i.rear_arm_mass_kg + i.forearm_rod_mass_kg) * i.rear_arm_com_m

    @property
    def plate_masses_kg(self) -> tuple[float, float]:
        """(m_up, m_low) [kg]: total translating masses of the upper and lower plate groups.

        Upper: upper half + tool + payload + half of each rod of the upper-half chains.
        Lower: lower half + half of each rod of the lower-half chains. (assumption 2, eq. (2)-(3))
        """
        i = self.inertia
        n_low = int(self.lower_half_mask.sum())
        m_up = i.plate_upper_mass_kg + i.tool_mass_kg + i.payload_kg + (N_CHAINS - n_low) * i.forearm_rod_mass_kg
        m_low = i.plate_lower_mass_kg + n_low * i.forearm_rod_mass_kg
        return m_up, m_low

    @property
    def plate_mass_matrix(self) -> np.ndarray:
        """M_tp of eqs. (2)-(3), 4x4 in X = [x, y, z, alpha] (units kg, kg m, kg m^2).

        Kinetic energy of the two-part plate: T = 1/2 (m_up + m_low) |p'|^2 + m_low k z' alpha'
        + 1/2 (I_tool + m_low k^2) alpha'^2, since the lower half rises by h = k alpha and the
        tool turns by alpha. M_tp is therefore NOT diagonal: the (z, alpha) entry is m_low k.
        With it, eq. (2) Gamma_Gtp = J_m^-T M_tp [0, 0, g, 0] is the exact gravity term.
        """
        m_up, m_low = self.plate_masses_kg
        k = self.screw_k_m_rad
        m = m_up + m_low
        M = np.diag([m, m, m, self.inertia.tool_inertia_kgm2 + m_low * k * k])
        M[2, 3] = M[3, 2] = m_low * k
        return M


def defaults_dict() -> dict[str, dict[str, Any]]:
    return {sec: {k: copy.deepcopy(e.default) for k, e in entries.items()} for sec, entries in SPEC.items()}


def default_params() -> VeloceParams:
    """The toolkit's default VELOCE parameters (published where available, ASSUMED elsewhere)."""
    return VeloceParams()


def load_params(path: str | os.PathLike) -> VeloceParams:
    """Load a COMPLETE parameter file (YAML ``.yaml/.yml`` or TOML ``.toml``).

    Raises :class:`ParameterError` naming the file and key on unknown or missing keys, wrong
    shapes or non-physical values.
    """
    path = os.fspath(path)
    raw = read_document(path, "parameter file", ParameterError)
    if not isinstance(raw, dict):
        raise ParameterError(f"{path}: top level must be a mapping of sections ({', '.join(SPEC)})")
    return VeloceParams(raw, origin=path)


def resolve_params(spec: str | os.PathLike | VeloceParams | None) -> VeloceParams:
    """``None`` or ``"default"`` -> defaults; a path -> :func:`load_params`; params pass through."""
    if spec is None or (isinstance(spec, str) and spec in ("default", "defaults", "consistent", "as-published")):
        return default_params()
    if isinstance(spec, VeloceParams):
        return spec
    return load_params(spec)


def describe() -> list[dict[str, Any]]:
    """Rows (section, key, value, unit, source, doc) for reports and the README."""
    return [dict(key=f"{s}.{k}", value=e.default, unit=e.unit, source=e.source, doc=e.doc)
            for s, entries in SPEC.items() for k, e in entries.items()]


#: Largest magnitude of any parameter value in its SI unit [-]. ASSUMED bound: no entry of :data:`SPEC` (lengths in
#: m, masses in kg, inertias in kg m^2, gains, torques, encoder counts) of a robot comes near it; a larger value is a
#: unit or typing error, and its products overflow the dynamics (1e300 kg gave inf and NaN torques).
MAX_PARAMETER_MAGNITUDE = 1e9
#: Smallest angle [deg] between two actuators' azimuths. ASSUMED bound: two chains closer than that nearly
#: coincide, the kinematics is singular (all four at 0 deg made the forward kinematics' Jacobian singular).
MIN_AZIMUTH_GAP_DEG = 1.0
#: Largest condition number [-] of J_m at the home pose (:func:`veloce_pin.robot.kinematics.condition_number`,
#: alpha as the screw height). ASSUMED bound: 100, tens of times the published geometry's (README), while azimuths
#: written in radians put the chains 1.6 deg apart, thousands: a mechanism that ill-conditioned at the middle of its
#: workspace is a unit or typing error in the geometry.
MAX_HOME_CONDITION_NUMBER = 100.0


def _check_home_pose(p: "VeloceParams", origin: str) -> None:
    """The home pose (:func:`veloce_pin.robot.kinematics.home_pose`) must be reachable by every chain and J_m
    well-conditioned there (:data:`MAX_HOME_CONDITION_NUMBER`); else one :class:`ParameterError` naming ``origin``
    and the geometry (a length in mm written as m, azimuths in radians)."""
    from veloce_pin.exceptions import UnreachablePoseError
    from veloce_pin.robot import kinematics as K

    home = K.home_pose(p)
    try:
        cond = float(K.condition_number(p, home))
    except UnreachablePoseError as exc:
        raise ParameterError(f"{origin}: 'geometry' cannot reach its own home pose: {exc} (a length in another "
                             "unit?)") from None
    if not cond <= MAX_HOME_CONDITION_NUMBER:
        raise ParameterError(f"{origin}: 'geometry' is near-singular at its home pose (condition number of J_m "
                             f"{cond:.3g} > {MAX_HOME_CONDITION_NUMBER:g}: azimuths in radians, or a length in "
                             "another unit?)")


def _validate(raw: Mapping[str, Any], origin: str) -> None:
    for sec in raw:
        if sec not in SPEC:
            raise ParameterError(f"{origin}: unknown section '{sec}' (known: {', '.join(SPEC)})")
    for sec, entries in SPEC.items():
        if sec not in raw:
            raise ParameterError(f"{origin}: missing section '{sec}'")
        if not isinstance(raw[sec], Mapping):
            raise ParameterError(f"{origin}: section '{sec}' must be a mapping of key: value, got {raw[sec]!r}")
        for key in raw[sec]:
            if key not in entries:
                raise ParameterError(f"{origin}: unknown key '{sec}.{key}' (known: {', '.join(entries)})")
        for key, e in entries.items():
            name = f"{sec}.{key}"
            if key not in raw[sec]:
                raise ParameterError(f"{origin}: missing key '{name}' [{e.unit}]")
            val = raw[sec][key]
            if key == "lower_half_chains":
                if (not isinstance(val, (list, tuple)) or len(val) != 2
                        or not all(isinstance(c, int) and not isinstance(c, bool) for c in val)
                        or sorted(val) not in ([1, 3], [2, 4])):
                    raise ParameterError(f"{origin}: '{name}' must be [2, 4] or [1, 3] (opposite chains share a "
                                         f"plate half), got {val!r}")
                continue
            vals = val if e.per_joint else [val]
            if e.per_joint and (not isinstance(val, (list, tuple)) or len(val) != N_CHAINS):
                raise ParameterError(f"{origin}: '{name}' must be a list of {N_CHAINS} numbers (joints I..IV), "
                                     f"got {val!r}")
            for j, v in enumerate(vals):
                where = f"'{name}'" + (f" joint {j + 1}" if e.per_joint else "")
                if isinstance(v, bool) or not isinstance(v, (int, float)):
                    raise ParameterError(f"{origin}: {where} must be a number [{e.unit}], got {v!r}")
                if not math.isfinite(v):
                    raise ParameterError(f"{origin}: {where} is not finite ({v})")
                if e.integer and v != int(v):
                    raise ParameterError(f"{origin}: {where} must be an integer [{e.unit}], got {v}")
                if e.positive and v <= 0:
                    raise ParameterError(f"{origin}: {where} must be > 0 [{e.unit}], got {v} (non-physical)")
                if e.nonnegative and v < 0:
                    raise ParameterError(f"{origin}: {where} must be >= 0 [{e.unit}], got {v} (non-physical)")
                if abs(v) > MAX_PARAMETER_MAGNITUDE:
                    raise ParameterError(f"{origin}: {where} = {v:g} [{e.unit}] is beyond the credible magnitude "
                                         f"{MAX_PARAMETER_MAGNITUDE:g} (a unit or typing error)")
    az = np.asarray(raw["geometry"]["actuator_azimuth_deg"], dtype=float)
    gap = np.abs((az[:, None] - az[None, :] + 180.0) % 360.0 - 180.0) + 360.0 * np.eye(N_CHAINS)
    if gap.min() < MIN_AZIMUTH_GAP_DEG:
        a, b = np.unravel_index(int(np.argmin(gap)), gap.shape)
        raise ParameterError(f"{origin}: 'geometry.actuator_azimuth_deg' joints {a + 1} and {b + 1} are "
                             f"{gap[a, b]:.3g} deg apart (< {MIN_AZIMUTH_GAP_DEG:g} deg): coinciding chains make the "
                             "mechanism singular")
    i = raw["inertia"]
    # A rigid rear arm: inertia about the axis >= m r_com^2 (the inertia about its centre of mass is >= 0).
    i_com = i["rear_arm_inertia_kgm2"] - i["rear_arm_mass_kg"] * i["rear_arm_com_m"] ** 2
    if i_com <= 0:
        raise ParameterError(
            f"{origin}: 'inertia.rear_arm_inertia_kgm2' = {i['rear_arm_inertia_kgm2']} < "
            f"rear_arm_mass_kg * rear_arm_com_m^2 = {i['rear_arm_mass_kg'] * i['rear_arm_com_m'] ** 2:.6g}: "
            "the inertia about the centre of mass would not be positive definite")
    g = raw["geometry"]
    if g["forearm_length_m"] <= g["rear_arm_length_m"] * 0.5:
        raise ParameterError(f"{origin}: 'geometry.forearm_length_m' too short for the rear arm "
                             "(non-physical geometry)")

