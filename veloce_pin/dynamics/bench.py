"""Benchmarks of the feedforward implementations (``veloce-pin bench``), in ONE run:

* the generated C (strict C99, ``-O2``, no ``-ffast-math``): ``gamma_ff``, ``gamma1_ff``,
  ``gamma2_ff`` (Gamma^2 of eq. (11)), ``gamma3_ff`` (Gamma^2 + rod rotary inertia,
  :mod:`veloce_pin.dynamics.rods`), the friction regressor (eq. (18)) and the full regressor,
  timed by ``codegen/bench.c`` (median ns per call over repeated runs, inputs varying, results
  consumed);
* the CasADi function ``gamma2_ff`` called from Python on one sample (numpy in, DM out);
* the numpy implementation :func:`veloce_pin.dynamics.models.gamma2` on one sample;
* the full closed-chain Pinocchio inverse dynamics
  :func:`veloce_pin.robot.closed_chain.inverse_dynamics_cartesian` on one sample (point-mass forearm);

with the ratios, ``n_instructions`` of every CasADi function and the machine. Speed targets are
checked here, never by timed unit tests. Optionally (``variants``) the C ``gamma2_ff`` of the
other formulations (trig / algebraic IK, with / without CSE) is generated, built and timed too.
"""

from __future__ import annotations

import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from veloce_pin.dynamics import codegen, models, regressors, rods, symbolic
from veloce_pin.exceptions import CodegenError
from veloce_pin.params import VeloceParams, default_params

__all__ = ["machine_info", "run_c_bench", "run_benchmarks", "format_text", "format_markdown"]


def machine_info() -> dict:
    """Platform, CPU model (/proc/cpuinfo), core count, compiler and library versions."""
    cpu = platform.processor() or "unknown"
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.lower().startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        gcc = subprocess.run([codegen.compiler(), "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    except (RuntimeError, OSError, IndexError):
        gcc = None
    import casadi
    info = {"platform": platform.platform(), "machine": platform.machine(), "cpu_model": cpu,
            "cpu_count": os.cpu_count(), "gcc": gcc, "cflags": " ".join(codegen.STRICT_CFLAGS),
            "python": sys.version.split()[0], "numpy": np.__version__, "casadi": casadi.__version__}
    try:
        import pinocchio
        info["pinocchio"] = pinocchio.__version__
    except ImportError:
        info["pinocchio"] = None
    return info


def _median_us(fn, samples, repeats: int) -> float:
    """Median over ``repeats`` of the mean time per call [us] of ``fn`` over ``samples``."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for s in samples:
            fn(*s)
        times.append((time.perf_counter() - t0) / len(samples) * 1e6)
    return float(statistics.median(times))


def run_c_bench(src_dir: str | os.PathLike, build_dir: str | os.PathLike, repeats: int = 201,
                samples: int = 1024) -> dict:
    """Build ``bench.c`` of ``src_dir`` with the strict flags and run it; returns its JSON."""
    exe = codegen.compile_program(src_dir, Path(src_dir) / "bench.c", Path(build_dir) / "bench")
    r = subprocess.run([str(exe), str(repeats), str(samples)], capture_output=True, text=True, timeout=600)
    if r.returncode != 0:
        raise CodegenError(f"C benchmark failed ({r.returncode}): {r.stderr.strip()}")
    return json.loads(r.stdout)


def run_benchmarks(p: VeloceParams | None = None, *, repeats: int = 201, samples: int = 1024,
                   python_repeats: int = 15, python_samples: int = 100, pinocchio_samples: int = 20,
                   variants: bool = False) -> dict:
    """All the figures of the module docstring as one dict (JSON-ready; times in ns or us as named)."""
    p = default_params() if p is None else p
    res: dict = {"machine": machine_info()}
    with tempfile.TemporaryDirectory(prefix="veloce_bench_") as tmp:
        gen = codegen.generate(Path(tmp) / "src", p)
        c = run_c_bench(gen.out_dir, tmp, repeats, samples)
        res.update({k: v for k, v in c.items() if k.startswith("c_")})
        res["c_samples"], res["c_repeats"] = c["samples"], c["repeats"]
        if variants:
            res["c_gamma2_ff_variants_ns"] = {}
            for form in symbolic.FORMULATIONS:
                for cse in (True, False):
                    name = f"{form}{'+cse' if cse else ''}"
                    d = Path(tmp) / name.replace("+", "_")
                    codegen.generate(d / "src", p, formulation=form, cse=cse)
                    res["c_gamma2_ff_variants_ns"][name] = run_c_bench(d / "src", d, repeats, samples)["c_gamma2_ff_ns"]
    X, Xd, Xdd = regressors.exciting_samples(p, max(python_samples, pinocchio_samples), seed=123)
    py = list(zip(X[:python_samples], Xd[:python_samples], Xdd[:python_samples]))
    model = symbolic.build_model(p)
    f = model.gamma2_ff
    res["python_casadi_us"] = _median_us(lambda a, b, c_: f(a, b, c_), py, python_repeats)
    res["numpy_us"] = _median_us(lambda a, b, c_: models.gamma2(p, a, b, c_), py, python_repeats)
    res["pinocchio_full_id_us"] = None
    try:
        from veloce_pin.robot import closed_chain
        robot = closed_chain.load_robot(p, forearm="point-mass")
        ws = closed_chain.make_workspace(robot)
        pin_s = list(zip(X[:pinocchio_samples], Xd[:pinocchio_samples], Xdd[:pinocchio_samples]))
        closed_chain.inverse_dynamics_cartesian(robot, ws, *pin_s[0])  # warm-up (and fail early)
        res["pinocchio_full_id_us"] = _median_us(
            lambda a, b, c_: closed_chain.inverse_dynamics_cartesian(robot, ws, a, b, c_), pin_s,
            max(3, python_repeats // 3))
    except Exception as exc:  # noqa: BLE001 - reported, never fatal: the other figures stay valid
        res["pinocchio_full_id_error"] = f"{type(exc).__name__}: {exc}"
    c2 = res["c_gamma2_ff_ns"]
    res["ratio_python_casadi_over_c_gamma2_ff"] = res["python_casadi_us"] * 1e3 / c2
    res["ratio_numpy_over_c_gamma2_ff"] = res["numpy_us"] * 1e3 / c2
    res["ratio_full_id_over_c_gamma2_ff"] = (None if res["pinocchio_full_id_us"] is None
                                            else res["pinocchio_full_id_us"] * 1e3 / c2)
    res["ratio_full_id_over_c_gamma3_ff"] = (None if res["pinocchio_full_id_us"] is None
                                            else res["pinocchio_full_id_us"] * 1e3 / res["c_gamma3_ff_ns"])
    res["ratio_full_id_over_c_regressor"] = (None if res["pinocchio_full_id_us"] is None
                                            else res["pinocchio_full_id_us"] * 1e3 / res["c_regressor_ns"])
    funcs = dict(model.functions())
    funcs["friction_regressor"] = regressors.friction_regressor_function(p)
    funcs["regressor"] = regressors.regressor_function(p)
    funcs["gamma3_ff"] = rods.gamma3_ff_function(p)
    res["n_instructions"] = symbolic.instruction_counts(funcs)
    res["targets"] = {"c_gamma2_ff_ns_required": 300.0, "c_gamma2_ff_ns_aim": 200.0, "c_regressor_ns": 1000.0,
                      "ratio_full_id_over_c_gamma2_ff_min": 300.0}
    res["targets_met"] = {
        "c_gamma2_ff_le_300ns": c2 <= 300.0,
        "c_gamma2_ff_le_200ns": c2 <= 200.0,
        "c_regressor_le_1us": res["c_regressor_ns"] <= 1000.0,
        "full_id_ge_300x": (None if res["ratio_full_id_over_c_gamma2_ff"] is None
                            else res["ratio_full_id_over_c_gamma2_ff"] >= 300.0),
    }
    return res


def format_text(res: dict) -> str:
    """Human-readable report of :func:`run_benchmarks`."""
    m = res["machine"]
    lines = [f"machine: {m['cpu_model']} ({m['cpu_count']} cores), {m['platform']}",
             f"compiler: {m['gcc']}  [{m['cflags']}]",
             f"C (median ns per call, {res['c_samples']} varying samples x {res['c_repeats']} runs):"]
    for k in ("gamma_ff", "gamma1_ff", "gamma2_ff", "gamma3_ff", "friction_regressor", "regressor"):
        lines.append(f"  {k:<20s} {res[f'c_{k}_ns']:9.1f} ns")
    for k, v in res.get("c_gamma2_ff_variants_ns", {}).items():
        lines.append(f"  gamma2_ff [{k:<14s}] {v:7.1f} ns")
    lines.append(f"CasADi gamma2_ff from Python: {res['python_casadi_us']:9.2f} us  "
                 f"({res['ratio_python_casadi_over_c_gamma2_ff']:.0f} x C)")
    lines.append(f"numpy models.gamma2:          {res['numpy_us']:9.2f} us  "
                 f"({res['ratio_numpy_over_c_gamma2_ff']:.0f} x C)")
    if res["pinocchio_full_id_us"] is None:
        lines.append(f"Pinocchio full closed-chain ID: not available ({res.get('pinocchio_full_id_error')})")
    else:
        lines.append(f"Pinocchio full closed-chain ID: {res['pinocchio_full_id_us']:9.2f} us  "
                     f"({res['ratio_full_id_over_c_gamma2_ff']:.0f} x C gamma2_ff, "
                     f"{res['ratio_full_id_over_c_gamma3_ff']:.0f} x C gamma3_ff)")
    lines.append("n_instructions: " + ", ".join(f"{k} {v}" for k, v in res["n_instructions"].items()))
    lines.append("targets: " + ", ".join(f"{k} {'yes' if v else ('n/a' if v is None else 'NO')}"
                                         for k, v in res["targets_met"].items()))
    return "\n".join(lines)


def format_markdown(res: dict) -> str:
    """``codegen/BENCHMARKS.md``: the measured figures as tables."""
    m = res["machine"]
    rows = [f"| C `{k}` | {res[f'c_{k}_ns']:.1f} ns |" for k in ("gamma_ff", "gamma1_ff", "gamma2_ff",
                                                                     "gamma3_ff", "friction_regressor", "regressor")]
    rows += [f"| C `gamma2_ff`, {k} | {v:.1f} ns |" for k, v in res.get("c_gamma2_ff_variants_ns", {}).items()]
    rows.append(f"| CasADi `gamma2_ff` called from Python | {res['python_casadi_us']:.2f} us |")
    rows.append(f"| numpy `models.gamma2` (one sample) | {res['numpy_us']:.2f} us |")
    pid = res["pinocchio_full_id_us"]
    rows.append(f"| Pinocchio full closed-chain ID (one sample) | {'n/a' if pid is None else f'{pid:.1f} us'} |")
    ratio = res["ratio_full_id_over_c_gamma2_ff"]
    ratio3 = res.get("ratio_full_id_over_c_gamma3_ff")
    ratio_py = res["ratio_python_casadi_over_c_gamma2_ff"]
    met = ", ".join(f"{k}: {'yes' if v else ('n/a' if v is None else 'NO')}" for k, v in res["targets_met"].items())
    instr = "\n".join(f"| `{k}` | {v} |" for k, v in res["n_instructions"].items())
    return f"""# Measured performance (`veloce-pin bench --write-md codegen/BENCHMARKS.md`)

Machine: {m['cpu_model']} ({m['cpu_count']} cores), {m['platform']}; {m['gcc']};
flags `{m['cflags']}` (no `-ffast-math`); CasADi {m['casadi']}, numpy {m['numpy']}, Pinocchio {m['pinocchio']}.
C: median over {res['c_repeats']} runs of the mean time per call over {res['c_samples']} varying
reachable samples, results consumed. Python figures: median per call on one sample.
Timings on a shared machine vary by some 10 %; rerun to compare.

| implementation | time per call |
| --- | --- |
{chr(10).join(rows)}

Ratios: Pinocchio full ID / C `gamma2_ff` = {'n/a' if ratio is None else f'{ratio:.0f}'};
Pinocchio full ID / C `gamma3_ff` = {'n/a' if ratio3 is None else f'{ratio3:.0f}'};
numpy / C = {res['ratio_numpy_over_c_gamma2_ff']:.0f}; CasADi-from-Python / C = {ratio_py:.0f}.
Targets: `gamma2_ff` <= 300 ns (required) / 200 ns (aim), regressor <= 1 us, >= 300 x faster than
the full ID: {met}.

| CasADi function | n_instructions |
| --- | --- |
{instr}
"""
