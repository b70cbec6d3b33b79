// With tau = 0 and no friction the leg's energy is conserved (MODEL.md): a test of the
// dynamics and of the integrator together, over a long run at tight tolerance.
#include <gtest/gtest.h>

#include "../common/legs.hpp"
#include "legsync/model/dynamics.hpp"
#include "legsync/sim/dormand_prince.hpp"
#include "legsync/sim/runge_kutta4.hpp"

namespace legsync {
namespace {

struct PassiveLeg {
  const LegModel& leg;
  void operator()(double, const StateVector<4>& x, StateVector<4>& dx) const {
    const Vector2 q = x.head<2>(), dq = x.tail<2>();
    dx << dq, forward_dynamics(leg, q, dq, Vector2::Zero());
  }
};

double energy(const LegModel& leg, const StateVector<4>& x) {
  return mechanical_energy(leg, x.head<2>(), x.tail<2>());
}

TEST(Energy, ConservedWithoutTorqueOverALongRun) {
  std::mt19937 rng(5);
  for (int k = 0; k < 4; ++k) {
    const LegModel leg = LegModel::from_physical(k == 0 ? test::paper_master(0.3) : test::random_leg(rng));
    PassiveLeg system{leg};
    StateVector<4> x;
    x << test::random_vector(rng, 2.0), test::random_vector(rng, 3.0);
    const double e0 = energy(leg, x);
    // Energy scale for a relative measure: the swing of the potential.
    const double scale =
        std::abs(e0) + leg.base().rho2 * (std::abs(leg.gravity_moment()) + leg.p().segment<2>(2).norm());
    AdaptiveOptions options;
    options.rtol = 1e-11;
    options.atol = 1e-11;
    IntegratorStatistics stats;
    double worst = 0.0;
    integrate_dopri5<4>(system, x, 0.0, 30.0, options, stats, [&](const DenseStep<4>& step) {
      const StateVector<4> end = step(step.t1());
      worst = std::max(worst, std::abs(energy(leg, end) - e0));
    });
    EXPECT_LT(worst / scale, 1e-8) << "leg " << k << " after " << stats.accepted_steps << " steps";
    EXPECT_GT(stats.accepted_steps, 1000);  // a real, long run: the leg swings chaotically
  }
}

TEST(Energy, RungeKutta4ConvergesAtLeastWithOrderFourOnTheLeg) {
  // The passive leg's state after 2 s against a tight Dormand-Prince solution.
  const LegModel leg = LegModel::from_physical(test::paper_master(0.3));
  PassiveLeg system{leg};
  StateVector<4> start;
  start << -0.5, 1.0, 0.0, 0.0;
  StateVector<4> exact = start;
  AdaptiveOptions tight;
  tight.rtol = 1e-13;
  tight.atol = 1e-13;
  IntegratorStatistics stats;
  integrate_dopri5<4>(system, exact, 0.0, 2.0, tight, stats, [](const DenseStep<4>&) {});
  auto error = [&](double step) {
    StateVector<4> x = start;
    integrate_rk4<4>(system, x, 0.0, 2.0, step, stats, [](const DenseStep<4>&) {});
    return (x - exact).cwiseAbs().maxCoeff();
  };
  // At least 4th order (on this leg the measured rate is about 4.8 at these steps: the
  // h^4 term of the error is small; the order itself is pinned down in runge_kutta4_test).
  EXPECT_GT(std::log2(error(0.01) / error(0.005)), 3.8);
  EXPECT_LT(error(0.005), 2e-6);
}

}  // namespace
}  // namespace legsync
