"""Text summary, augmented-model YAML and figures of a diagnosis.

The figures are built as :class:`matplotlib.figure.Figure` (no pyplot, no backend selection) by
:func:`before_after_figure` and :func:`locate_figure`; every file is written by :mod:`veloce_pin.files`.

Figures:
* ``diagnosis_before_after.png``: per-joint held-out residual RMS [N m] before/after (bars), and
  the held-out residual over time [s] per joint before/after;
* ``diagnosis_locate.png``: the nominal residual [N m] against joint velocity [rad/s], position
  [rad] and time [s] per joint (where the discrepancy lives: a step at dq = 0 is Coulomb friction,
  a slope in dq viscous friction, a pattern in q gravity/inertial parameters or ripple).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from veloce_pin import files
from veloce_pin.diagnosis.apply import FittedMotion, motion_domain, motion_samples
from veloce_pin.diagnosis.engine import DiagnosisResult
from veloce_pin.diagnosis.physical import NO_WEIGHT
from veloce_pin.exceptions import ModelError

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def text_summary(res: DiagnosisResult) -> str:
    """Human-readable report: method, effects added (with parameters +- standard errors), flags,
    per-joint held-out RMS before/after."""
    j = res.to_json()
    L = [f"Model-discrepancy diagnosis: {res.model_name}", ""]
    L.append(f"Signals: {j['method']['signals']}.")
    if res.window_choice is not None:
        L.append(f"Filter window: {res.window_choice.line()}.")
    L.append(f"Held-out: {j['method']['heldout']}.")
    L.append(f"Selection: {j['method']['selection']}.")
    L.append(f"Standard errors: {j['method']['stderr']}.")
    L.append("")
    if not j["effects"]:
        L.append("No effect named.")
    for k, e in enumerate(j["effects"], 1):
        hyper = ", ".join(f"{a}={b:g}" for a, b in e["hyper"].items())
        L.append(f"{k:2d}. {e['name']}{' (' + hyper + ')' if hyper else ''} on joint(s) "
                 f"{', '.join(map(str, e['joints']))}: {e['meaning']}")
        after = (f" (selected on the residual of physically consistent refit {e['selection_round']})"
                 if e.get("selection_round") else "")
        L.append(f"    held-out improvement {100 * e['heldout_rel_improvement']:.1f} % on the acted joint(s), "
                 f"F-test p = {e['f_test_pvalue']:.2g}{after}")
        if len(e["parameters"]) <= 4:
            for p, v in e["parameters"].items():
                L.append(f"    {p} = {v:.5g} +- {e['stderr'][p]:.2g} {e['units'][p]}")
            co = e.get("correction")
            if co and "least_squares" in co:
                L.append("    bias-corrected by simulation: least squares " +
                         ", ".join(f"{p} = {v:.5g}" for p, v in co["least_squares"].items()) + f" ({co['method']})")
        else:
            L.append(f"    {len(e['parameters'])} parameters (see the JSON / YAML output)")
        for f in e["flags"]:
            L.append(f"    FLAG: {f}")
    L.append("")
    L.append("Per-joint held-out residual RMS [N m], on the smoothed torque (selection criterion) and on the RAW "
             "measured torque (model = nominal + effects on the filtered motion):")
    L.append("  joint  smoothed: before    after   raw: before    after")
    rb = [np.nan if x is None else x for x in j["residual_rms_raw_before_Nm"]]
    ra = [np.nan if x is None else x for x in j["residual_rms_raw_after_Nm"]]
    for i, b, a, b2, a2 in zip(j["scored_joints"], j["residual_rms_before_Nm"], j["residual_rms_after_Nm"], rb, ra):
        L.append(f"  {i:5d} {b:16.3f} {a:8.3f} {b2:13.3f} {a2:8.3f}")
    L.append(f"  {'sum':>5s} {sum(j['residual_rms_before_Nm']):16.3f} {sum(j['residual_rms_after_Nm']):8.3f} "
             f"{sum(rb):13.3f} {sum(ra):8.3f}")
    bl = j.get("baseline_plain_friction")
    if bl:
        L.append(f"  baseline, {bl['what']} on the same fit part: {bl['residual_rms_sum_Nm']:.3f} smoothed, "
                 f"{bl['residual_rms_raw_sum_Nm']:.3f} raw")
    L.append("")
    L.append("Effects per joint: " + "; ".join(f"{k}: {', '.join(v) or '-'}" for k, v in j["effects_by_joint"].items()))
    if j["first_rejected"]:
        rej = j["first_rejected"]
        L.append(f"Stopped: next candidate {rej['candidate']} rejected ({rej['reason']}).")
    if j.get("selection_frequency") is not None:
        b = j["bootstrap"]
        L.append(f"Stable naming: {b['meaning']}. Selection frequency (named: >= {100 * b['threshold']:.0f} %):")
        for r in j["selection_frequency"]:
            how = f"{100 * r['frequency']:.0f} %" if r["frequency"] is not None else f"decided on {r['decided_on']}"
            L.append(f"    {r['effect']} on joint(s) {', '.join(map(str, r['joints']))}: {how}"
                     + (" NAMED" if r["named"] else ""))
    if "active_constraint_lines" in j and "physical_refit" in j:
        pr = j["physical_refit"]
        why = (pr["validation"] if pr["validation"] == NO_WEIGHT else f"lambda = {pr['lambda']:g}, the largest within "
               f"one standard error of the best score on {pr['validation']}")
        L.append(f"Physically consistent refit ({why}): {len(j['active_constraints'])} active constraint(s)")
        L.extend(f"    {x}" for x in j["active_constraint_lines"])
        L.extend(f"    not named (constrained to zero): {x}" for x in j.get("constrained_to_zero") or [])
        L.extend(f"    note: {x}" for x in pr.get("notes") or [])
    for w in j.get("warnings") or []:
        L.append(w)
    if j["model_file_withheld"]:
        L.append(j["model_file_withheld"] + ".")
    L.append(f"Verdict: {j['verdict']}")
    return "\n".join(L)


#: ``format`` key of the written model file (:func:`augmented_model`, :func:`load_augmented_model`).
MODEL_FILE_FORMAT = "veloce_pin augmented model 1"
#: The keys a model file may hold (:func:`augmented_model` writes them; :func:`load_augmented_model` refuses any
#: other, a typing error that would be ignored): at the top, in ``nominal`` (a URDF's ``kind, urdf, sha256, lock``,
#: another model's ``kind, name``), in ``signals``, in an effect entry (a per-joint one; a block effect adds its
#: ``joints`` and base parameters), in a parameter entry and in a base-parameter entry.
MODEL_FILE_KEYS = ("format", "nominal_model", "nominal", "signals", "joint_names", "scored_joints", "joints",
                   "block_effects", "fitted_domain", "fitted_motion", "physical")
NOMINAL_KEYS = ("kind", "urdf", "sha256", "lock", "name")
SIGNALS_KEYS = ("preset", "window_s", "degree", "rest_speed_rad_s")
EFFECT_KEYS = ("effect", "meaning", "hyper", "parameters", "flags", "eps_rad_s")
BLOCK_EFFECT_KEYS = EFFECT_KEYS + ("joints", "base_parameters", "standard_parameters")
PARAMETER_KEYS = ("value", "stderr", "unit")
BASE_PARAMETER_KEYS = ("name", "expression", "urdf", "delta", "stderr", "identified", "unit")
FITTED_DOMAIN_KEYS = ("q_min_rad", "q_max_rad", "dq_abs_max_rad_s")
FITTED_MOTION_KEYS = ("joints", "scale", "points_q_rad_dq_rad_s")
#: Relative tolerance [-] of the written rigid-body values against each other (``urdf``, ``identified`` and
#: ``standard_parameters`` against the URDF and ``delta``), relative to the sum of the magnitudes of the terms of the
#: base parameter's combination. ASSUMED: the values are written with 17 significant digits, so a written file
#: agrees to about 1e-15; 1e-6 is far above that rounding and far below any edit that changes a torque visibly.
RIGID_BODY_REL_TOL = 1e-6
#: Smallest eigenvalue of a link's pseudo-inertia, relative to its largest [-], of a realisable link in a model file.
#: ASSUMED: -1e-9; the physically consistent refit ends links ON the boundary of realisability (eigenvalues about
#: 1e-14 of the largest), where rounding may give a tiny negative value; a non-realisable edit is far below.
PSEUDO_INERTIA_REL_TOL = 1e-9
#: Generic joint states [-] on which a block effect's acted joints are found (:func:`_acted_joints`). ASSUMED: 8
#: random states (seed 0), as the base parameters' rank is found on random states: a joint a block effect acts on
#: has a non-zero row at generic states; a row below :data:`ACTED_ROW_REL_TOL` of the largest is rounding.
ACTED_JOINT_STATES = 8
ACTED_ROW_REL_TOL = 1e-9


def urdf_nominal_spec(urdf, lock=()) -> dict:
    """The ``nominal`` entry of a URDF robot's model file: absolute path, SHA-256 of the file, locked joints."""
    import hashlib

    from veloce_pin.diagnosis.urdf_model import resolve_urdf

    p = resolve_urdf(urdf).resolve()
    return {"kind": "urdf", "urdf": str(p), "sha256": hashlib.sha256(p.read_bytes()).hexdigest(),
            "lock": [str(x) for x in lock]}


def augmented_model(res: DiagnosisResult, nominal: dict | None = None) -> dict:
    """The complete diagnosed model (YAML-ready): the nominal model (``nominal``, e.g.
    :func:`urdf_nominal_spec`: URDF path + hash + locks), the signal settings (filter window [s],
    degree, rest speed [rad/s]), the identified effects per joint with their parameters and
    hyper-parameters, and the block effects (the rigid-body base parameters: URDF value, correction,
    identified value; after a physically consistent refit also ``standard_parameters``, every link's
    refitted [m, h, I] by standard name, and ``physical``, the active constraints), and the motion the effects
    were fitted on (``fitted_domain``: per scored joint the fit part's position range [rad, m for a prismatic
    joint] and largest speed [rad/s, m/s], :func:`veloce_pin.diagnosis.apply.motion_domain`; ``fitted_motion``: points
    of the fit part's (q, q') trajectory and their scale, :func:`veloce_pin.diagnosis.apply.motion_samples`). Joints
    are numbered in the model (``scored_joints``: those the diagnosis scored, ``--joints``).
    :func:`load_augmented_model` rebuilds from it exactly the model the diagnosis fitted;
    :func:`veloce_pin.diagnosis.apply.apply_model` evaluates it on other logs."""
    names = list(res.model_joint_names or res.joint_names)
    nums = res.numbers()
    out = {"format": MODEL_FILE_FORMAT, "nominal_model": res.model_name,
           "nominal": dict(nominal) if nominal else {"kind": "unspecified", "name": res.model_name},
           "signals": {"preset": "diagnosis", "window_s": float(res.window_s), "degree": int(res.degree),
                       "rest_speed_rad_s": res.rest_speed_rad_s},
           "joint_names": list(names), "scored_joints": nums, "joints": {}, "block_effects": []}
    for k in nums:
        out["joints"][f"{k}:{names[k - 1]}"] = []
    out["fitted_domain"] = {f"{k}:{names[k - 1]}": d
                            for k, d in zip(nums, motion_domain(res.signals, res.fit_idx))}
    fm = motion_samples(res.signals, res.fit_idx, [k - 1 for k in nums])
    out["fitted_motion"] = {"joints": list(nums), "scale": _rounded(fm.scale),
                            "points_q_rad_dq_rad_s": [_rounded(row) for row in fm.points]}
    ex = res.extra or {}
    if "physical_refit" in ex:
        out["physical"] = {"active_constraints": list(ex.get("active_constraints") or []),
                           "lambda": ex["physical_refit"]["lambda"], "validation": ex["physical_refit"]["validation"]}
    sel = res.selection
    for cand, th, se, fl in zip(sel.selected, sel.theta, sel.stderr, sel.flags):
        e = cand.effect
        item = {"effect": e.name, "meaning": e.meaning, "hyper": {k: float(v) for k, v in e.hyper.items()},
                "parameters": {p: {"value": float(v), "stderr": float(s), "unit": u}
                               for p, v, s, u in zip(e.param_names, th, se, e.param_units)},
                "flags": list(fl)}
        eps = getattr(e, "eps_rad_s", None)
        if eps is not None and "eps_rad_s" not in e.hyper:
            item["eps_rad_s"] = float(eps)  # the sign smoothing [rad/s] of a Stribeck column
        if len(cand.joints) == 1 and e.per_joint:
            k = nums[cand.joints[0]]
            out["joints"][f"{k}:{names[k - 1]}"].append(item)
        else:
            base = getattr(e, "base", None)
            if base is not None:
                item["base_parameters"] = [
                    {"name": n, "expression": x, "urdf": float(b0), "delta": float(d), "stderr": float(s),
                     "identified": float(b0 + d), "unit": u}
                    for n, x, b0, d, s, u in zip(base.names, base.expressions, base.beta_nominal, th, se, base.units)]
                del item["parameters"]
                if e.name == "rigid_body_parameters" and ex.get("standard_parameters"):
                    item["standard_parameters"] = dict(ex["standard_parameters"])
            item["joints"] = [nums[j] for j in cand.joints]
            out["block_effects"].append(item)
    return out


def _number(x, where: str, path, *, positive: bool = False) -> float:
    """A model-file value as a finite float (``positive``: also > 0), else one :class:`ModelError` naming ``path``
    and the key ``where`` (a bool, a string or a null is not a number)."""
    if isinstance(x, bool) or not isinstance(x, (int, float)) or not np.isfinite(x) or (positive and x <= 0):
        raise ModelError(f"{path}: {where}: {x!r} is not a {'positive ' if positive else ''}finite number")
    return float(x)


def _known_keys(mapping: dict, known, where: str, path) -> None:
    """Refuse a key of the model-file mapping ``mapping`` (at ``where``; '' for the top) that is not in ``known``:
    one :class:`ModelError` naming ``path``, the key and the known keys (a misspelt key would be ignored)."""
    for key in mapping:
        if key not in known:
            at = f"{where}: " if where else ""
            raise ModelError(f"{path}: {at}unknown key '{key}' (known: {', '.join(known) or 'none'})")


def _stderr_and_unit(entry: dict, unit: str, where: str, path) -> None:
    """A written parameter entry's informational fields, as :func:`augmented_model` writes them: ``stderr`` (if
    given) a finite number >= 0, ``unit`` (if given) the unit ``unit`` the value is read in (a value written in
    another unit would be read as if in ``unit``); else one :class:`ModelError` naming ``path`` and the key."""
    if "stderr" in entry and _number(entry["stderr"], f"{where}.stderr", path) < 0:
        raise ModelError(f"{path}: {where}.stderr: {entry['stderr']!r} is below 0 (a standard error)")
    if "unit" in entry and (isinstance(entry["unit"], bool) or str(entry["unit"]) != unit):
        raise ModelError(f"{path}: {where}.unit: {entry['unit']!r} is not '{unit}', the unit the value is read in "
                         f"(convert the value to {unit})")


def nominal_lock(spec, path) -> list[str]:
    """The locked joints of a model file's ``nominal`` entry (``lock``; none when absent), checked to be a list of
    joint names, else one :class:`ModelError` naming ``path`` and the key (a string would be read letter by
    letter)."""
    nom = spec.get("nominal") if isinstance(spec, dict) else None
    lock = nom.get("lock", []) if isinstance(nom, dict) else []
    if not isinstance(lock, list) or not all(isinstance(x, str) for x in lock):
        raise ModelError(f"{path}: nominal.lock must be a list of joint names, got {lock!r:.60}")
    return list(lock)


def nominal_urdf(spec, path) -> str:
    """The URDF path of a URDF robot's model file (``nominal.urdf``), its ``nominal`` entry checked first: a mapping
    whose ``kind`` is 'urdf' and whose ``urdf`` is a non-empty string, else one :class:`ModelError` naming ``path``
    and the key (read before the file is loaded, to build the nominal model)."""
    if not isinstance(spec, dict) or spec.get("format") != MODEL_FILE_FORMAT:
        raise ModelError(f"{path}: not a diagnosed model file (format '{MODEL_FILE_FORMAT}', written by `veloce-pin "
                         f"diagnose ... --urdf URDF --out DIR`); a VELOCE augmented_params.yaml applies with --model "
                         f"consistent --apply FILE")
    nom = _nominal(spec, path)
    if nom.get("kind") != "urdf":
        raise ModelError(f"{path}: nominal.kind: {nom.get('kind')!r} is not 'urdf': not a URDF robot's model file (a "
                         f"VELOCE augmented_params.yaml applies with --model consistent --apply FILE)")
    urdf = nom.get("urdf")
    if not isinstance(urdf, str) or not urdf.strip():
        raise ModelError(f"{path}: nominal.urdf: {urdf!r:.60} is not the URDF's path (a non-empty string)")
    return urdf


def _nominal(spec: dict, path) -> dict:
    """A model file's ``nominal`` entry (empty when absent), checked: a mapping of the known keys whose ``kind`` (if
    given) is a string, else one :class:`ModelError` naming ``path`` and the key."""
    nom = spec.get("nominal")
    nom = {} if nom is None else nom
    if not isinstance(nom, dict):
        raise ModelError(f"{path}: nominal: expected a mapping (kind, urdf, sha256, ...), got {nom!r:.60}")
    _known_keys(nom, NOMINAL_KEYS, "nominal", path)
    if "kind" in nom and not isinstance(nom["kind"], str):
        raise ModelError(f"{path}: nominal.kind: {nom['kind']!r:.60} is not a string ('urdf' for a URDF robot)")
    return nom


def _per_joint_effect(item: dict, where: str, path):
    """The library effect of a per-joint model-file item (name + hyper-parameters), or None (not a library name)."""
    from veloce_pin.diagnosis import effects as fx

    h, name = item.get("hyper") or {}, item["effect"]
    eps = _number(h.get("eps_rad_s", item.get("eps_rad_s", fx.COULOMB_EPS_RAD_S)), f"{where} eps_rad_s", path,
                  positive=True)

    def hyper(key):
        if key not in h:
            raise ModelError(f"{path}: {where}.hyper: effect '{name}' needs '{key}'")
        return _number(h[key], f"{where}.hyper.{key}", path, positive=True)

    build = {"coulomb_friction": lambda: fx.CoulombFriction(eps), "viscous_friction": fx.ViscousFriction,
             "torque_offset": fx.TorqueOffset, "actuator_inertia": fx.ActuatorInertia, "torque_gain": fx.TorqueGain,
             "stribeck_friction": lambda: fx.StribeckFriction(hyper("vs_rad_s"), eps),
             "position_ripple": lambda: fx.PositionRipple(hyper("period_rad")),
             "position_spring": fx.PositionSpring}
    if name not in build:
        return None
    eff = build[name]()
    _known_keys(h, tuple(eff.hyper), f"{where}.hyper", path)  # a misspelt or foreign hyper-parameter is not read
    if "eps_rad_s" in item and not (hasattr(eff, "eps_rad_s") and "eps_rad_s" not in eff.hyper):
        raise ModelError(f"{path}: {where}: eps_rad_s beside hyper is the sign smoothing of a Stribeck column; effect "
                         f"'{name}' has none{' (it is in its hyper)' if 'eps_rad_s' in eff.hyper else ''}")
    return eff


def _model_effect(model, item: dict, where: str, path):
    """The nominal model's own effect (``model_effects()`` / ``optional_effects()``) of a model-file item."""
    pool = list(model.model_effects()) + list(getattr(model, "optional_effects", lambda: [])())
    h = {k: _number(v, f"{where}.hyper.{k}", path) for k, v in (item.get("hyper") or {}).items()}
    for e in pool:
        if e.name == item["effect"] and {k: float(v) for k, v in e.hyper.items()} == h:
            return e
    raise ModelError(f"{path}: {where}: effect '{item['effect']}' {h or ''} is neither in the effect library nor an "
                     f"effect of the nominal model '{model.name}'")


def _item(item, where: str, path, known=EFFECT_KEYS) -> dict:
    """A model-file effect entry, checked to be a mapping with an effect name, no key but ``known`` and, if any, a
    mapping of hyper-parameters."""
    if not isinstance(item, dict) or not isinstance(item.get("effect"), str):
        raise ModelError(f"{path}: {where}: expected a mapping with an 'effect' name, got {item!r:.60}")
    _known_keys(item, known, where, path)
    if not isinstance(item.get("hyper") or {}, dict):
        raise ModelError(f"{path}: {where}.hyper: expected a mapping of hyper-parameters")
    return item


def _once(seen: dict, eff, joints: tuple[int, ...], names, where: str, path) -> None:
    """Refuse an effect listed twice on the same joint(s) of a model file (same name and hyper-parameters: the same
    column, its torque added twice); ``seen`` maps each effect already read to its ``where``."""
    key = (eff.name, tuple(sorted((k, float(v)) for k, v in eff.hyper.items())), getattr(eff, "eps_rad_s", None),
           joints)
    if key in seen:
        on = ", ".join(f"{j + 1}:{names[j]}" for j in joints)
        raise ModelError(f"{path}: {where}: effect '{eff.describe()}' on joint {on} is listed twice (also at "
                         f"{seen[key]}); a model has each effect once per joint")
    seen[key] = where


def _joint_numbers(x, n: int, where: str, path, *, distinct: bool = False) -> list[int]:
    """A model-file list of joint numbers 1..``n`` (``distinct``: each once), else one :class:`ModelError`."""
    if (not isinstance(x, list) or not x or not all(isinstance(k, int) and not isinstance(k, bool) and 1 <= k <= n
                                                     for k in x) or (distinct and len(set(x)) != len(x))):
        raise ModelError(f"{path}: {where}: {x!r} is not a list of {'distinct ' if distinct else ''}joint numbers "
                         f"1..{n}")
    return x


def _parameters(item: dict, eff, where: str, path) -> np.ndarray:
    """The written values of ``eff``'s parameters in a model-file item, each a finite number."""
    pars = item.get("parameters")
    if not isinstance(pars, dict):
        raise ModelError(f"{path}: {where}: effect '{eff.name}' has no 'parameters' mapping")
    _known_keys(pars, eff.param_names, f"{where}.parameters", path)
    out = []
    for pn, unit in zip(eff.param_names, eff.param_units):
        v = pars.get(pn)
        if not isinstance(v, dict) or "value" not in v:
            raise ModelError(f"{path}: {where}: effect '{eff.name}' needs parameter '{pn}' with a 'value' "
                             f"(it has {sorted(pars)})")
        _known_keys(v, PARAMETER_KEYS, f"{where}.parameters.{pn}", path)
        _stderr_and_unit(v, unit, f"{where}.parameters.{pn}", path)
        out.append(_number(v["value"], f"{where}.parameters.{pn}.value", path))
    th = np.array(out)
    _physical_values(eff, th, [f"{where}.parameters.{pn}.value" for pn in eff.param_names], path)
    return th


def _physical_values(eff, th: np.ndarray, keys, path) -> None:
    """Refuse a written parameter value the diagnosis flags as non-physical, so never writes: one below its effect's
    physical lower bound (``eff.bounds()``: friction, Stribeck excess, actuator inertia >= 0), a torque gain with
    1 + g <= 0 (the least-squares route writes any 1 + g > 0; the physically consistent refit keeps 1 + g >=
    :data:`~veloce_pin.diagnosis.effects.MIN_TORQUE_GAIN`) and a gravity tilt beyond :data:`MAX_GRAVITY_TILT_RAD`:
    one :class:`ModelError` naming ``path``, the key of ``keys``, the value and the bound."""
    from veloce_pin.diagnosis.effects import TorqueGain
    from veloce_pin.diagnosis.urdf_model import MAX_GRAVITY_TILT_RAD

    for key, v, lo, unit in zip(keys, th, eff.bounds(), eff.param_units):
        gain = isinstance(eff, TorqueGain)
        if (1 + v <= 0) if gain else (v < lo):
            bound = "1 + g > 0" if gain else f">= {lo:g} {unit}"
            raise ModelError(f"{path}: {key}: {v:g} is below the physical bound of {eff.name} ({bound}); a "
                             f"diagnosis never writes it")
        if eff.name == "gravity_direction" and not abs(v) <= MAX_GRAVITY_TILT_RAD:
            raise ModelError(f"{path}: {key}: a tilt of {v:g} rad is beyond the small angles (|gamma| <= "
                             f"{MAX_GRAVITY_TILT_RAD:g} rad) of the first-order gravity_direction model")


def _joint_key(key, names, where: str, path) -> int:
    """The 0-based joint of a model-file key ``'number:name'`` (number 1..n, the name the model's)."""
    num, _, name = str(key).partition(":")
    num = num.strip()
    if (not (num.isascii() and num.isdigit()) or not 1 <= int(num) <= len(names)
            or (name and name != names[int(num) - 1])):
        raise ModelError(f"{path}: {where}: '{key}' is not 'number:name' of a joint of the model (1..{len(names)}: "
                         f"{', '.join(f'{k}:{n}' for k, n in enumerate(names, 1))})")
    return int(num) - 1


def signal_settings(spec: dict, path) -> tuple[float, int]:
    """(filter window [s], local-polynomial degree) of a model file's ``signals``, checked: a positive finite window
    and an integer degree within :data:`veloce_pin.identification.settings.MIN_FILTER_DEGREE` ..
    :data:`~veloce_pin.identification.settings.MAX_FILTER_DEGREE` (the filter's one range, which every written model
    respects), else one :class:`ModelError` naming the file."""
    from veloce_pin.identification.settings import MAX_FILTER_DEGREE, MIN_FILTER_DEGREE

    sg = spec.get("signals")
    if not isinstance(sg, dict) or "window_s" not in sg:
        raise ModelError(f"{path}: signals: expected a mapping with window_s [s] and degree")
    _known_keys(sg, SIGNALS_KEYS, "signals", path)
    window_s = _number(sg["window_s"], "signals.window_s", path, positive=True)
    if sg.get("preset", "diagnosis") != "diagnosis":
        raise ModelError(f"{path}: signals.preset: {sg['preset']!r} is not 'diagnosis' (the signals of every "
                         "diagnosed model)")
    if sg.get("rest_speed_rad_s") is not None and _number(sg["rest_speed_rad_s"], "signals.rest_speed_rad_s",
                                                          path) < 0:
        raise ModelError(f"{path}: signals.rest_speed_rad_s: {sg['rest_speed_rad_s']!r} is below 0 rad/s")
    deg = sg.get("degree", 3)
    if isinstance(deg, bool) or not isinstance(deg, int) or not MIN_FILTER_DEGREE <= deg <= MAX_FILTER_DEGREE:
        raise ModelError(f"{path}: signals.degree: {deg!r} is not an integer {MIN_FILTER_DEGREE}..{MAX_FILTER_DEGREE}")
    return window_s, deg


def read_model_file(path: str | os.PathLike):
    """The YAML document of a model file (:func:`augmented_model`; None when empty), unchecked; an unreadable file
    raises one :class:`ModelError` line naming it (:func:`veloce_pin.files.read_document`)."""
    return files.read_document(path, "model file", ModelError)


def load_augmented_model(path: str | os.PathLike, model, document=None) -> tuple[dict, list]:
    """Read a model file written by :func:`write_outputs` (:func:`augmented_model`) and rebuild its
    effects on the nominal ``model``: (the file's dict, [(effect, 0-based joints, parameters), ...]).
    ``document``: the file's YAML document when the caller has already read it (:func:`read_model_file`), so
    the file is parsed once.

    The parameters are the written values (no refit). A URDF model is checked against the file's
    nominal entry (same joints; with a ``sha256``, the same URDF bytes): a different robot is an error."""
    p = Path(path)
    spec = read_model_file(p) if document is None else document
    if not isinstance(spec, dict) or spec.get("format") != MODEL_FILE_FORMAT:
        raise ModelError(f"{p}: not a diagnosed model file (format '{MODEL_FILE_FORMAT}'); write one with "
                         f"`veloce-pin diagnose ... --out DIR` (DIR/augmented_model.yaml)")
    _known_keys(spec, MODEL_FILE_KEYS, "", p)
    jn = spec.get("joint_names")
    if not isinstance(jn, list) or not all(isinstance(x, str) for x in jn):
        raise ModelError(f"{p}: joint_names: {jn!r:.60} is not a list of joint names")
    if jn != list(model.joint_names):
        raise ModelError(f"{p}: written for joints {jn}, the model has {list(model.joint_names)}")
    nom = _nominal(spec, p)
    if nom.get("kind") == "urdf":
        nominal_urdf(spec, p)
    nominal_lock(spec, p)
    sha = nom.get("sha256")
    if sha is not None and not (isinstance(sha, str) and len(sha) == 64
                                and all(c in "0123456789abcdef" for c in sha.lower())):
        raise ModelError(f"{p}: nominal.sha256: {sha!r} is not a SHA-256 digest (64 hexadecimal digits, quoted)")
    upath = getattr(model, "urdf_path", None)
    if sha is not None and upath is not None:
        import hashlib

        h = hashlib.sha256(Path(upath).read_bytes()).hexdigest()
        if h != sha.lower():
            raise ModelError(f"{p}: written for the URDF {nom.get('urdf')} (sha256 {nom['sha256'][:12]}...), "
                             f"but {upath} differs (sha256 {h[:12]}...)")
    names = list(model.joint_names)
    scored = _joint_numbers(spec.get("scored_joints", list(range(1, len(names) + 1))), len(names), "scored_joints",
                            p, distinct=True)
    out = []
    joints, blocks = spec.get("joints") or {}, spec.get("block_effects") or []
    if not isinstance(joints, dict) or not isinstance(blocks, list):
        raise ModelError(f"{p}: joints must map 'number:joint' to lists of effects, block_effects be a list")
    seen: dict = {}
    for key, items in joints.items():
        j = _joint_key(key, names, "joints", p)
        if not isinstance(items, list):
            raise ModelError(f"{p}: joints.{key}: expected a list of effects")
        for k, item in enumerate(items):
            where = f"joints.{key}[{k}]"
            item = _item(item, where, p)
            eff = _per_joint_effect(item, where, p) or _model_effect(model, item, where, p)
            if not eff.per_joint:
                raise ModelError(f"{p}: {where}: '{eff.name}' acts on the whole robot, not on joint {key}: it belongs "
                                 f"in block_effects")
            _once(seen, eff, (j,), names, where, p)
            out.append((eff, (j,), _parameters(item, eff, where, p)))
    for k, item in enumerate(blocks):
        where = f"block_effects[{k}]"
        eff = _model_effect(model, _item(item, where, p, BLOCK_EFFECT_KEYS), where, p)
        if eff.per_joint:
            raise ModelError(f"{p}: {where}: '{eff.name}' is a per-joint effect: list it under joints.K:name")
        js = _joint_numbers(item.get("joints"), len(names), f"{where}.joints", p, distinct=True)
        _once(seen, eff, tuple(x - 1 for x in js), names, where, p)
        if "base_parameters" in item:
            th = _base_parameters(model, eff, item, where, p)
        else:
            if "standard_parameters" in item:
                raise ModelError(f"{p}: {where}.standard_parameters: only rigid_body_parameters (with "
                                 f"base_parameters) has standard parameters")
            th = _parameters(item, eff, where, p)
        _acted_joints(model, eff, js, scored, f"{where}.joints", p)
        out.append((eff, tuple(x - 1 for x in js), th))
    return spec, out


def _acted_joints(model, eff, js: list[int], scored: list[int], where: str, path) -> None:
    """Refuse a block effect's written ``joints`` (1-based) that are not the joints it acts on: those of the scored
    joints ``scored`` whose rows of ``eff.block`` are non-zero at :data:`ACTED_JOINT_STATES` generic joint states (all
    of ``scored`` when none is), as the diagnosis records them. The effect's torque is added on every joint it acts
    on, whatever the list says, so a list that differs would not be honoured. A row below
    :data:`ACTED_ROW_REL_TOL` of the largest may be counted either way (rounding of a zero)."""
    from veloce_pin.measurement.signals import Signals

    n = len(model.joint_names)
    rng = np.random.default_rng(0)
    N = ACTED_JOINT_STATES
    sig = Signals(np.arange(N) * 1e-3, rng.uniform(-np.pi, np.pi, (N, n)), rng.normal(0.0, 2.0, (N, n)),
                  rng.normal(0.0, 5.0, (N, n)), np.zeros((N, n)))
    rows = np.max(np.abs(np.asarray(eff.block(sig), dtype=float)), axis=(0, 2))
    acts = [k for k in scored if rows[k - 1] > ACTED_ROW_REL_TOL * np.max(rows, initial=0.0)]
    maybe = [k for k in scored if rows[k - 1] > 0] or list(scored)
    if not set(acts) <= set(js) <= set(maybe):
        raise ModelError(f"{path}: {where}: {js} are not the joints '{eff.name}' acts on ({acts or scored}): its "
                         f"torque is added on all of them")


def _base_parameters(model, eff, item: dict, where: str, path) -> np.ndarray:
    """The written corrections delta [the base parameters' units] of a rigid-body block, checked against the model
    and against each other: the names, URDF values and expressions the model's (:class:`veloce_pin.dynamics.
    base_params.BaseParameters`), ``identified`` = ``urdf`` + ``delta``, and the refitted link parameters
    ``standard_parameters`` (when written) realisable links whose base parameters are the identified ones; without
    them no base parameter that is a positive combination of masses and diagonal inertias may be <= 0
    (``eff.flags``). All to :data:`RIGID_BODY_REL_TOL`; else one :class:`ModelError` naming ``path`` and the key."""
    bp = item["base_parameters"]
    if not isinstance(bp, list) or not all(isinstance(b, dict) and isinstance(b.get("name"), str) and "delta" in b
                                           for b in bp):
        raise ModelError(f"{path}: {where}.base_parameters: expected a list of entries with name and delta")
    if [b["name"] for b in bp] != list(eff.param_names):
        raise ModelError(f"{path}: the written base parameters differ from the model's ({len(bp)} vs "
                         f"{len(eff.param_names)}): another URDF or other locks")
    base = eff.base
    pi0 = model.standard_parameters()
    scale0 = np.abs(base.beta_matrix) @ np.abs(pi0)
    th = []
    for a, (b, unit) in enumerate(zip(bp, eff.param_units)):
        at = f"{where}.base_parameters.{b['name']}"
        _known_keys(b, BASE_PARAMETER_KEYS, at, path)
        _stderr_and_unit(b, unit, at, path)
        d = _number(b["delta"], f"{at}.delta", path)
        b0 = float(base.beta_nominal[a])
        tol = RIGID_BODY_REL_TOL * max(scale0[a], abs(d), np.finfo(float).tiny)
        if "expression" in b and b["expression"] != base.expressions[a]:
            raise ModelError(f"{path}: {at}.expression: {b['expression']!r:.60} is not the model's "
                             f"'{base.expressions[a]}'")
        if "urdf" in b and not abs(_number(b["urdf"], f"{at}.urdf", path) - b0) <= tol:
            raise ModelError(f"{path}: {at}.urdf: {b['urdf']!r} is not the URDF's value {b0!r}")
        if "identified" in b and not abs(_number(b["identified"], f"{at}.identified", path) - (b0 + d)) <= tol:
            raise ModelError(f"{path}: {at}.identified: {b['identified']!r} is not urdf + delta = {b0 + d!r} (delta "
                             f"is the value applied)")
        th.append(d)
    th = np.array(th)
    if "standard_parameters" in item:
        _standard_parameters(model, base, item["standard_parameters"], th, f"{where}.standard_parameters", path)
    else:
        flags = eff.flags(th, np.zeros_like(th))
        if flags:
            raise ModelError(f"{path}: {where}.base_parameters: not realisable, a diagnosis never writes it: "
                             f"{flags[0]}")
    return th


def _standard_parameters(model, base, sp, delta: np.ndarray, where: str, path) -> None:
    """Refuse written link parameters ``sp`` (``standard_parameters``: the model's standard names -> numbers) with a
    link whose pseudo-inertia is not positive definite (:func:`veloce_pin.diagnosis.physical.pseudo_inertia`, to
    :data:`PSEUDO_INERTIA_REL_TOL`) or whose base parameters differ from the URDF's plus ``delta`` (to
    :data:`RIGID_BODY_REL_TOL`): one :class:`ModelError` naming ``path``, ``where`` and the parameter or link."""
    from veloce_pin.diagnosis.physical import pseudo_inertia

    std = list(model.standard_names())
    if not isinstance(sp, dict) or set(sp) != set(std):
        extra = sorted(set(sp) - set(std)) if isinstance(sp, dict) else []
        raise ModelError(f"{path}: {where}: expected a mapping of the model's {len(std)} link parameters "
                         f"({std[0]}, ...) to numbers, got {(extra[0] if extra else sp)!r:.60}")
    pi = np.array([_number(sp[k], f"{where}.{k}", path) for k in std])
    for i, jn in enumerate(model.joint_names):
        ev = np.linalg.eigvalsh(pseudo_inertia(pi[10 * i:10 * i + 10]))
        if not ev[0] >= -PSEUDO_INERTIA_REL_TOL * max(abs(ev[-1]), np.finfo(float).tiny) or ev[-1] <= 0:
            raise ModelError(f"{path}: {where}: the link of joint {jn} (m[{jn}] = {pi[10 * i]:g} kg) is not "
                             f"physically realisable (pseudo-inertia eigenvalue {ev[0]:.3g}); a diagnosis never "
                             f"writes it")
    beta = base.beta_matrix @ pi
    want = base.beta_nominal + delta
    scale = np.abs(base.beta_matrix) @ np.abs(pi)
    for a in np.flatnonzero(~(np.abs(beta - want) <= RIGID_BODY_REL_TOL * np.maximum(scale, np.finfo(float).tiny))):
        raise ModelError(f"{path}: {where}: gives {base.names[a]} = {beta[a]:.6g} {base.units[a]}, but urdf + delta "
                         f"= {want[a]:.6g}: the link parameters and the base parameters disagree")


def _rounded(x) -> list[float]:
    """Values to 6 significant digits (the fitted motion's points: far finer than the repeat threshold)."""
    return [float(f"{v:.6g}") for v in x]


def fitted_motion(spec: dict, n_joints: int, path: str | os.PathLike = "") -> FittedMotion | None:
    """The fitted motion's points of a model file (:func:`augmented_model`, ``fitted_motion``; None for a file
    written before they were kept), checked: joints numbered 1..``n_joints`` without repeats, a positive finite
    scale and finite points of 2 values per joint, else an error naming the file and the key."""
    fm = spec.get("fitted_motion")
    if fm is None:
        return None
    if not isinstance(fm, dict):
        raise ModelError(f"{path}: fitted_motion: needs joints, scale and points_q_rad_dq_rad_s, got {fm!r:.60}")
    _known_keys(fm, FITTED_MOTION_KEYS, "fitted_motion", path)
    raw = fm.get("joints")
    if isinstance(raw, list) and not all(isinstance(k, int) and not isinstance(k, bool) for k in raw):
        raise ModelError(f"{path}: fitted_motion: joints must be distinct joint numbers (integers) in 1..{n_joints}, "
                         f"got {raw!r:.60}")
    try:
        joints = [int(k) for k in fm["joints"]]
        scale = np.asarray(fm["scale"], dtype=float)
        points = np.asarray(fm["points_q_rad_dq_rad_s"], dtype=float)
    except (KeyError, TypeError, ValueError) as exc:
        raise ModelError(f"{path}: fitted_motion: needs joints, scale and points_q_rad_dq_rad_s (numbers)") from exc
    m = len(joints)
    if not joints or len(set(joints)) != m or min(joints) < 1 or max(joints) > n_joints:
        raise ModelError(f"{path}: fitted_motion: joints must be distinct numbers in 1..{n_joints}, got {joints}")
    if scale.shape != (2 * m,) or not np.all(np.isfinite(scale)) or np.any(scale <= 0):
        raise ModelError(f"{path}: fitted_motion: scale must be {2 * m} positive finite numbers (q, then q' of "
                         f"joints {joints})")
    if points.ndim != 2 or points.shape[0] == 0 or points.shape[1] != 2 * m or not np.all(np.isfinite(points)):
        raise ModelError(f"{path}: fitted_motion: points_q_rad_dq_rad_s must be rows of {2 * m} finite numbers, "
                         f"got shape {points.shape}")
    return FittedMotion(tuple(j - 1 for j in joints), scale, points)


def fitted_domain(spec: dict, n_joints: int, path: str | os.PathLike = "") -> list[dict | None] | None:
    """The fitted motion of a model file (:func:`augmented_model`, ``fitted_domain``) per model joint (None for a
    joint it does not record; None for a file without one, written before it was recorded), checked: an entry
    with a missing or non-finite value, or q_min_rad > q_max_rad, is an error naming the file and the key."""
    dom = spec.get("fitted_domain")
    if dom is None:
        return None
    if not isinstance(dom, dict):
        raise ModelError(f"{path}: fitted_domain: expected a mapping 'number:joint' -> ranges")
    out: list[dict | None] = [None] * n_joints
    keys = FITTED_DOMAIN_KEYS
    names = spec.get("joint_names")
    for key, row in dom.items():
        if isinstance(names, list) and len(names) == n_joints:  # the keys 'number:name' of the model's joints
            j = _joint_key(key, names, "fitted_domain", path)
        else:
            num = str(key).split(":", 1)[0].strip()
            j = int(num) - 1 if num.isascii() and num.isdigit() else -1
        if isinstance(row, dict):
            _known_keys(row, keys, f"fitted_domain.{key}", path)
        if 0 <= j < n_joints and out[j] is not None:
            raise ModelError(f"{path}: fitted_domain '{key}': joint {j + 1} is recorded twice")
        try:
            vals = {k: float(row[k]) for k in keys}
        except (KeyError, TypeError, ValueError) as exc:
            raise ModelError(f"{path}: fitted_domain '{key}': needs a joint number and numbers {', '.join(keys)}") \
                from exc
        if not 0 <= j < n_joints or not all(np.isfinite(list(vals.values()))) or vals["q_min_rad"] > vals[
                "q_max_rad"] or vals["dq_abs_max_rad_s"] < 0:
            raise ModelError(f"{path}: fitted_domain '{key}': a joint 1..{n_joints} with finite q_min_rad <= "
                             f"q_max_rad and dq_abs_max_rad_s >= 0; got {row}")
        out[j] = vals
    return out


def before_after_figure(res: DiagnosisResult) -> Figure:
    """Per-joint held-out residual RMS [N m] before/after (bars) and the held-out residual over time [s]."""
    from matplotlib.figure import Figure

    n = len(res.joint_names)
    sig, held = res.signals, res.heldout_idx
    b, a = res.rms("before"), res.rms("after")
    fig = Figure(figsize=(12, 2.0 + 1.6 * n))
    gs = fig.add_gridspec(n + 1, 1, height_ratios=[2.2] + [1] * n)
    ax = fig.add_subplot(gs[0])
    x = np.arange(1, n + 1)
    ax.bar(x - 0.2, b, 0.4, label=f"nominal ({b.sum():.2f} N m summed)")
    ax.bar(x + 0.2, a, 0.4, label=f"with the effects added ({a.sum():.2f} N m summed)")
    ax.set_xticks(x)
    ax.set_xlabel("joint")
    ax.set_ylabel("held-out residual RMS [N m]")
    ax.set_title(f"{res.model_name}: held-out residual (last {100 * res.heldout_fraction:.0f} % of the log)")
    ax.legend()
    t = sig.t_s[held]
    for j in range(n):
        axj = fig.add_subplot(gs[j + 1])
        axj.plot(t, res.residual_before_Nm[held, j], lw=0.6, label="nominal")
        axj.plot(t, res.residual_after_Nm[held, j], lw=0.6, label="augmented")
        axj.set_ylabel(f"j{j + 1} [N m]")
        if j == 0:
            axj.legend(loc="upper right", fontsize=7)
    axj.set_xlabel("time [s]")
    fig.tight_layout()
    return fig


def locate_figure(res: DiagnosisResult) -> Figure:
    """The nominal residual [N m] against joint velocity [rad/s], position [rad] and time [s] per joint."""
    from matplotlib.figure import Figure

    n = len(res.joint_names)
    sig = res.signals
    fig = Figure(figsize=(12, 1.7 * n))
    axes = fig.subplots(n, 3, squeeze=False)
    step = max(1, sig.n_samples // 4000)  # plotted points only (decimated for the figure)
    r = res.residual_before_Nm[::step]
    for j in range(n):
        for k, (xv, lab) in enumerate(((sig.dq_rad_s[::step, j], "dq [rad/s]"), (sig.q_rad[::step, j], "q [rad]"),
                                       (sig.t_s[::step], "t [s]"))):
            axes[j, k].plot(xv, r[:, j], ".", ms=1)
            if j == n - 1:
                axes[j, k].set_xlabel(lab)
        axes[j, 0].set_ylabel(f"j{j + 1} r [N m]")
    fig.suptitle(f"{res.model_name}: nominal residual tau - tau_nominal, located against velocity, position, time")
    fig.tight_layout()
    return fig


def figures(res: DiagnosisResult, out_dir: str | os.PathLike) -> list[Path]:
    """Write the two figures (module doc) to ``out_dir`` (:func:`veloce_pin.files.save_figure`); returns their paths."""
    out = Path(out_dir)
    p1 = files.save_figure(before_after_figure(res), out / "diagnosis_before_after.png")
    p2 = files.save_figure(locate_figure(res), out / "diagnosis_locate.png")
    return [p1, p2]


def write_outputs(res: DiagnosisResult, out_dir: str | os.PathLike, nominal: dict | None = None, *,
                  force: bool = False) -> list[Path]:
    """JSON, text summary, augmented-model YAML (the complete model, :func:`augmented_model` with the
    ``nominal`` entry; not for a least-squares result with non-physical or unchecked values,
    :meth:`DiagnosisResult.model_file_withheld`) and figures in ``out_dir``, written as one set
    (:func:`veloce_pin.files.output_folder`: all new files or the previous set; ``force`` accepts a non-empty folder
    veloce-pin did not create, keeping its other files). Returns the final paths."""
    with files.output_folder(out_dir, force=force, kind="diagnose") as out:
        return [out.final(x) if hasattr(out, "final") else x for x in _write_outputs(res, Path(out), nominal)]


def _write_outputs(res: DiagnosisResult, out: Path, nominal: dict | None) -> list[Path]:
    import yaml

    paths = []
    p = out / "diagnosis.json"
    files.write_json(p, res.to_json(), default=None)
    paths.append(p)
    p = out / "diagnosis.txt"
    files.write_text(p, text_summary(res) + "\n")
    paths.append(p)
    if res.model_file_withheld() is None:
        p = out / "augmented_model.yaml"
        files.write_text(p, yaml.safe_dump(augmented_model(res, nominal), sort_keys=False, width=120,
                                           default_flow_style=None))
        paths.append(p)
    paths += figures(res, out)
    return paths


__all__ = ["text_summary", "augmented_model", "read_model_file", "load_augmented_model", "signal_settings",
           "nominal_lock", "nominal_urdf", "fitted_domain", "fitted_motion", "urdf_nominal_spec", "MODEL_FILE_FORMAT",
           "before_after_figure", "locate_figure", "figures", "write_outputs"]
