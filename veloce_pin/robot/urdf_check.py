"""Checks of a URDF's numbers before a parser reads them: the one rule set of every URDF the toolkit loads (the
generic robots' :mod:`veloce_pin.diagnosis.urdf_model` and VELOCE's :mod:`veloce_pin.robot.closed_chain`).

urdfdom drops an ``<inertial>`` it cannot parse (the link then massless) and accepts a negative mass or moment of
inertia or a zero joint axis; Python's ``float`` raises a bare ``ValueError`` on a word. :func:`check_urdf_tree`
refuses all of them with one :class:`~veloce_pin.exceptions.ModelError` line naming the file, the link or joint
and the attribute.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np

from veloce_pin.exceptions import ModelError
from veloce_pin.measurement.readers import parse_number

__all__ = ["check_urdf_tree"]


def _finite(text: str | None, n: int) -> np.ndarray | None:
    """The ``n`` numbers of a URDF attribute, or None if it is anything but ``n`` finite numbers (missing, words,
    NaN, inf, another count, or what urdfdom does not read as a number: ``1_0``, non-ASCII digits)."""
    try:
        v = np.array([parse_number(w) for w in (text or "").split()], dtype=float)
    except ValueError:
        return None
    return v if v.shape == (n,) and np.isfinite(v).all() else None


def _shown(text: str | None) -> str:
    return "(missing)" if text is None else f"'{text}'"


def check_urdf_tree(root: ET.Element, source: str) -> None:
    """Refuse a URDF element tree whose dynamics would be wrong (module doc): one :class:`ModelError` line names
    ``source`` (the file), the link or joint and the attribute. Checked: every ``<link>``'s
    ``<inertial>`` has a ``<mass value>`` that is a finite number >= 0 [kg] and an ``<inertia>`` of six finite
    entries [kg m^2] whose moments ixx, iyy, izz are >= 0 up to round-off (an indefinite matrix of non-negative
    moments is accepted: published URDFs have them, e.g. example-robot-data's TIAGo and Romeo, and the physically
    consistent refit constrains every written link to a realisable one); every ``<origin>`` (of a joint, of a
    link's inertial, visual and collision) has a finite ``xyz`` [m] and ``rpy`` [rad]; every revolute, continuous
    and prismatic joint's ``<axis xyz>`` is finite and not zero; a revolute or prismatic joint's ``<limit>`` has
    finite ``lower`` <= ``upper`` [rad or m]."""

    def origin(el, what: str) -> None:
        o = el.find("origin")
        for attr, unit in (("xyz", "m"), ("rpy", "rad")):
            text = None if o is None else o.get(attr)
            if text is not None and _finite(text, 3) is None:
                raise ModelError(f"{what} {attr} '{text}' is not 3 finite numbers [{unit}]")

    for link in root.findall("link"):
        where = f"{source}: link '{link.get('name')}'"
        for part in link:
            origin(part, f"{where}: {part.tag} origin")
        ine = link.find("inertial")
        if ine is None:
            continue
        mel = ine.find("mass")
        text = None if mel is None else mel.get("value")
        m = _finite(text, 1)
        if m is None or m[0] < 0:
            raise ModelError(f"{where}: mass {_shown(text)} is not a finite number >= 0 [kg]")
        iel = ine.find("inertia")
        if iel is None:
            raise ModelError(f"{where}: <inertial> without <inertia>")
        vals = {}
        for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
            v = _finite(iel.get(key), 1)
            if v is None:
                raise ModelError(f"{where}: inertia {key} {_shown(iel.get(key))} is not a finite number [kg m^2]")
            vals[key] = v[0]
        tol = 1e-12 * max(1.0, vals["ixx"] + vals["iyy"] + vals["izz"])  # [kg m^2] round-off of a zero moment
        neg = [k for k in ("ixx", "iyy", "izz") if vals[k] < -tol]
        if neg:
            raise ModelError(f"{where}: inertia {neg[0]} = {vals[neg[0]]:g} kg m^2 < 0 (a moment of inertia is >= 0)")
    for j in root.findall("joint"):
        where = f"{source}: joint '{j.get('name')}'"
        origin(j, f"{where}: origin")
        if j.get("type") in ("revolute", "continuous", "prismatic"):
            ax = j.find("axis")
            text = "1 0 0" if ax is None else ax.get("xyz")  # urdfdom's default axis
            a = _finite(text, 3)
            if a is None or not a.any():
                raise ModelError(f"{where}: axis xyz {_shown(text)} is not 3 finite numbers, not all zero")
        if j.get("type") in ("revolute", "prismatic") and (lim := j.find("limit")) is not None:
            unit = "rad" if j.get("type") == "revolute" else "m"
            bounds = []
            for attr in ("lower", "upper"):  # urdfdom's default 0 when absent
                text = lim.get(attr, "0")
                v = _finite(text, 1)
                if v is None:
                    raise ModelError(f"{where}: limit {attr} '{text}' is not a finite number [{unit}]")
                bounds.append(v[0])
            if bounds[0] > bounds[1]:
                raise ModelError(f"{where}: limit lower {bounds[0]:g} {unit} is above upper {bounds[1]:g} {unit}")
