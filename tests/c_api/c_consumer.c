/* A C99 program using legsync's C ABI (include/legsync/legsync_c.h) as firmware would: it
 * creates controllers from plain structs, checks every torque against the law of MODEL.md
 * ("Sliding-mode control") computed here independently, checks that bad input is refused with
 * an error code and a message, and exits non-zero when any check fails.
 *
 * Usage: c_consumer [SCENARIO.toml]; with a scenario file it also creates controllers from it.
 * Built and run by ctest twice: against the build tree (c_api_consumer) and against the
 * installed library (install_consumer). */
#include <legsync/legsync_c.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

static int failures = 0;

#define CHECK(condition)                                                            \
  do {                                                                              \
    if (!(condition)) {                                                             \
      fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #condition); \
      ++failures;                                                                   \
    }                                                                               \
  } while (0)

static int close_to(double actual, double expected) {
  return fabs(actual - expected) <= 1e-12 * (1.0 + fabs(expected));
}

static double clamp_unit(double x) { return x > 1.0 ? 1.0 : (x < -1.0 ? -1.0 : x); }

/* s(sigma) of MODEL.md. */
static double switching(int32_t kind, double sigma, double delta) {
  if (kind == LEGSYNC_SWITCHING_SIGN) return sigma > 0.0 ? 1.0 : (sigma < 0.0 ? -1.0 : 0.0);
  if (kind == LEGSYNC_SWITCHING_TANH) return tanh(sigma / delta);
  return clamp_unit(sigma / delta);
}

/* The regressor gain of MODEL.md, k_n = sum_j |Y_nj| pbar_j + |w_n| + xi, from the physical
 * parameters, written out from MODEL.md's "Dynamics" and "Regressor" sections (Y and w depend
 * on the leg only through rho1 and rho2). */
static void regressor_gain(const legsync_leg_parameters* leg, const legsync_smc_parameters* smc,
                           const legsync_joint_state* x, const legsync_joint_reference* r, double k[2]) {
  const double rho1 = leg->m1 * leg->lc1 * leg->l1 - leg->I1 - leg->m1 * leg->lc1 * leg->lc1;
  const double rho2 = leg->gravity / leg->l1;
  const double c1 = cos(x->q[0]), c2 = cos(x->q[1]), s2 = sin(x->q[1]);
  const double c12 = cos(x->q[0] + x->q[1]), s12 = sin(x->q[0] + x->q[1]);
  double e[2], de[2], dqr[2], ddqr[2], Y[2][4], w[2];
  int n, j;
  for (n = 0; n < 2; ++n) {
    e[n] = r->q[n] - x->q[n];
    de[n] = r->dq[n] - x->dq[n];
    dqr[n] = r->dq[n] + smc->lambda[n] * e[n];
    ddqr[n] = r->ddq[n] + smc->lambda[n] * de[n];
  }
  Y[0][0] = ddqr[0] + rho2 * c1;
  Y[0][1] = ddqr[1] - rho2 * c1;
  Y[0][2] =
      c2 * (2 * ddqr[0] + ddqr[1]) - s2 * (x->dq[1] * dqr[0] + (x->dq[0] + x->dq[1]) * dqr[1]) + rho2 * c12;
  Y[0][3] =
      s2 * (2 * ddqr[0] + ddqr[1]) + c2 * (x->dq[1] * dqr[0] + (x->dq[0] + x->dq[1]) * dqr[1]) + rho2 * s12;
  Y[1][0] = 0.0;
  Y[1][1] = ddqr[0] + ddqr[1];
  Y[1][2] = c2 * ddqr[0] + s2 * x->dq[0] * dqr[0] + rho2 * c12;
  Y[1][3] = s2 * ddqr[0] - c2 * x->dq[0] * dqr[0] + rho2 * s12;
  w[0] = rho1 * rho2 * c1;
  w[1] = 0.0;
  for (n = 0; n < 2; ++n) {
    k[n] = fabs(w[n]) + smc->xi;
    for (j = 0; j < 4; ++j) k[n] += fabs(Y[n][j]) * smc->pbar[j];
  }
}

/* Checks one update against the law computed here. */
static void check_update(const legsync_controller* controller, const legsync_leg_parameters* leg,
                         const legsync_smc_parameters* smc, const legsync_joint_state* x,
                         const legsync_joint_reference* r) {
  legsync_controller_output out;
  double k[2], sigma[2];
  int n, saturated = 0;
  const int status = legsync_controller_update(controller, x, r, &out);
  if (smc->gain == LEGSYNC_GAIN_REGRESSOR) {
    regressor_gain(leg, smc, x, r, k);
  } else {
    k[0] = smc->k[0];
    k[1] = smc->k[1];
  }
  for (n = 0; n < 2; ++n) {
    const double e = r->q[n] - x->q[n];
    sigma[n] = (r->dq[n] - x->dq[n]) + smc->lambda[n] * e;
    CHECK(close_to(out.error[n], e));
    CHECK(close_to(out.sigma[n], sigma[n]));
    CHECK(close_to(out.gain[n], k[n]));
    CHECK(close_to(out.torque[n], k[n] * switching(smc->switching, sigma[n], smc->boundary_layer)));
    if (fabs(sigma[n]) >= smc->boundary_layer) saturated = 1;
  }
  CHECK(status == out.status);
  CHECK(status == (saturated ? LEGSYNC_SATURATED : LEGSYNC_OK));
}

/* The paper's master leg (Table 1, l2 = 1), delta_e = 0.3. */
static legsync_leg_parameters paper_master(void) {
  legsync_leg_parameters leg;
  leg.m1 = 1.0;
  leg.l1 = 1.0;
  leg.lc1 = 0.5;
  leg.I1 = 1.0 / 12.0;
  leg.me = 3.0;
  leg.lce = 1.0;
  leg.Ie = 0.4;
  leg.delta_e = 0.3;
  leg.l2 = 1.0;
  leg.gravity = LEGSYNC_STANDARD_GRAVITY;
  return leg;
}

static legsync_smc_parameters constant_gain(int32_t switching_kind) {
  legsync_smc_parameters smc;
  memset(&smc, 0, sizeof smc);
  smc.lambda[0] = 5.0;
  smc.lambda[1] = 4.0;
  smc.switching = switching_kind;
  smc.boundary_layer = 0.05;
  smc.gain = LEGSYNC_GAIN_CONSTANT;
  smc.k[0] = 127.25;
  smc.k[1] = 42.67;
  return smc;
}

static void check_laws(void) {
  const int32_t kinds[3] = {LEGSYNC_SWITCHING_SIGN, LEGSYNC_SWITCHING_SATURATION, LEGSYNC_SWITCHING_TANH};
  const legsync_leg_parameters leg = paper_master();
  int kind, gain, i;
  for (gain = 0; gain < 2; ++gain) {
    for (kind = 0; kind < 3; ++kind) {
      legsync_smc_parameters smc = constant_gain(kinds[kind]);
      legsync_controller* controller = NULL;
      char error[256];
      if (gain == 1) {
        smc.gain = LEGSYNC_GAIN_REGRESSOR;
        smc.pbar[0] = 7.2333;
        smc.pbar[1] = 3.9;
        smc.pbar[2] = 3.5;
        smc.pbar[3] = 1.5;
        smc.xi = 0.1;
      }
      CHECK(legsync_controller_create(&leg, &smc, &controller, error, sizeof error) == LEGSYNC_OK);
      CHECK(controller != NULL);
      CHECK(error[0] == '\0');
      if (controller == NULL) continue;
      /* States inside and outside the boundary layer, both signs. */
      for (i = 0; i < 12; ++i) {
        const double u = (double)i;
        legsync_joint_state x;
        legsync_joint_reference r;
        x.q[0] = -1.2 + 0.01 * u;
        x.q[1] = 0.9 - 0.02 * u;
        x.dq[0] = 0.7 - 0.1 * u;
        x.dq[1] = -1.3 + 0.2 * u;
        r.q[0] = x.q[0] + 0.002 * (u - 5.5);
        r.q[1] = x.q[1] - 0.001 * (u - 6.0);
        r.dq[0] = x.dq[0] + 0.003 * (u - 4.0);
        r.dq[1] = x.dq[1] - 0.004 * (u - 7.0) * (i % 3 == 0 ? 30.0 : 1.0);
        r.ddq[0] = 2.5 - 0.3 * u;
        r.ddq[1] = -1.5 + 0.2 * u;
        check_update(controller, &leg, &smc, &x, &r);
      }
      legsync_controller_destroy(controller);
    }
  }
}

static void check_non_finite_input(void) {
  const legsync_leg_parameters leg = paper_master();
  const legsync_smc_parameters smc = constant_gain(LEGSYNC_SWITCHING_SATURATION);
  legsync_controller* controller = NULL;
  legsync_joint_state x = {{-1.5, 1.6}, {0.0, 0.0}};
  legsync_joint_reference r = {{-1.4, 1.6}, {0.0, 0.0}, {0.0, 0.0}};
  legsync_controller_output out;
  CHECK(legsync_controller_create(&leg, &smc, &controller, NULL, 0) == LEGSYNC_OK);
  if (controller == NULL) return;
  x.dq[1] = NAN;
  CHECK(legsync_controller_update(controller, &x, &r, &out) == LEGSYNC_NON_FINITE_INPUT);
  CHECK(out.status == LEGSYNC_NON_FINITE_INPUT);
  CHECK(out.torque[0] == 0.0 && out.torque[1] == 0.0);
  x.dq[1] = 0.0;
  r.ddq[0] = INFINITY;
  CHECK(legsync_controller_update(controller, &x, &r, &out) == LEGSYNC_NON_FINITE_INPUT);
  CHECK(isfinite(out.torque[0]) && isfinite(out.torque[1]));
  CHECK(legsync_controller_update(controller, NULL, &r, &out) == LEGSYNC_ERROR_NULL_ARGUMENT);
  CHECK(legsync_controller_update(NULL, &x, &r, &out) == LEGSYNC_ERROR_NULL_ARGUMENT);
  CHECK(strcmp(legsync_status_name(LEGSYNC_NON_FINITE_INPUT), "non_finite_input") == 0);
  legsync_controller_destroy(controller);
  legsync_controller_destroy(NULL);
}

/* A refusal: the code, no controller, and a message naming `expected`. */
static void check_refused(const legsync_leg_parameters* leg, const legsync_smc_parameters* smc,
                          const char* expected) {
  legsync_controller* controller = (legsync_controller*)&failures; /* must be overwritten */
  char error[256];
  const int code = legsync_controller_create(leg, smc, &controller, error, sizeof error);
  CHECK(code == LEGSYNC_ERROR_INVALID_ARGUMENT);
  CHECK(controller == NULL);
  CHECK(strstr(error, expected) != NULL);
  if (strstr(error, expected) == NULL) fprintf(stderr, "  the message was: %s\n", error);
}

static void check_bad_input(void) {
  const legsync_leg_parameters good_leg = paper_master();
  const legsync_smc_parameters good_smc = constant_gain(LEGSYNC_SWITCHING_SATURATION);
  legsync_leg_parameters leg = good_leg;
  legsync_smc_parameters smc = good_smc;
  legsync_controller* controller = NULL;
  char small[8];

  leg.m1 = -1.0;
  check_refused(&leg, &smc, "m1");
  leg = good_leg;
  leg.l2 = NAN;
  check_refused(&leg, &smc, "l2");
  leg = good_leg;
  smc.lambda[0] = 0.0;
  check_refused(&leg, &smc, "lambda[0]");
  smc = good_smc;
  smc.boundary_layer = -0.05;
  check_refused(&leg, &smc, "boundary_layer");
  smc = good_smc;
  smc.k[1] = 0.0;
  check_refused(&leg, &smc, "k[1]");
  smc = good_smc;
  smc.switching = 7;
  check_refused(&leg, &smc, "switching = 7");
  smc = good_smc;
  smc.gain = -1;
  check_refused(&leg, &smc, "gain = -1");
  smc = good_smc;

  /* The message is truncated to the buffer, NUL-terminated. */
  leg.me = -3.0;
  CHECK(legsync_controller_create(&leg, &smc, &controller, small, sizeof small) ==
        LEGSYNC_ERROR_INVALID_ARGUMENT);
  CHECK(strlen(small) == sizeof small - 1);
  CHECK(legsync_controller_create(NULL, &smc, &controller, small, sizeof small) ==
        LEGSYNC_ERROR_NULL_ARGUMENT);
  CHECK(legsync_controller_create(&good_leg, &smc, NULL, NULL, 0) == LEGSYNC_ERROR_NULL_ARGUMENT);
}

static void check_scenario(const char* path) {
  legsync_controller* controller = NULL;
  char error[512];
  legsync_joint_state x = {{-1.4707963267948966, 1.5707963267948966}, {0.0, 0.0}};
  legsync_joint_reference r = {{-1.5707963267948966, 1.5707963267948966}, {0.0, 0.0}, {0.0, 0.0}};
  legsync_controller_output out;
  /* The paper scenario's slave: constant gains [1218.36, 150.44], Lambda = 5 I, saturation. */
  CHECK(legsync_controller_create_from_scenario(path, "slave", &controller, error, sizeof error) ==
        LEGSYNC_OK);
  if (controller == NULL) {
    fprintf(stderr, "  %s\n", error);
    return;
  }
  /* e1 = -0.1: sigma1 = -0.5, beyond the 0.05 layer: tau1 = -k1; e2 = 0: tau2 = 0. */
  CHECK(legsync_controller_update(controller, &x, &r, &out) == LEGSYNC_SATURATED);
  CHECK(close_to(out.torque[0], -1218.36));
  CHECK(out.torque[1] == 0.0);
  legsync_controller_destroy(controller);

  CHECK(legsync_controller_create_from_scenario(path, "master", &controller, error, sizeof error) ==
        LEGSYNC_OK);
  legsync_controller_destroy(controller);
  CHECK(legsync_controller_create_from_scenario(path, "knee", &controller, error, sizeof error) ==
        LEGSYNC_ERROR_INVALID_ARGUMENT);
  CHECK(strstr(error, "master") != NULL);
  CHECK(legsync_controller_create_from_scenario("/nonexistent/legsync.toml", "slave", &controller, error,
                                                sizeof error) == LEGSYNC_ERROR_SCENARIO);
  CHECK(controller == NULL);
  CHECK(strstr(error, "nonexistent") != NULL);
}

int main(int argc, char** argv) {
  const char* version = legsync_version();
  CHECK(version != NULL && version[0] != '\0');
  check_laws();
  check_non_finite_input();
  check_bad_input();
  if (argc > 1) check_scenario(argv[1]);
  if (failures != 0) {
    fprintf(stderr, "c_consumer: %d checks failed\n", failures);
    return 1;
  }
  printf("c_consumer: legsync %s, every check passed%s\n", version, argc > 1 ? " (scenario included)" : "");
  return 0;
}
