/* example.c: call the VELOCE feedforward and check tau = Y theta. Build: make example */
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
