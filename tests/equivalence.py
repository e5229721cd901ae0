"""Before/after equality of the toolkit's end-to-end outputs (a script, not collected by pytest).

Runs the README's cases through the command line of the package found at ``--root`` (default: this
checkout) and writes their outputs to ``OUT``; ``--compare BASE OUT`` then compares two such folders:

* ``reproduce/results.json`` of ``veloce-pin reproduce``;
* ``diagnose_veloce.json`` (hidden payload + cogging, scenario 1) and ``diagnose_panda.json`` (the
  Panda log in ``../shared/data/panda-gaz2019``, skipped where absent) of ``veloce-pin diagnose --json``;
* ``identify.json`` of ``veloce-pin identify --json`` on the README's exciting-trajectory case;
* ``codegen/`` of ``veloce-pin codegen`` (the generated C, headers and Makefile, byte for byte).

Usage::

    python3 tests/equivalence.py record OUT [--root PATH]      # run the cases with the package at PATH
    python3 tests/equivalence.py compare BASE OUT [--rtol 1e-12] [--renamed OLD=NEW ...]

``compare`` reports, per file, whether it is identical, equal within ``rtol`` (open-loop numbers), or
different (with the largest relative difference and its JSON path). Wall-clock keys (``*wall*``,
``*_s`` timings of the run itself) are ignored. ``--renamed OLD=NEW`` replaces a module path OLD by NEW in
BASE's text before comparing (reports and generated headers name the module that wrote them; a moved module
changes that text and nothing else): each replacement used is listed.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
PANDA = HERE.parent.parent / "shared" / "data" / "panda-gaz2019"
IGNORED_KEYS = ("wall", "elapsed", "real_time", "runtime", "seconds_per", "_us", "_ns", "time_s", "duration_wall", "out_dir", "path",
                "log", "figure", "files")

HIDDEN_PLANT = ("payload_kg: 0.3\nripple: {amplitude: [0.0, 0.3, 0.0, 0.0], period: [0.12566, 0.12566, 0.12566, 0.12566]}\n"
                "noise: {torque_std: 0.03, seed: 3}\n")
HEAVY_PLANT = """payload_kg: 0.15
parameters: {inertia: {plate_upper_mass_kg: 0.25, plate_lower_mass_kg: 0.25}}
friction: {coulomb: [0.3925, 1.1543, 0.0759, 0.9235], viscous: [0.1557, 0.2928, 0.3060, 0.4250], offset: [0.2354, -0.7584, 0.4152, -0.7658]}
noise: {torque_std: 0.05, seed: 1}
"""


def _cli(root: Path, out: Path, *args: str, stdout: Path | None = None) -> None:
    env = dict(os.environ, PYTHONPATH=str(root), MPLBACKEND="Agg")
    cmd = [sys.executable, "-c", "import sys\nfrom veloce_pin.cli import main\nsys.exit(main())", *args]
    t0 = time.perf_counter()
    res = subprocess.run(cmd, cwd=out, env=env, capture_output=True, text=True)
    if res.returncode != 0:
        raise SystemExit(f"{' '.join(args)} failed ({res.returncode}):\n{res.stderr[-3000:]}")
    if stdout is not None:
        stdout.write_text(res.stdout)
    print(f"  {' '.join(args[:2])}: {time.perf_counter() - t0:.1f} s", flush=True)


def record(out: Path, root: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    print(f"recording with the package at {root} into {out}")
    (out / "hidden.yaml").write_text(HIDDEN_PLANT)
    (out / "heavy_plant.yaml").write_text(HEAVY_PLANT)
    _cli(root, out, "codegen", "--out", "codegen")
    _cli(root, out, "simulate", "--scenario", "1", "--plant", "hidden.yaml", "--out", "hidden_log.csv")
    _cli(root, out, "diagnose", "hidden_log.csv", "--model", "consistent", "--json", stdout=out / "diagnose_veloce.json")
    if PANDA.is_dir():
        _cli(root, out, "diagnose", str(PANDA), "--urdf", "panda_description/urdf/panda.urdf", "--lock",
             "panda_finger_joint1", "panda_finger_joint2", "--json", stdout=out / "diagnose_panda.json")
    _cli(root, out, "excite", "--out", "traj.csv", "--json", stdout=out / "excite.json")
    _cli(root, out, "simulate", "--trajectory", "traj.csv", "--controller", "pdff", "--plant", "heavy_plant.yaml",
         "--out", "excite_log.csv")
    _cli(root, out, "simulate", "--scenario", "1", "--controller", "pdff", "--plant", "heavy_plant.yaml",
         "--out", "val_log.csv")
    _cli(root, out, "identify", "excite_log.csv", "--method", "physical-iv", "--validate", "val_log.csv", "--json",
         stdout=out / "identify.json")
    _cli(root, out, "reproduce", "--out", "reproduce", "--quiet")


def _ignored(key: str) -> bool:
    return any(s in key for s in IGNORED_KEYS)


def _diff(a, b, path: str, rtol: float, worst: list) -> bool:
    """True when a == b within rtol (numbers) or exactly (everything else); worst collects the largest gap."""
    if isinstance(a, dict) and isinstance(b, dict):
        if set(a) != set(b):
            worst.append((math.inf, f"{path}: keys differ {sorted(set(a) ^ set(b))}"))
            return False
        return all([_diff(a[k], b[k], f"{path}.{k}", rtol, worst) for k in a if not _ignored(k)])
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            worst.append((math.inf, f"{path}: lengths {len(a)} != {len(b)}"))
            return False
        return all([_diff(x, y, f"{path}[{i}]", rtol, worst) for i, (x, y) in enumerate(zip(a, b, strict=True))])
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        if a == b or (math.isnan(a) and math.isnan(b)):
            return True
        rel = abs(a - b) / max(abs(a), abs(b), 1e-300)
        worst.append((rel, f"{path}: {a!r} vs {b!r}"))
        return rel <= rtol
    if a != b:
        worst.append((math.inf, f"{path}: {a!r} vs {b!r}"))
        return False
    return True


def _renamed(text: str, renames: list[tuple[str, str]], used: set) -> str:
    for old, new in renames:
        # whole dotted names only: "veloce_pin.codegen" must not match inside "veloce_pin.codegenX"
        pattern = re.escape(old) + r"(?![\w])"
        if re.search(pattern, text):
            used.add(f"{old}={new}")
            text = re.sub(pattern, new, text)
    return text


def compare(base: Path, out: Path, rtol: float, renames: list[tuple[str, str]] = ()) -> int:
    bad = 0
    used: set = set()
    pairs = [("reproduce/results.json", "json"), ("diagnose_veloce.json", "json"), ("diagnose_panda.json", "json"),
             ("identify.json", "json"), ("excite.json", "json")]
    # the generated C, byte for byte (codegen's README names the generator's module: documentation, not code)
    pairs += [(str(p.relative_to(base)), "bytes") for p in sorted((base / "codegen").rglob("*"))
              if p.is_file() and p.suffix in (".c", ".h") or p.name == "Makefile"]
    for rel, kind in pairs:
        fa, fb = base / rel, out / rel
        if not fa.exists() and not fb.exists():
            print(f"  {rel}: absent in both (skipped)")
            continue
        if not fa.exists() or not fb.exists():
            print(f"  {rel}: MISSING in {'base' if not fa.exists() else 'out'}")
            bad += 1
            continue
        if fa.read_bytes() == fb.read_bytes():
            print(f"  {rel}: identical")
            continue
        base_text = _renamed(fa.read_text(), list(renames), used)
        if base_text == fb.read_text():
            print(f"  {rel}: identical after the module renames")
            continue
        if kind == "bytes":
            print(f"  {rel}: DIFFERENT bytes")
            bad += 1
            continue
        worst: list = []
        ok = _diff(json.loads(base_text), json.loads(fb.read_text()), rel, rtol, worst)
        worst.sort(key=lambda w: -w[0])
        head = "; ".join(w[1] for w in worst[:3])
        n_diff = sum(1 for w in worst if w[0] > 0)
        if ok:
            print(f"  {rel}: equal within rtol {rtol:g} ({n_diff} numbers differ, worst {worst[0][0] if worst else 0:.2e})")
        else:
            bad += 1
            n_out = sum(1 for w in worst if w[0] > rtol)
            print(f"  {rel}: DIFFERENT ({n_out} values beyond rtol; largest: {head})")
    for r in sorted(used):
        print(f"  renamed in the base's text: {r}")
    print("equivalent" if bad == 0 else f"{bad} file(s) differ")
    return 0 if bad == 0 else 1


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("record")
    r.add_argument("out", type=Path)
    r.add_argument("--root", type=Path, default=HERE.parent)
    c = sub.add_parser("compare")
    c.add_argument("base", type=Path)
    c.add_argument("out", type=Path)
    c.add_argument("--rtol", type=float, default=1e-12)
    c.add_argument("--renamed", nargs="*", default=[], metavar="OLD=NEW", help="module paths renamed since BASE")
    a = ap.parse_args()
    if a.cmd == "record":
        record(a.out.resolve(), a.root.resolve())
        return 0
    renames = []
    for r in a.renamed:
        old, sep, new = r.partition("=")
        if not sep or not old or not new:
            ap.error(f"--renamed {r!r}: expected OLD=NEW")
        renames.append((old, new))
    return compare(a.base, a.out, a.rtol, renames)


if __name__ == "__main__":
    sys.exit(main())
