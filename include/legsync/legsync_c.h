/* legsync's C ABI: the sliding-mode controller (include/legsync/control/controller.hpp) for
 * firmware and other languages, on plain structs (MODEL.md, "Sliding-mode control").
 *
 * A pure C99 header. Link the shared library legsync_c (CMake: legsync::legsync_c); it
 * exports only the functions below. Create a controller once (this validates and may
 * allocate), call legsync_controller_update at every sample (it never allocates, blocks or
 * fails on finite input), and destroy it at the end. Units are SI and radians throughout.
 *
 *   legsync_leg_parameters leg = {1.0, 1.0, 0.5, 1.0 / 12, 3.0, 1.0, 0.4, 0.0, 1.0,
 *                                 LEGSYNC_STANDARD_GRAVITY};
 *   legsync_smc_parameters smc = {{5.0, 5.0}, LEGSYNC_SWITCHING_SATURATION, 0.05,
 *                                 LEGSYNC_GAIN_CONSTANT, {127.25, 42.67}, {0, 0, 0, 0}, 0.0};
 *   char error[256];
 *   legsync_controller* controller = NULL;
 *   if (legsync_controller_create(&leg, &smc, &controller, error, sizeof error) != LEGSYNC_OK) ...
 *   legsync_controller_output out;
 *   int status = legsync_controller_update(controller, &state, &reference, &out);
 *   legsync_controller_destroy(controller);
 */
#ifndef LEGSYNC_LEGSYNC_C_H
#define LEGSYNC_LEGSYNC_C_H

#include <stddef.h>
#include <stdint.h>

#if defined(_WIN32)
#define LEGSYNC_C_API
#elif defined(__GNUC__) || defined(__clang__)
#define LEGSYNC_C_API __attribute__((visibility("default")))
#else
#define LEGSYNC_C_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/** The version of this C ABI; bumped when a struct or a signature changes. */
#define LEGSYNC_C_ABI_VERSION 1

/** Standard gravity of MODEL.md, m/s^2. */
#define LEGSYNC_STANDARD_GRAVITY 9.81

/** Return codes. update returns a status >= 0; the other functions LEGSYNC_OK or an error < 0. */
typedef enum legsync_status {
  LEGSYNC_OK = 0,                /**< success; for update: every |sigma_n| inside the boundary layer */
  LEGSYNC_SATURATED = 1,         /**< update: some |sigma_n| >= the boundary layer (reaching phase) */
  LEGSYNC_NON_FINITE_INPUT = 2,  /**< update: a NaN or infinity in the state or reference; torque 0 */
  LEGSYNC_NON_FINITE_OUTPUT = 3, /**< update: the law overflowed on finite input; torque 0 */
  LEGSYNC_ERROR_NULL_ARGUMENT = -1,    /**< a required pointer was NULL */
  LEGSYNC_ERROR_INVALID_ARGUMENT = -2, /**< a leg or controller parameter out of range (see the message) */
  LEGSYNC_ERROR_SCENARIO = -3,         /**< the scenario file cannot be read or is invalid */
  LEGSYNC_ERROR_OUT_OF_MEMORY = -4,    /**< creating the controller ran out of memory */
  LEGSYNC_ERROR_INTERNAL = -5          /**< anything else (a bug: please report it) */
} legsync_status;

/** The switching function s(sigma) (legsync_smc_parameters.switching). */
typedef enum legsync_switching {
  LEGSYNC_SWITCHING_SIGN = 0,       /**< sgn(sigma), the ideal law; chatters */
  LEGSYNC_SWITCHING_SATURATION = 1, /**< sat(sigma / boundary_layer), the paper's choice */
  LEGSYNC_SWITCHING_TANH = 2        /**< tanh(sigma / boundary_layer) */
} legsync_switching;

/** How the gain k_n is obtained (legsync_smc_parameters.gain). */
typedef enum legsync_gain_type {
  LEGSYNC_GAIN_CONSTANT = 0, /**< the fixed k */
  LEGSYNC_GAIN_REGRESSOR = 1 /**< k_n(t) = sum_j |Y_nj(t)| pbar_j + |w_n(t)| + xi (eq. 28 on line) */
} legsync_gain_type;

/** Physical link parameters of a planar two-link leg (MODEL.md, "Dynamics"). */
typedef struct legsync_leg_parameters {
  double m1;      /**< thigh mass, kg, >= 0 */
  double l1;      /**< thigh length (hip to knee), m, > 0 */
  double lc1;     /**< hip to thigh centre of mass, m, > 0 */
  double I1;      /**< thigh inertia about its centre of mass, kg m^2, >= 0 */
  double me;      /**< shank (with passive foot) mass, kg, >= 0 */
  double lce;     /**< knee to shank centre of mass, m, > 0 */
  double Ie;      /**< shank inertia about its centre of mass, kg m^2, >= 0 */
  double delta_e; /**< shank axis to its centre of mass, clockwise, rad */
  double l2;      /**< shank length (knee to foot), m, > 0; kinematics only */
  double gravity; /**< m/s^2, usually LEGSYNC_STANDARD_GRAVITY (used by the regressor gain) */
} legsync_leg_parameters;

/** Sliding-mode controller parameters (MODEL.md, "Sliding-mode control"). */
typedef struct legsync_smc_parameters {
  double lambda[2];      /**< diagonal of Lambda, 1/s, > 0 */
  int32_t switching;     /**< a legsync_switching */
  double boundary_layer; /**< Delta of sat(sigma/Delta) or tanh(sigma/Delta), rad/s, > 0 */
  int32_t gain;          /**< a legsync_gain_type */
  double k[2];           /**< constant gains, N m, > 0 (LEGSYNC_GAIN_CONSTANT only) */
  double pbar[4];        /**< bounds on |alpha|, |beta|, |epsilon|, |eta|, kg m^2, >= 0 (regressor) */
  double xi;             /**< the reaching margin of eq. 28, N m, >= 0 (regressor) */
} legsync_smc_parameters;

/** The leg's measured joint state at one sample instant. */
typedef struct legsync_joint_state {
  double q[2];  /**< q1 (thigh from +x, counter-clockwise), q2 (knee), rad */
  double dq[2]; /**< rad/s */
} legsync_joint_state;

/** The reference the leg follows: q_ref, dq_ref, ddq_ref (ddq_ref: regressor gain only). */
typedef struct legsync_joint_reference {
  double q[2];   /**< rad */
  double dq[2];  /**< rad/s */
  double ddq[2]; /**< rad/s^2 */
} legsync_joint_reference;

/** What one update computed. */
typedef struct legsync_controller_output {
  double torque[2]; /**< joint torques to apply, N m; always finite (0 on a non-finite status) */
  double error[2];  /**< e = q_ref - q, rad */
  double sigma[2];  /**< sigma = de + Lambda e, rad/s */
  double gain[2];   /**< k_n used, N m */
  int32_t status;   /**< a legsync_status >= 0, the same as update's return value */
} legsync_controller_output;

/** A controller: opaque, created once, immutable afterwards (update may be called from any
 * number of threads at once). */
typedef struct legsync_controller legsync_controller;

/** Creates a controller from plain structs. On success stores it in *controller and returns
 * LEGSYNC_OK; otherwise stores NULL and returns an error < 0 with its message, naming the
 * parameter, in error[0 .. error_size) (NUL-terminated, truncated if needed; error may be
 * NULL when error_size is 0). */
LEGSYNC_C_API int legsync_controller_create(const legsync_leg_parameters* leg,
                                            const legsync_smc_parameters* parameters,
                                            legsync_controller** controller, char* error,
                                            size_t error_size);

/** Creates the controller of one leg of a scenario file (TOML, docs/scenario.md): `leg` is
 * "master" or "slave". The scenario is validated whole, as `legsync check` does. Errors as
 * legsync_controller_create (LEGSYNC_ERROR_SCENARIO for the file, naming the key). */
LEGSYNC_C_API int legsync_controller_create_from_scenario(const char* scenario_path, const char* leg,
                                                          legsync_controller** controller, char* error,
                                                          size_t error_size);

/** The torque for the leg measured at *state following *reference, into *output. Returns
 * output->status (LEGSYNC_OK, LEGSYNC_SATURATED, LEGSYNC_NON_FINITE_INPUT or
 * LEGSYNC_NON_FINITE_OUTPUT), or LEGSYNC_ERROR_NULL_ARGUMENT (nothing written). Never
 * allocates, blocks or locks. */
LEGSYNC_C_API int legsync_controller_update(const legsync_controller* controller,
                                            const legsync_joint_state* state,
                                            const legsync_joint_reference* reference,
                                            legsync_controller_output* output);

/** Frees a controller; NULL is allowed. */
LEGSYNC_C_API void legsync_controller_destroy(legsync_controller* controller);

/** The library's version, e.g. "0.1.0" (static storage). */
LEGSYNC_C_API const char* legsync_version(void);

/** The name of a legsync_status, e.g. "saturated" (static storage; "unknown" otherwise). */
LEGSYNC_C_API const char* legsync_status_name(int status);

#ifdef __cplusplus
}
#endif

#endif /* LEGSYNC_LEGSYNC_C_H */
