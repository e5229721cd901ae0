"""Augmented parameters: a diagnosis result written as a parameter file every command loads.

:func:`augmented_params` turns a :class:`~veloce_pin.diagnosis.engine.DiagnosisResult` on the VELOCE
nominal model (:class:`~veloce_pin.diagnosis.veloce.nominal.VeloceModel`) into a
:class:`~veloce_pin.params.VeloceParams`: friction (f_c, f_v, d of eq. (10)), Stribeck, ``model_terms``
(torque gain, arm first-moment and inertia extras, ripple) and ``inertia.payload_kg`` (``--model FILE``).
Effects fitted on the COMMANDED torque are scaled to the Gamma side of eq. (11) by the final drive gain.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from veloce_pin.diagnosis.engine import DiagnosisResult
from veloce_pin.diagnosis.veloce.nominal import VeloceModel
from veloce_pin.params import VeloceParams

__all__ = ["Augmentation", "augmented_params"]


@dataclass
class Augmentation:
    """Augmented parameters and the notes on what could not be represented exactly."""

    params: VeloceParams
    changes: list[dict] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


def augmented_params(res: DiagnosisResult, model: VeloceModel) -> Augmentation:
    """The nominal parameters (without a scenario payload) plus the selected effects (module doc).

    Command-side parameters (fitted on tau_cmd) are converted to the Gamma side with the final drive
    gain k_new = k / (1 + g) (1 when ``torque_gain`` is not selected). Non-physical values are kept
    (they are flagged in the diagnosis) except where the parameter file forbids them
    (``viscous_Nms_rad``, ``coulomb_Nm`` >= 0, ``payload_kg`` >= 0: clipped, with a note; a drive gain from
    1 + g <= 0: not written, with a note).
    """
    base = model.base_params
    d = base.to_dict()
    f, mt = d["friction"], d["model_terms"]
    notes: list[str] = []
    changes: list[dict] = []
    sel = res.selection
    k_nom = np.array(mt["torque_gain"], dtype=float)
    k_new = k_nom.copy()
    unwritten_gain = set()  # joints whose 1 + g <= 0: no drive gain
    for cand, th in zip(sel.selected, sel.theta):
        if cand.effect.name == "torque_gain":
            j = cand.joints[0]
            if 1.0 + th[0] > 0:
                k_new[j] = k_nom[j] / (1.0 + th[0])
            else:
                unwritten_gain.add(j)
                notes.append(f"torque_gain on joint {j + 1}: 1 + g = {1.0 + th[0]:.4g} <= 0 (a drive delivering "
                             f"torque against its command) cannot be a drive gain; not written")
    for cand, th in zip(sel.selected, sel.theta):
        e, name = cand.effect, cand.effect.name
        if name == "payload_mass":
            m = float(th[0])
            new = d["inertia"]["payload_kg"] + m
            if new < 0:
                notes.append(f"payload_mass {m:.4g} kg would make inertia.payload_kg negative; clipped to 0")
                new = 0.0
            d["inertia"]["payload_kg"] = new
            changes.append({"effect": name, "key": "inertia.payload_kg", "delta": m, "value": new})
            continue
        if name == "gravity_moment" and len(cand.joints) > 1:
            for j in cand.joints:
                delta = (k_new[j] / k_nom[j]) * th[0]
                mt["arm_first_moment_extra_kgm"][j] = mt["arm_first_moment_extra_kgm"][j] + delta
                changes.append({"effect": name, "joint": j + 1, "key": "model_terms.arm_first_moment_extra_kgm",
                                "delta": float(delta), "value": float(mt["arm_first_moment_extra_kgm"][j])})
            continue
        if name == "forearm_inertia":
            notes.append(f"forearm_inertia c = {th[0]:.4g} (0: point-mass rods of assumption 2, 1: uniform rods): "
                         "the rods' inertia is a property of the closed-chain model (plant file 'forearm', "
                         "closed_chain.load_robot forearm=...), model (7) and the parameter file have no term for it; "
                         "not written")
            continue
        j = cand.joints[0]
        s = k_new[j]
        key, delta = None, None
        if name == "coulomb_friction":
            key, delta = "coulomb_Nm", s * th[0]
            f[key][j] = f[key][j] + delta
        elif name == "viscous_friction":
            key, delta = "viscous_Nms_rad", s * th[0]
            f[key][j] = f[key][j] + delta
            notes.append(f"joint {j + 1}: viscous_friction {delta:.4g} N m s/rad is viscous friction or rotor "
                         "damping B (same column q'); written to friction.viscous_Nms_rad")
        elif name == "torque_offset":
            key, delta = "offset_Nm", s * th[0]
            f[key][j] = f[key][j] + delta
        elif name == "stribeck_friction":
            key, delta = "stribeck_extra_Nm", s * th[0]
            vs = float(e.hyper["vs_rad_s"])
            if f[key][j] != 0 and abs(f["stribeck_velocity_rad_s"][j] - vs) > 1e-12:
                notes.append(f"joint {j + 1}: the nominal Stribeck velocity {f['stribeck_velocity_rad_s'][j]} rad/s "
                             f"is replaced by {vs} rad/s")
            f[key][j] = f[key][j] + delta
            f["stribeck_velocity_rad_s"][j] = vs
        elif name == "actuator_inertia":
            key, delta = "arm_inertia_extra_kgm2", s * th[0]
            mt[key][j] = mt[key][j] + delta
        elif name == "gravity_moment":
            key, delta = "arm_first_moment_extra_kgm", (k_new[j] / k_nom[j]) * th[0]
            mt[key][j] = mt[key][j] + delta
        elif name == "torque_gain":
            if j in unwritten_gain:
                continue
            key, delta = "torque_gain", k_new[j] - k_nom[j]
            mt[key][j] = float(k_new[j])
        elif name == "position_ripple":
            P = float(e.hyper["period_rad"])
            a, b = s * th[0], s * th[1]
            if mt["ripple_amplitude_Nm"][j] != 0 and abs(mt["ripple_period_rad"][j] - P) > 1e-12:
                notes.append(f"joint {j + 1}: the nominal ripple (period {mt['ripple_period_rad'][j]:.4g} rad) "
                             "is replaced")
                mt["ripple_amplitude_Nm"][j] = 0.0
            key, delta = "ripple_amplitude_Nm", a
            mt[key][j] = mt[key][j] + a
            mt["ripple_period_rad"][j] = P
            se_b = sel.stderr[sel.selected.index(cand)][1] * s
            if abs(b) > 3 * se_b:
                notes.append(f"joint {j + 1}: ripple cos part b = {b:.3g} N m (+- {se_b:.2g}) dropped: the parameter "
                             "file's ripple A sin(2 pi q / P) has no phase")
        else:
            notes.append(f"effect {name} on joint {j + 1} has no place in the parameter file; not written")
            continue
        sec = "model_terms" if key in mt else "friction"
        changes.append({"effect": name, "joint": j + 1, "key": f"{sec}.{key}", "delta": float(delta),
                        "value": float((mt if sec == "model_terms" else f)[key][j])})
    for key in ("coulomb_Nm", "viscous_Nms_rad"):
        for j, v in enumerate(f[key]):
            if v < 0:
                notes.append(f"joint {j + 1}: friction.{key} = {v:.4g} < 0 is non-physical; written as 0")
                f[key][j] = 0.0
    for key in ("coulomb_Nm", "viscous_Nms_rad", "offset_Nm", "stribeck_extra_Nm", "stribeck_velocity_rad_s"):
        f[key] = [float(x) for x in f[key]]
    for key in mt:
        mt[key] = [float(x) for x in mt[key]]
    p = VeloceParams(d, origin=f"{base.origin} + diagnosis ({len(sel.selected)} effects)")
    return Augmentation(p, changes, notes)

