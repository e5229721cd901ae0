"""Generated C (veloce_pin.dynamics.codegen, committed in codegen/): equal to the generator's output, strict
C99 build, no allocation and no mutable global state, equal to Python to <= 1e-12 relative, clean
under AddressSanitizer + UndefinedBehaviorSanitizer."""

import shutil
import subprocess

import numpy as np
import pytest
from conftest import rel_err

from veloce_pin.dynamics import codegen, models, symbolic
from veloce_pin.dynamics import regressors as R
from veloce_pin.params import default_params

TOL = 1e-12
pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="gcc not installed")




@pytest.fixture(scope="module")
def p():
    return default_params()


@pytest.fixture(scope="module")
def generated(tmp_path_factory, p):
    out = tmp_path_factory.mktemp("gen")
    return codegen.generate(out, p)


@pytest.fixture(scope="module")
def lib(tmp_path_factory):
    """The COMMITTED codegen/ sources, compiled with the exact strict flags of the issue."""
    build = tmp_path_factory.mktemp("build")
    path = codegen.compile_shared(codegen.committed_dir(), build)
    return codegen.CLibrary(path)


def test_committed_codegen_equals_generated(generated):
    committed = codegen.committed_dir()
    for name in generated.files:
        new = (generated.out_dir / name).read_text()
        assert (committed / name).exists(), f"codegen/{name} missing: run `veloce-pin codegen --out codegen`"
        assert (committed / name).read_text() == new, (
            f"codegen/{name} differs from the generator's output: run `veloce-pin codegen --out codegen` "
            "(the output also depends on the CasADi version named in veloce_pin_casadi.c)")


def test_generation_is_deterministic(tmp_path, p, generated):
    again = codegen.generate(tmp_path, p)
    for name in again.files:
        assert (tmp_path / name).read_bytes() == (generated.out_dir / name).read_bytes(), name


def test_no_allocation_and_no_mutable_globals(lib):
    """nm of the strict-flag objects: no malloc family, no writable data (.data/.bss) symbols."""
    objs = sorted(lib.path.parent.glob("*.o"))
    assert len(objs) == 2
    for o in objs:
        out = subprocess.run(["nm", str(o)], capture_output=True, text=True, check=True).stdout
        syms = [line.split() for line in out.splitlines() if line.strip()]
        undefined = {s[-1] for s in syms if s[-2] == "U"}
        assert not undefined & {"malloc", "calloc", "realloc", "free", "alloca"}, (o.name, undefined)
        assert undefined <= {"sqrt", "tanh", "fmin", "fmax", "sin", "cos", "atan2", "acos",
                             "vpcg_gamma_ff", "vpcg_gamma1_ff", "vpcg_gamma2_ff", "vpcg_friction_regressor",
                             "vpcg_regressor", "vpcg_gamma3_ff"}, (o.name, undefined)
        writable = [s for s in syms if s[-2] in "DdBbGgSsCc"]
        assert not writable, (o.name, writable)


def test_c_equals_python_on_1000_random_inputs(lib, p):
    X, Xd, Xdd = R.exciting_samples(p, 1000, seed=2024)
    n = len(X)
    refs = {"veloce_gamma_ff": models.gamma_cartesian(p, X, Xd, Xdd),
            "veloce_gamma1_ff": models.gamma1(p, X, Xd, Xdd, "consistent"),
            "veloce_gamma2_ff": models.gamma2(p, X, Xd, Xdd, "consistent")}
    funcs = codegen.casadi_functions(p)
    cas = {"veloce_gamma_ff": symbolic.evaluate(funcs["gamma_ff"], X, Xd, Xdd)[0],
           "veloce_gamma1_ff": symbolic.evaluate(funcs["gamma1_ff"], X, Xd, Xdd)[0],
           "veloce_gamma2_ff": symbolic.evaluate(funcs["gamma2_ff"], X, Xd, Xdd)[0]}
    for cname, ref in refs.items():
        out = np.empty((n, 4))
        for k in range(n):
            rc, out[k] = lib.call(cname, X[k], Xd[k], Xdd[k])
            assert rc == 0, (cname, k)
        assert rel_err(out, ref) <= TOL, cname            # C vs numpy models
        assert rel_err(out, cas[cname]) <= TOL, cname     # C vs the CasADi evaluation
    Y = np.empty((n, 4 * R.N_THETA))
    A = np.empty((n, 12))
    for k in range(n):
        rc, Y[k] = lib.call("veloce_regressor", X[k], Xd[k], Xdd[k])
        assert rc == 0
        rc, A[k] = lib.call("veloce_friction_regressor", X[k], Xd[k])
        assert rc == 0
    Y = Y.reshape(n, 4, R.N_THETA)
    Ypy, _ = symbolic.evaluate(R.regressor_function(p), X, Xd, Xdd)
    assert rel_err(Y, Ypy) <= TOL
    theta = lib.theta_default()
    assert np.array_equal(theta, R.theta_from_params(p, "consistent"))
    assert [lib.theta_name(i) for i in range(R.N_THETA)] == list(R.THETA_NAMES) and lib.theta_name(32) is None
    assert rel_err(Y @ theta, refs["veloce_gamma2_ff"]) <= TOL
    Apy, _ = symbolic.evaluate(R.friction_regressor_function(p), X, Xd)
    assert rel_err(A.reshape(n, 4, 3), Apy) <= TOL


def test_c_reports_unreachable_and_nonfinite(lib):
    z = np.zeros(4)
    rc, tau = lib.call("veloce_gamma2_ff", np.array([0.0, 0.0, -5.0, 0.0]), z, z)
    assert rc == 1
    rc, Y = lib.call("veloce_regressor", np.array([np.nan, 0.0, -0.55, 0.0]), z, z)
    assert rc == 2 and np.isnan(Y).all()  # a NaN input is NONFINITE (checked first), not UNREACHABLE
    rc, _ = lib.call("veloce_gamma_ff", np.array([0.0, 0.0, -0.55, 0.0]), np.array([np.inf, 0, 0, 0]), z)
    assert rc == 2


@pytest.mark.parametrize("name", ["veloce_gamma_ff", "veloce_gamma1_ff", "veloce_gamma2_ff",
                                  "veloce_friction_regressor", "veloce_regressor"])
@pytest.mark.parametrize("which", [0, 1, 2])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_c_nonfinite_input_is_nonfinite(lib, name, which, bad):
    """Any NaN / infinite input (pose, velocity or acceleration) returns VELOCE_ERR_NONFINITE with NaN outputs."""
    args = [np.array([0.0, 0.0, -0.55, 0.0]), np.zeros(4), np.zeros(4)]
    if name == "veloce_friction_regressor":
        args = args[:2]
        if which == 2:
            pytest.skip("the friction regressor takes no acceleration")
    args[which] = args[which].copy()
    args[which][which % 4] = bad
    rc, out = lib.call(name, *args)
    assert rc == 2
    assert np.isnan(out).all()


def test_makefile_builds_and_example_runs(tmp_path):
    src = tmp_path / "cg"
    shutil.copytree(codegen.committed_dir(), src)
    r = subprocess.run(["make", "-s", "-C", str(src), "example"], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    r = subprocess.run([str(src / "example")], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "unreachable pose: rc=1" in r.stdout


STRESS_C = r"""
#include <stdio.h>
#include <stdlib.h>
#include <math.h>
#include "veloce_pin.h"
/* usage: stress N inputs.bin refs.bin ; inputs: N x (X, Xd, Xdd); refs: N x (gamma, gamma1, gamma2) */
static double relerr(const double *a, const double *b, int n) {
  double e = 0.0, m = 0.0; int i;
  for (i = 0; i < n; ++i) { if (fabs(a[i] - b[i]) > e) e = fabs(a[i] - b[i]); if (fabs(b[i]) > m) m = fabs(b[i]); }
  return e / m;
}
int main(int argc, char **argv) {
  int n, k, i, j, bad = 0;
  double *in, *ref, err[5] = {0, 0, 0, 0, 0}, tau[3][4], A[12], Y[4 * VELOCE_N_THETA], th[VELOCE_N_THETA], yt[4], fr[4], fd[4];
  FILE *f;
  if (argc != 4) return 2;
  n = atoi(argv[1]);
  in = malloc(sizeof(double) * 12 * (size_t)n); ref = malloc(sizeof(double) * 12 * (size_t)n);
  if (!in || !ref) return 3;
  f = fopen(argv[2], "rb"); if (!f || fread(in, sizeof(double), 12 * (size_t)n, f) != 12 * (size_t)n) return 4; fclose(f);
  f = fopen(argv[3], "rb"); if (!f || fread(ref, sizeof(double), 12 * (size_t)n, f) != 12 * (size_t)n) return 5; fclose(f);
  veloce_theta_default(th);
  for (k = 0; k < n; ++k) {
    const double *X = in + 12 * k, *Xd = X + 4, *Xdd = X + 8;
    bad |= veloce_gamma_ff(X, Xd, Xdd, tau[0]);
    bad |= veloce_gamma1_ff(X, Xd, Xdd, tau[1]);
    bad |= veloce_gamma2_ff(X, Xd, Xdd, tau[2]);
    bad |= veloce_friction_regressor(X, Xd, A);
    bad |= veloce_regressor(X, Xd, Xdd, Y);
    for (i = 0; i < 3; ++i) { double e = relerr(tau[i], ref + 12 * k + 4 * i, 4); if (e > err[i]) err[i] = e; }
    for (i = 0; i < 4; ++i) {
      yt[i] = 0.0;
      for (j = 0; j < VELOCE_N_THETA; ++j) yt[i] += Y[i * VELOCE_N_THETA + j] * th[j];
      /* theta layout: fc_j at 20 + j, fv_j at 24 + j, d_j at 28 + j; friction = Gamma^2 - Gamma^1 */
      fr[i] = A[3 * i] * th[20 + i] + A[3 * i + 1] * th[24 + i] + A[3 * i + 2] * th[28 + i];
      fd[i] = tau[2][i] - tau[1][i];
    }
    { double e = relerr(yt, tau[2], 4); if (e > err[3]) err[3] = e; }
    { double e = relerr(fr, fd, 4); if (e > err[4]) err[4] = e; }
  }
  printf("%d %.3e %.3e %.3e %.3e %.3e\n", bad, err[0], err[1], err[2], err[3], err[4]);
  free(in); free(ref);
  return bad;
}
"""


@pytest.mark.slow
def test_sanitizers_on_1e5_inputs(tmp_path, p):
    n = 100_000
    X, Xd, Xdd = R.exciting_samples(p, n, seed=77)
    np.ascontiguousarray(np.hstack([X, Xd, Xdd])).tofile(tmp_path / "in.bin")
    refs = np.hstack([models.gamma_cartesian(p, X, Xd, Xdd), models.gamma1(p, X, Xd, Xdd), models.gamma2(p, X, Xd, Xdd)])
    np.ascontiguousarray(refs).tofile(tmp_path / "ref.bin")
    (tmp_path / "stress.c").write_text(STRESS_C)
    exe = codegen.compile_program(codegen.committed_dir(), tmp_path / "stress.c", tmp_path / "stress",
                                  extra_flags=("-g", "-fsanitize=address,undefined", "-fno-sanitize-recover=all",
                                               "-fno-omit-frame-pointer"))
    r = subprocess.run([str(exe), str(n), str(tmp_path / "in.bin"), str(tmp_path / "ref.bin")],
                       capture_output=True, text=True, timeout=600,
                       env={"ASAN_OPTIONS": "detect_leaks=1:abort_on_error=0", "UBSAN_OPTIONS": "print_stacktrace=1",
                            "PATH": "/usr/bin:/bin"})
    assert r.returncode == 0, r.stdout + r.stderr
    assert "runtime error" not in r.stderr and "AddressSanitizer" not in r.stderr and "LeakSanitizer" not in r.stderr, r.stderr
    fields = r.stdout.split()
    assert fields[0] == "0"
    errs = [float(v) for v in fields[1:]]
    assert max(errs) <= TOL, errs


def test_codegen_command_writes_the_sources(tmp_path, generated):
    from veloce_pin.cli import main
    assert main(["codegen", "--out", str(tmp_path / "cg")]) == 0
    for name in generated.files:
        assert (tmp_path / "cg" / name).read_text() == (generated.out_dir / name).read_text(), name


def test_bench_command_json_has_the_required_fields(capsys):
    """Runs the benchmark quickly (few repeats): checks its fields and sanity, not speed targets."""
    import json

    from veloce_pin.cli import main
    assert main(["bench", "--json", "--repeats", "3", "--samples", "64"]) == 0
    res = json.loads(capsys.readouterr().out)
    for key in ("c_gamma_ff_ns", "c_gamma1_ff_ns", "c_gamma2_ff_ns", "c_friction_regressor_ns", "c_regressor_ns",
                "python_casadi_us", "numpy_us", "pinocchio_full_id_us", "ratio_full_id_over_c_gamma2_ff", "machine",
                "n_instructions"):
        assert key in res, key
    assert all(res[k] > 0 for k in ("c_gamma2_ff_ns", "c_regressor_ns", "python_casadi_us", "numpy_us"))
    assert res["machine"]["cpu_model"] and res["machine"]["gcc"]
    assert res["n_instructions"]["gamma2_ff"] > 0 and res["n_instructions"]["regressor"] > 0
    if res["pinocchio_full_id_us"] is None:
        pytest.fail(f"full closed-chain ID not benchmarked: {res.get('pinocchio_full_id_error')}")
    assert res["ratio_full_id_over_c_gamma2_ff"] == pytest.approx(res["pinocchio_full_id_us"] * 1e3 / res["c_gamma2_ff_ns"])


THREADS_C = r"""#define _POSIX_C_SOURCE 200112L
#include <pthread.h>
#include <stdio.h>
#include <string.h>
#include "veloce_pin.h"
#define NS 4000
#define NT 4
static double in[NS][12];
static double out_serial[NS][4], out_thr[NT][NS][4];
static void *work(void *arg) {
  int t = *(int *)arg, k, rep;
  double Y[4 * VELOCE_N_THETA];
  for (rep = 0; rep < 5; ++rep)
    for (k = 0; k < NS; ++k) {
      veloce_gamma2_ff(in[k], in[k] + 4, in[k] + 8, out_thr[t][k]);
      veloce_regressor(in[k], in[k] + 4, in[k] + 8, Y);
    }
  return NULL;
}
int main(void) {
  const double home[4] = VELOCE_HOME_POSE_INIT;
  pthread_t th[NT]; int ids[NT], k, j, t, bad = 0;
  unsigned long long s = 12345;
  for (k = 0; k < NS; ++k) for (j = 0; j < 12; ++j) {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    in[k][j] = (j < 4 ? home[j] : 0.0) + ((double)(s >> 11) / 4503599627370496.0 - 1.0) * (j < 3 ? 0.05 : j < 4 ? 0.3 : j < 8 ? 1.0 : 10.0);
  }
  for (k = 0; k < NS; ++k) bad |= veloce_gamma2_ff(in[k], in[k] + 4, in[k] + 8, out_serial[k]);
  for (t = 0; t < NT; ++t) { ids[t] = t; pthread_create(&th[t], NULL, work, &ids[t]); }
  for (t = 0; t < NT; ++t) pthread_join(th[t], NULL);
  for (t = 0; t < NT; ++t) if (memcmp(out_thr[t], out_serial, sizeof out_serial)) bad |= 4;
  printf("%d\n", bad);
  return bad;
}
"""


def test_concurrent_calls_from_threads_under_thread_sanitizer(tmp_path):
    """4 threads call gamma2_ff and the regressor on shared read-only inputs: results equal the serial
    ones bit for bit, and ThreadSanitizer reports no data race (reentrancy, no shared mutable state)."""
    (tmp_path / "threads.c").write_text(THREADS_C)
    exe = codegen.compile_program(codegen.committed_dir(), tmp_path / "threads.c", tmp_path / "threads",
                                  extra_flags=("-g", "-fsanitize=thread", "-pthread"))
    r = subprocess.run([str(exe)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and r.stdout.strip() == "0", r.stdout + r.stderr
    assert "ThreadSanitizer" not in r.stderr, r.stderr


def test_regenerated_for_other_parameters_and_convention(tmp_path, p):
    """Regeneration for another robot: smoothed Coulomb sign (tanh, width baked in), payload, as-published J."""
    q = p.with_overrides({"friction": {"coulomb_smoothing_rad_s": 0.05}, "inertia": {"payload_kg": 0.2}})
    codegen.generate(tmp_path / "src", q, convention="as-published", include_support=False)
    text = (tmp_path / "src" / "veloce_pin_casadi.c").read_text()
    assert "tanh(" in text
    lib = codegen.CLibrary(codegen.compile_shared(tmp_path / "src", tmp_path / "build"))
    X, Xd, Xdd = R.exciting_samples(q, 200, seed=8)
    ref = models.gamma2(q, X, Xd, Xdd, "as-published")
    out = np.array([lib.call("veloce_gamma2_ff", X[k], Xd[k], Xdd[k])[1] for k in range(len(X))])
    assert rel_err(out, ref) <= TOL
    assert np.array_equal(lib.theta_default(), R.theta_from_params(q, "as-published"))
