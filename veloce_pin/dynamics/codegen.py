"""C export of the feedforward models and the identification regressors (``veloce-pin codegen``).

:func:`generate` writes, into one directory (the committed copy is ``codegen/``):

* ``veloce_pin_casadi.c`` / ``.h``: CasADi ``CodeGenerator`` output (``with_header``,
  ``casadi_real = double``, ``casadi_int = int``, no export macros) of the SX functions of
  :mod:`veloce_pin.dynamics.symbolic` and :mod:`veloce_pin.dynamics.regressors`, with CSE applied. One mechanical,
  deterministic patch: the generated entry points do not use their ``iw``/``w``/``mem`` work
  arguments, which ``-Wextra -Werror`` rejects, so ``(void)`` casts are inserted (:func:`_patch`);
* ``veloce_pin.h`` / ``veloce_pin.c``: the stable C API (``veloce_gamma2_ff(X, Xd, Xdd, tau)``,
  ``veloce_gamma3_ff`` of :mod:`veloce_pin.dynamics.rods` (uniform rods), ...)
  that wraps them with stack work arrays of fixed, generation-time size: no malloc, no mutable
  global state (only ``static const`` tables), so the functions are reentrant and thread safe;
* ``Makefile``, ``README.md`` (embedding: signatures, units, input ranges, threads), ``example.c``
  and ``bench.c`` (the timing harness of ``veloce-pin bench``).

The robot parameters are baked in as constants (default: :func:`veloce_pin.params.default_params`);
regenerate for another robot with ``veloce-pin codegen --params FILE --out DIR``. The output is a
pure function of (parameters, convention, formulation, CasADi version): byte-identical on re-runs,
which ``tests/test_codegen.py`` checks against the committed ``codegen/``.
"""

from __future__ import annotations

import ctypes
import os
import re
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from veloce_pin import files
from veloce_pin.dynamics.models import check_convention
from veloce_pin.dynamics.regressors import (
    N_THETA,
    THETA,
    base_parameters,
    friction_regressor_function,
    regressor_function,
    theta_from_params,
)
from veloce_pin.dynamics.rods import gamma3_ff_function
from veloce_pin.dynamics.symbolic import FORMULATIONS, feedforward_functions
from veloce_pin.exceptions import ArgumentError, CodegenError
from veloce_pin.params import VeloceParams, default_params
from veloce_pin.robot import kinematics

__all__ = ["STRICT_CFLAGS", "GeneratedCode", "casadi_functions", "generate", "compiler", "compile_shared",
           "compile_program", "CLibrary", "committed_dir"]

#: The strict C99 flags; every build of the generated code uses them (tests, benchmark, Makefile).
STRICT_CFLAGS: tuple[str, ...] = ("-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-pedantic")
CASADI_BASENAME = "veloce_pin_casadi"

#: support files a user's folder may already hold with their own content: kept, never overwritten
USER_FILES = ("README.md", "Makefile", ".gitignore")
CG_PREFIX = "vpcg_"  # names of the CasADi-level functions (internal)
SOURCES = (f"{CASADI_BASENAME}.c", "veloce_pin.c")

# (public C name, CasADi function key, input names, output name, output length, description)
_API = (
    ("veloce_gamma_ff", "gamma_ff", ("X", "Xd", "Xdd"), "tau", 4,
     "Gamma of eq. (7) (simplified model, Cartesian form of eq. (6)) [N m]"),
    ("veloce_gamma1_ff", "gamma1_ff", ("X", "Xd", "Xdd"), "tau", 4,
     "Gamma^1 of eq. (9): Gamma + J q'' + B q' (actuator inertia and damping) [N m]"),
    ("veloce_gamma2_ff", "gamma2_ff", ("X", "Xd", "Xdd"), "tau", 4,
     "Gamma^2 of eq. (11): Gamma^1 + f_c sign(q') + f_v q' + d (friction of eq. (10)) [N m]"),
    ("veloce_gamma3_ff", "gamma3_ff", ("X", "Xd", "Xdd"), "tau", 4,
     "Gamma^3: Gamma^2 + the rotary inertia of uniform forearm rods (m L^2/12, beyond assumption 2) [N m]"),
    ("veloce_friction_regressor", "friction_regressor", ("X", "Xd"), "A", 12,
     "friction regressor of eq. (18), row-major 4 x 3: A[3 j + c], columns sign(q'_j), q'_j [rad/s], 1"),
    ("veloce_regressor", "regressor", ("X", "Xd", "Xdd"), "Y", 4 * N_THETA,
     f"full regressor of Gamma^2, row-major 4 x {N_THETA}: tau_j = sum_c Y[{N_THETA} j + c] theta_c"),
)
_IN_DOC = {"X": "X[4]    pose [x m, y m, z m, alpha rad] (upper plate half centre, tool angle)",
           "Xd": "Xd[4]   velocity [m/s, m/s, m/s, rad/s]",
           "Xdd": "Xdd[4]  acceleration [m/s^2, m/s^2, m/s^2, rad/s^2]"}


@dataclass(frozen=True)
class GeneratedCode:
    """Result of :func:`generate`: directory, file names written, and sizes of the functions."""

    out_dir: Path
    files: tuple[str, ...]
    n_instructions: dict
    work_sizes: dict


def casadi_functions(p: VeloceParams, convention: str = "consistent", formulation: str = "algebraic",
                     cse: bool = True) -> dict[str, ca.Function]:
    """The CasADi functions exported to C (keys as in the C API), C output layouts (row-major)."""
    ff = feedforward_functions(p, convention, formulation=formulation, cse=cse)
    funcs = dict(ff)
    funcs["gamma3_ff"] = gamma3_ff_function(p, convention, "uniform-rod", formulation=formulation, cse=cse)
    funcs["friction_regressor"] = friction_regressor_function(p, formulation=formulation, cse=cse, row_major=True)
    funcs["regressor"] = regressor_function(p, formulation=formulation, cse=cse, row_major=True)
    return funcs


def _patch(src: str, n_functions: int) -> str:
    """Insert ``(void)`` casts for the unused work arguments of the generated functions (-Wextra).

    Raises :class:`CodegenError` when the generated code does not have the expected shape (another CasADi
    version), rather than emitting code that might not compile.
    """
    src, n1 = re.subn(r"(static int casadi_f\d+\(const casadi_real\*\* arg, casadi_real\*\* res, casadi_int\* iw, "
                      r"casadi_real\* w, int mem\) \{\n)", r"\1  (void)iw; (void)w; (void)mem;\n", src)
    src, n2 = re.subn(r"(void \w+_release\(int mem\) \{\n)", r"\1  (void)mem;\n", src)
    if n1 != n_functions or n2 != n_functions:
        raise CodegenError(f"CasADi {ca.__version__} generated code of an unexpected shape ({n1} function bodies and "
                           f"{n2} release functions patched, {n_functions} expected); update codegen._patch")
    return src


def _c_double(v: float) -> str:
    return repr(float(v)) if np.isfinite(v) else "0.0"


def generate(out_dir: str | os.PathLike, p: VeloceParams | None = None, *, convention: str = "consistent",
             formulation: str = "algebraic", cse: bool = True, include_support: bool = True,
             force: bool = False) -> GeneratedCode:
    """Write the C sources for ``p`` (default parameters) into ``out_dir`` (created if needed).

    The files are written as one set (:func:`veloce_pin.files.output_folder`: an interrupted run leaves
    the previous sources or nothing new). A non-empty folder veloce-pin did not create is refused unless
    ``force``; then its other files are kept and its own ``README.md``, ``Makefile`` and ``.gitignore``
    are never overwritten (:data:`USER_FILES`). ``include_support`` also writes the Makefile, README.md,
    example.c and bench.c. Returns the file names and the CasADi sizes.
    """
    p = default_params() if p is None else p
    check_convention(convention)
    if formulation not in FORMULATIONS:
        raise ArgumentError(f"unknown formulation {formulation!r}; use one of {FORMULATIONS}")
    out = Path(out_dir)
    files.check_output_folder(out, force=force, kind="codegen")
    funcs = casadi_functions(p, convention, formulation, cse)
    texts: dict[str, str] = {}
    with tempfile.TemporaryDirectory(prefix="veloce_cg_") as tmp:
        cg = ca.CodeGenerator(f"{CASADI_BASENAME}.c", {
            "with_header": True, "casadi_real": "double", "casadi_int": "int", "with_export": False,
            "verbose": False, "mex": False, "main": False, "with_mem": False, "prefix": "veloce_cg"})
        renamed = {}
        # gamma3_ff last: the CasADi-level names (casadi_f0..f4) of the other functions stay as they were
        for key in ("gamma_ff", "gamma1_ff", "gamma2_ff", "friction_regressor", "regressor", "gamma3_ff"):
            f = funcs[key]
            g = ca.Function(CG_PREFIX + key, f.sx_in(), f.call(f.sx_in()), f.name_in(), f.name_out(), {"cse": cse})
            renamed[key] = g
            cg.add(g)
        cg.generate(tmp + os.sep)
        for ext in (".c", ".h"):
            with open(os.path.join(tmp, CASADI_BASENAME + ext)) as fh:
                texts[CASADI_BASENAME + ext] = _patch(fh.read(), len(renamed)) if ext == ".c" else fh.read()
    sizes = {k: {"sz_arg": int(f.sz_arg()), "sz_res": int(f.sz_res()), "sz_iw": int(f.sz_iw()), "sz_w": int(f.sz_w())}
             for k, f in renamed.items()}
    ninstr = {k: int(f.n_instructions()) for k, f in renamed.items()}
    texts["veloce_pin.h"] = _header(p, convention, formulation)
    texts["veloce_pin.c"] = _wrapper(p, convention, sizes)
    if include_support:
        texts["Makefile"] = _MAKEFILE
        texts["README.md"] = _readme(p, convention, formulation, ninstr, base_parameters(p))
        texts["example.c"] = _EXAMPLE_C
        texts["bench.c"] = _BENCH_C
        texts[".gitignore"] = "# build products of the Makefile\n*.o\n*.a\n*.so\nexample\nexample_asan\nbench\n"
    with files.output_folder(out, force=force, keep_existing=USER_FILES, kind="codegen") as stage:
        for name, text in texts.items():
            files.write_text(Path(stage) / name, text)
    return GeneratedCode(out_dir=out, files=tuple(sorted(texts)), n_instructions=ninstr, work_sizes=sizes)


# ---------------------------------------------------------------------------------------------
# the C API (header + wrapper)
# ---------------------------------------------------------------------------------------------
def _signature(cname: str, ins: tuple[str, ...], out: str, n_out: int) -> str:
    args = ", ".join(f"const double {i}[4]" for i in ins)
    return f"int {cname}({args}, double {out}[{n_out}])"


def _header(p: VeloceParams, convention: str, formulation: str) -> str:
    home = kinematics.home_pose(p)
    lines = [
        "/* veloce_pin.h: C API of the VELOCE feedforward models and identification regressors.",
        " * Generated by `veloce-pin codegen` (veloce_pin.dynamics.codegen); do not edit, regenerate instead.",
        " * Saied et al., IROS 2018: Gamma of eq. (7), Gamma^1 of eq. (9), Gamma^2 of eq. (11),",
        " * friction regressor of eq. (18), full regressor tau = Y theta; Gamma^3 = Gamma^2 + rod rotary",
        " * inertia (veloce_pin.dynamics.rods, uniform forearm rods).",
        " *",
        f" * Robot parameters are BAKED IN as constants (parameter set: {p.origin}; J convention:",
        f" * {convention}; IK formulation: {formulation}). Regenerate for another robot:",
        " *   veloce-pin codegen --params my_robot.yaml --out DIR",
        " *",
        " * All functions: closed form (no iteration, no loop over data), no malloc, no mutable global",
        " * state; reentrant and thread safe (each call works on its own stack). Inputs are read only.",
        " * Return: VELOCE_OK, or VELOCE_ERR_NONFINITE (an input is NaN or infinite, checked first: the",
        " * outputs then hold NaN; or a non-finite output: singular pose), or VELOCE_ERR_UNREACHABLE (a",
        " * forearm cannot reach the plate: the outputs then hold NaN).",
        " */",
        "#ifndef VELOCE_PIN_H",
        "#define VELOCE_PIN_H",
        "",
        "#ifdef __cplusplus",
        'extern "C" {',
        "#endif",
        "",
        "#define VELOCE_OK 0",
        "#define VELOCE_ERR_UNREACHABLE 1",
        "#define VELOCE_ERR_NONFINITE 2",
        "",
        "/* Number of parameters in theta (full regressor columns). */",
        f"#define VELOCE_N_THETA {N_THETA}",
        f'#define VELOCE_CONVENTION "{convention}"',
        f'#define VELOCE_FORMULATION "{formulation}"',
        "/* A well-conditioned pose in the middle of the workspace [m, m, m, rad] (kinematics.home_pose). */",
        "#define VELOCE_HOME_POSE_INIT {" + ", ".join(_c_double(v) for v in home) + "}",
        "",
    ]
    for cname, _, ins, out, n_out, doc in _API:
        lines.append(f"/* {doc}.")
        for i in ins:
            lines.append(f" *   {_IN_DOC[i]}")
        lines.append(f" *   {out}[{n_out}]  output */")
        lines.append(_signature(cname, ins, out, n_out) + ";")
        lines.append("")
    lines += [
        "/* theta (VELOCE_N_THETA values, SI units) of the baked-in parameters, in the regressor's",
        " * column order, for the baked-in J convention; and the name / unit of column i (NULL if",
        " * i is out of range). */",
        "void veloce_theta_default(double theta[VELOCE_N_THETA]);",
        "const char *veloce_theta_name(int i);",
        "const char *veloce_theta_unit(int i);",
        "",
        "#ifdef __cplusplus",
        "}",
        "#endif",
        "",
        "#endif /* VELOCE_PIN_H */",
        "",
    ]
    return "\n".join(lines)


def _wrapper(p: VeloceParams, convention: str, sizes: dict) -> str:
    theta = theta_from_params(p, convention)
    lines = [
        "/* veloce_pin.c: stable C API over the CasADi-generated code (veloce_pin_casadi.c).",
        " * Generated by `veloce-pin codegen`; do not edit. Work arrays are fixed-size stack arrays",
        " * (sizes known at generation time): no malloc, no mutable global state. */",
        "#include <math.h>",
        "#include <stddef.h>",
        '#include "veloce_pin.h"',
        f'#include "{CASADI_BASENAME}.h"',
        "",
        "static int veloce_status(const double reach[4], const double *out, int n) {",
        "  int i;",
        "  if (!(reach[0] >= 0.0 && reach[1] >= 0.0 && reach[2] >= 0.0 && reach[3] >= 0.0)) "
        "return VELOCE_ERR_UNREACHABLE;",
        "  for (i = 0; i < n; ++i) {",
        "    if (!isfinite(out[i])) return VELOCE_ERR_NONFINITE;",
        "  }",
        "  return VELOCE_OK;",
        "}",
        "",
        "/* 1 if the n values are all finite; else 0, and out[0..n_out) is filled with NaN. */",
        "static int veloce_inputs_finite(const double *x, int n, double *out, int n_out) {",
        "  int i;",
        "  for (i = 0; i < n; ++i) {",
        "    if (!isfinite(x[i])) {",
        "      for (i = 0; i < n_out; ++i) out[i] = NAN;",
        "      return 0;",
        "    }",
        "  }",
        "  return 1;",
        "}",
        "",
    ]
    for cname, key, ins, out, n_out, _ in _API:
        sz = sizes[key]
        lines.append(_signature(cname, ins, out, n_out) + " {")
        lines.append(f"  const double *arg[{max(sz['sz_arg'], len(ins))}];")
        lines.append(f"  double *res[{max(sz['sz_res'], 2)}];")
        lines.append(f"  int iw[{sz['sz_iw']}];" if sz["sz_iw"] > 0 else "  int *iw = NULL;")
        lines.append(f"  double w[{sz['sz_w']}];" if sz["sz_w"] > 0 else "  double *w = NULL;")
        lines.append("  double reach[4];")
        for i in ins:
            lines.append(f"  if (!veloce_inputs_finite({i}, 4, {out}, {n_out})) return VELOCE_ERR_NONFINITE;")
        for j, i in enumerate(ins):
            lines.append(f"  arg[{j}] = {i};")
        lines.append(f"  res[0] = {out};")
        lines.append("  res[1] = reach;")
        lines.append(f"  (void){CG_PREFIX}{key}(arg, res, iw, w, 0);")
        lines.append(f"  return veloce_status(reach, {out}, {n_out});")
        lines.append("}")
        lines.append("")
    lines.append("static const double veloce_theta_values[VELOCE_N_THETA] = {")
    for (name, unit, _), v in zip(THETA, theta):
        lines.append(f"  {_c_double(v)}, /* {name} [{unit}] */")
    lines.append("};")
    lines += [
        "",
        "void veloce_theta_default(double theta[VELOCE_N_THETA]) {",
        "  int i;",
        "  for (i = 0; i < VELOCE_N_THETA; ++i) theta[i] = veloce_theta_values[i];",
        "}",
        "",
    ]
    # name / unit tables as switches: string literals only (a pointer table would be relocated data)
    for fn, idx in (("veloce_theta_name", 0), ("veloce_theta_unit", 1)):
        lines.append(f"const char *{fn}(int i) {{")
        lines.append("  switch (i) {")
        for i, t in enumerate(THETA):
            lines.append(f'    case {i}: return "{t[idx]}";')
        lines.append("    default: return NULL;")
        lines.append("  }")
        lines.append("}")
        lines.append("")
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------
# support files
# ---------------------------------------------------------------------------------------------
_MAKEFILE = """\
# Build the VELOCE generated code (strict C99, no -ffast-math). Generated by `veloce-pin codegen`.
CC ?= gcc
CFLAGS ?= -std=c99 -O2 -Wall -Wextra -Werror -pedantic
LDLIBS = -lm
SRC = veloce_pin.c veloce_pin_casadi.c
OBJ = $(SRC:.c=.o)

all: libveloce_pin.a libveloce_pin.so example bench

%.o: %.c veloce_pin.h veloce_pin_casadi.h
\t$(CC) $(CFLAGS) -fPIC -c $< -o $@

libveloce_pin.a: $(OBJ)
\tar rcs $@ $(OBJ)

libveloce_pin.so: $(OBJ)
\t$(CC) -shared -o $@ $(OBJ) $(LDLIBS)

example: example.c libveloce_pin.a
\t$(CC) $(CFLAGS) -o $@ example.c libveloce_pin.a $(LDLIBS)

bench: bench.c libveloce_pin.a
\t$(CC) $(CFLAGS) -o $@ bench.c libveloce_pin.a $(LDLIBS)

# Sanitizer build of the example (address + undefined behaviour).
asan: example.c $(SRC)
\t$(CC) $(CFLAGS) -g -fsanitize=address,undefined -fno-sanitize-recover=all -o example_asan example.c $(SRC) $(LDLIBS)

clean:
\trm -f $(OBJ) libveloce_pin.a libveloce_pin.so example bench example_asan

.PHONY: all clean asan
"""

_EXAMPLE_C = r"""/* example.c: call the VELOCE feedforward and check tau = Y theta. Build: make example */
#include <math.h>
#include <stdio.h>
#include "veloce_pin.h"

int main(void) {
  const double X[4] = VELOCE_HOME_POSE_INIT;          /* m, m, m, rad */
  const double Xd[4] = {0.3, -0.2, 0.5, 1.0};         /* m/s, m/s, m/s, rad/s */
  const double Xdd[4] = {2.0, 1.0, -5.0, 10.0};       /* m/s^2, ..., rad/s^2 */
  double tau[4], tau2[4], A[12], Y[4 * VELOCE_N_THETA], theta[VELOCE_N_THETA];
  double err = 0.0;
  int i, j, rc;

  rc = veloce_gamma_ff(X, Xd, Xdd, tau);
  printf("gamma_ff  (eq. 7)  rc=%d tau = [% .6f % .6f % .6f % .6f] N m\n", rc, tau[0], tau[1], tau[2], tau[3]);
  rc = veloce_gamma1_ff(X, Xd, Xdd, tau);
  printf("gamma1_ff (eq. 9)  rc=%d tau = [% .6f % .6f % .6f % .6f] N m\n", rc, tau[0], tau[1], tau[2], tau[3]);
  rc = veloce_gamma2_ff(X, Xd, Xdd, tau2);
  printf("gamma2_ff (eq. 11) rc=%d tau = [% .6f % .6f % .6f % .6f] N m\n", rc, tau2[0], tau2[1], tau2[2], tau2[3]);
  if (rc != VELOCE_OK) return 1;
  rc = veloce_gamma3_ff(X, Xd, Xdd, tau);
  printf("gamma3_ff (rods)   rc=%d tau = [% .6f % .6f % .6f % .6f] N m\n", rc, tau[0], tau[1], tau[2], tau[3]);
  if (rc != VELOCE_OK) return 1;

  rc = veloce_friction_regressor(X, Xd, A);
  printf("friction regressor (eq. 18) rc=%d, joint 1: [sign %.0f, qd %.6f rad/s, %.0f]\n", rc, A[0], A[1], A[2]);

  rc = veloce_regressor(X, Xd, Xdd, Y);
  veloce_theta_default(theta);
  for (i = 0; i < 4; ++i) {
    double t = 0.0;
    for (j = 0; j < VELOCE_N_THETA; ++j) t += Y[i * VELOCE_N_THETA + j] * theta[j];
    if (fabs(t - tau2[i]) > err) err = fabs(t - tau2[i]);
  }
  printf("regressor rc=%d: max |Y theta - gamma2_ff| = %.3g N m (%s = %g %s ...)\n", rc, err,
         veloce_theta_name(0), theta[0], veloce_theta_unit(0));

  {
    const double far[4] = {0.0, 0.0, -5.0, 0.0}; /* 5 m below the base: unreachable */
    rc = veloce_gamma2_ff(far, Xd, Xdd, tau);
    printf("unreachable pose: rc=%d (VELOCE_ERR_UNREACHABLE=%d)\n", rc, VELOCE_ERR_UNREACHABLE);
  }
  return err < 1e-9 ? 0 : 1;
}
"""

_BENCH_C = r"""/* bench.c: time every generated function (median ns per call over repeated runs).
 * Inputs vary (a table of N reachable samples around the home pose, built with a fixed-seed LCG),
 * results are consumed (summed into a volatile sink). Output: one JSON object on stdout.
 * Usage: ./bench [repeats] [samples]      Build: make bench (strict C99, -O2, no -ffast-math). */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "veloce_pin.h"

#define MAX_SAMPLES 4096

static double in_X[MAX_SAMPLES][4], in_Xd[MAX_SAMPLES][4], in_Xdd[MAX_SAMPLES][4];
static double out_Y[4 * VELOCE_N_THETA];
static volatile double sink;

static unsigned long long lcg_state = 88172645463325252ULL;
static double uniform(void) { /* in [-1, 1) */
  lcg_state = lcg_state * 6364136223846793005ULL + 1442695040888963407ULL;
  return (double)(lcg_state >> 11) / 4503599627370496.0 - 1.0;
}

static double now_ns(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static int cmp(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static double median(double *v, int n) {
  qsort(v, (size_t)n, sizeof(double), cmp);
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

typedef int (*ff_fn)(const double *, const double *, const double *, double *);

static double time_ff(ff_fn f, int reps, int n) {
  static double t[1001];
  double tau[4];
  int r, k;
  for (r = 0; r < reps; ++r) {
    double acc = 0.0, t0 = now_ns();
    for (k = 0; k < n; ++k) {
      f(in_X[k], in_Xd[k], in_Xdd[k], tau);
      acc += tau[0] + tau[3];
    }
    t[r] = (now_ns() - t0) / n;
    sink += acc;
  }
  return median(t, reps);
}

static double time_reg(int reps, int n) {
  static double t[1001];
  int r, k;
  for (r = 0; r < reps; ++r) {
    double acc = 0.0, t0 = now_ns();
    for (k = 0; k < n; ++k) {
      veloce_regressor(in_X[k], in_Xd[k], in_Xdd[k], out_Y);
      acc += out_Y[k % (4 * VELOCE_N_THETA)];
    }
    t[r] = (now_ns() - t0) / n;
    sink += acc;
  }
  return median(t, reps);
}

static double time_fric(int reps, int n) {
  static double t[1001];
  double A[12];
  int r, k;
  for (r = 0; r < reps; ++r) {
    double acc = 0.0, t0 = now_ns();
    for (k = 0; k < n; ++k) {
      veloce_friction_regressor(in_X[k], in_Xd[k], A);
      acc += A[1] + A[10];
    }
    t[r] = (now_ns() - t0) / n;
    sink += acc;
  }
  return median(t, reps);
}

int main(int argc, char **argv) {
  const double home[4] = VELOCE_HOME_POSE_INIT;
  int reps = argc > 1 ? atoi(argv[1]) : 201;
  int n = argc > 2 ? atoi(argv[2]) : 1024;
  int k = 0, tries = 0, j;
  double tau[4];
  if (reps < 1 || reps > 1001 || n < 1 || n > MAX_SAMPLES) {
    fprintf(stderr, "bench: repeats must be in 1..1001 and samples in 1..%d\n", MAX_SAMPLES);
    return 2;
  }
  while (k < n && tries < 100 * n) { /* X: +-0.05 m, +-0.3 rad; Xd ~ 1 m/s; Xdd ~ 10 m/s^2 */
    ++tries;
    for (j = 0; j < 4; ++j) {
      in_X[k][j] = home[j] + (j < 3 ? 0.05 : 0.3) * uniform();
      in_Xd[k][j] = uniform();
      in_Xdd[k][j] = 10.0 * uniform();
    }
    if (veloce_gamma2_ff(in_X[k], in_Xd[k], in_Xdd[k], tau) == VELOCE_OK) ++k;
  }
  if (k < n) {
    fprintf(stderr, "bench: could not draw %d reachable samples\n", n);
    return 1;
  }
  time_ff(veloce_gamma2_ff, reps < 20 ? reps : 20, n); /* warm-up */
  printf("{\"samples\": %d, \"repeats\": %d", n, reps);
  printf(", \"c_gamma_ff_ns\": %.2f", time_ff(veloce_gamma_ff, reps, n));
  printf(", \"c_gamma1_ff_ns\": %.2f", time_ff(veloce_gamma1_ff, reps, n));
  printf(", \"c_gamma2_ff_ns\": %.2f", time_ff(veloce_gamma2_ff, reps, n));
  printf(", \"c_gamma3_ff_ns\": %.2f", time_ff(veloce_gamma3_ff, reps, n));
  printf(", \"c_friction_regressor_ns\": %.2f", time_fric(reps, n));
  printf(", \"c_regressor_ns\": %.2f", time_reg(reps, n));
  printf(", \"sink\": %.6g}\n", (double)sink);
  return 0;
}
"""


def _readme(p: VeloceParams, convention: str, formulation: str, ninstr: dict, base) -> str:
    home = kinematics.home_pose(p)
    rows = "\n".join(f"| `{_signature(c, ins, out, n)}` | {doc} |" for c, _, ins, out, n, doc in _API)
    theta_rows = "\n".join(f"| {i} | `{n}` | {u} | {d} |" for i, (n, u, d) in enumerate(THETA))
    instr = "\n".join(f"| `{k}` | {v} |" for k, v in ninstr.items())
    width = p.friction.coulomb_smoothing_rad_s
    sign_doc = "exact sign, sign(0) = 0" if width == 0 else f"tanh(qd / {width} rad/s)"
    return f"""# VELOCE generated C code

Generated by `veloce-pin codegen --out DIR` (module `veloce_pin.dynamics.codegen`) from the CasADi SX models
of `veloce_pin.dynamics.symbolic`, `veloce_pin.dynamics.rods` (Gamma^3) and `veloce_pin.dynamics.regressors`
(Saied et al., IROS 2018). **Do not edit**: regenerate. `tests/test_codegen.py` checks that this directory
equals what the command generates, that it compiles with `gcc {' '.join(STRICT_CFLAGS)}`, that it equals
the Python models to <= 1e-12 (relative) on random reachable inputs, and that it runs clean under
`-fsanitize=address,undefined`. Measured speed: `BENCHMARKS.md` (written by `veloce-pin bench --write-md`).

## Baked-in parameters

The robot parameters are compiled in as constants: parameter set `{p.origin}`, J convention
`{convention}` (eq. (9): `consistent` = rotor inertia only, `as-published` = 0.0126 kg m^2 which
counts the rear arm twice), IK formulation `{formulation}`. Coulomb sign of eq. (10):
{sign_doc}.
For another robot: `veloce-pin codegen --params my_robot.yaml --convention consistent --out DIR`
(`veloce-pin params --write FILE` writes a starting file). The regressors do not depend on the
inertial / friction parameters (only on the geometry); `veloce_theta_default` returns them.

## Files

| file | content |
| --- | --- |
| `veloce_pin.h` | the public API (include this only) |
| `veloce_pin.c` | wrappers: fixed-size stack work arrays, status codes |
| `veloce_pin_casadi.c/.h` | CasADi `CodeGenerator` output (internal; CSE applied) |
| `Makefile` | `make` builds `libveloce_pin.a`, `libveloce_pin.so`, `example`, `bench`; `make asan` |
| `example.c` | minimal use: feedforward, regressor, tau = Y theta check, unreachable pose |
| `bench.c` | timing harness (median ns per call, inputs varying, results consumed; JSON out) |

Embedding: compile `veloce_pin.c` and `veloce_pin_casadi.c` with your code (C99, `-lm`), include
`veloce_pin.h`. No `-ffast-math` is needed or assumed.

## API

All inputs are Cartesian reference values (closed form, no iteration):
`X[4]` = [x, y, z] of the upper plate half centre [m] and the tool angle alpha [rad];
`Xd[4]` [m/s, m/s, m/s, rad/s]; `Xdd[4]` [m/s^2, m/s^2, m/s^2, rad/s^2]. Torques in N m, joints I..IV
in array order 0..3. Matrices are row-major.

| signature | returns |
| --- | --- |
{rows}

Also `void veloce_theta_default(double theta[VELOCE_N_THETA])`, `const char *veloce_theta_name(int i)`,
`const char *veloce_theta_unit(int i)`.

Return codes: `VELOCE_OK` (0); `VELOCE_ERR_UNREACHABLE` (1): a forearm cannot reach the plate (the
outputs then hold NaN: do not use them); `VELOCE_ERR_NONFINITE` (2): a NaN or infinite input (checked
first; the outputs then hold NaN) or a non-finite output (singular pose).

### Input ranges

Any reachable pose is computed, but accuracy degrades near singularities (the code divides by
w_i . E'_i and by det of the 4x4 matrix of rows w_i^T S_i). Checked: poses within +-0.1 m and
+-0.5 rad of the home pose X = [{", ".join(f"{v:g}" for v in home)}] with condition number
(`kinematics.condition_number`) < 50, |Xd| ~ 1 m/s, |Xdd| ~ 10 m/s^2. Keep the condition number
below ~1e3 in use; the code does not check it.

### Threads and memory

No function allocates (no malloc; work arrays are fixed-size locals), none keeps state between
calls, and the only globals are `static const` tables. The functions are reentrant: call them
from any number of threads without locks. Stack use is a few kB at most (regressor).

## theta: the full regressor's parameter vector (tau = Y theta)

| column | name | unit | meaning |
| --- | --- | --- | --- |
{theta_rows}

Base parameters, found numerically (`veloce_pin.dynamics.regressors.base_parameters`: QR with column pivoting
of Y stacked over 400 random exciting samples): {base.rank} of {N_THETA}. Non-separable from data
(one shared column each): {"; ".join(" and ".join(f"`{n}`" for n in g) for g in base.non_separable)}.
Base-parameter combinations (tau = Y[:, independent] beta):

{chr(10).join(f"{i + 1}. `{c}`" for i, c in enumerate(base.combinations))}

## Size of the CasADi functions (`n_instructions`)

| function | n_instructions |
| --- | --- |
{instr}
"""


# ---------------------------------------------------------------------------------------------
# build and load (tests, benchmarks)
# ---------------------------------------------------------------------------------------------
def compiler() -> str:
    """The C compiler (``$CC`` or gcc); raises :class:`CodegenError` when none is found."""
    cc = os.environ.get("CC", "gcc")
    if shutil.which(cc) is None:
        raise CodegenError(f"C compiler {cc!r} not found (set CC)")
    return cc


def compile_shared(src_dir: str | os.PathLike, build_dir: str | os.PathLike, *,
                   extra_flags: tuple[str, ...] = (), sources: tuple[str, ...] = SOURCES,
                   lib_name: str = "libveloce_pin.so") -> Path:
    """Compile ``sources`` (default: the generated API, :data:`SOURCES`) of ``src_dir`` with :data:`STRICT_CFLAGS`
    into ``build_dir/lib_name``; :mod:`veloce_pin.dynamics.reduced` builds its RK4 step with other ``sources``."""
    src, build = Path(src_dir), Path(build_dir)
    build.mkdir(parents=True, exist_ok=True)
    objs = []
    for s in sources:
        o = build / (Path(s).stem + ".o")
        _run([compiler(), *STRICT_CFLAGS, *extra_flags, "-fPIC", "-c", str(src / s), "-o", str(o)])
        objs.append(str(o))
    lib = build / lib_name
    _run([compiler(), "-shared", *extra_flags, "-o", str(lib), *objs, "-lm"])
    return lib


def compile_program(src_dir: str | os.PathLike, main_c: str | os.PathLike, exe: str | os.PathLike, *,
                    extra_flags: tuple[str, ...] = ()) -> Path:
    """Compile ``main_c`` with the generated sources (strict flags + ``extra_flags``) into ``exe``."""
    src = Path(src_dir)
    _run([compiler(), *STRICT_CFLAGS, *extra_flags, f"-I{src}", "-o", str(exe), str(main_c),
          *[str(src / s) for s in SOURCES], "-lm"])
    return Path(exe)


def _run(cmd: list[str]) -> None:
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise CodegenError(f"command failed ({r.returncode}): {' '.join(cmd)}\n{r.stdout}{r.stderr}")


class CLibrary:
    """ctypes view of a compiled ``libveloce_pin.so`` (one sample per call)."""

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)
        self._lib = ctypes.CDLL(str(self.path))
        dp = ctypes.POINTER(ctypes.c_double)
        for cname, _, ins, _, _, _ in _API:
            fn = getattr(self._lib, cname)
            fn.restype = ctypes.c_int
            fn.argtypes = [dp] * (len(ins) + 1)
        self._lib.veloce_theta_default.argtypes = [dp]
        self._lib.veloce_theta_default.restype = None
        self._lib.veloce_theta_name.argtypes = [ctypes.c_int]
        self._lib.veloce_theta_name.restype = ctypes.c_char_p

    def call(self, cname: str, *inputs: np.ndarray) -> tuple[int, np.ndarray]:
        """Call C function ``cname`` (e.g. ``"veloce_gamma2_ff"``) on one sample: (status, output)."""
        spec = {c: (ins, n) for c, _, ins, _, n, _ in _API}
        if cname not in spec:
            raise ArgumentError(f"unknown C function {cname!r}; known: {', '.join(spec)}")
        ins, n_out = spec[cname]
        if len(inputs) != len(ins):
            raise ArgumentError(f"{cname} takes {len(ins)} inputs ({', '.join(ins)})")
        bufs = [np.ascontiguousarray(a, dtype=float) for a in inputs]
        for b, name in zip(bufs, ins):
            if b.shape != (4,):
                raise ArgumentError(f"{cname}: input {name} must have shape (4,), got {b.shape}")
        out = np.empty(n_out)
        dp = ctypes.POINTER(ctypes.c_double)
        rc = getattr(self._lib, cname)(*[b.ctypes.data_as(dp) for b in bufs], out.ctypes.data_as(dp))
        return int(rc), out

    def theta_default(self) -> np.ndarray:
        out = np.empty(N_THETA)
        self._lib.veloce_theta_default(out.ctypes.data_as(ctypes.POINTER(ctypes.c_double)))
        return out

    def theta_name(self, i: int) -> str | None:
        r = self._lib.veloce_theta_name(int(i))
        return None if r is None else r.decode()


def committed_dir() -> Path:
    """The repository's committed ``codegen/`` directory (next to the package)."""
    return Path(__file__).resolve().parents[2] / "codegen"
