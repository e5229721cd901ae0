/* bench.c: time every generated function (median ns per call over repeated runs).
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
