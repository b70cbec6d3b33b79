// Classic RK4: convergence order 4, its Hermite dense output, the step count rule.
#include "legsync/sim/runge_kutta4.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace legsync {
namespace {

struct Logistic {  // y' = y (1 - y), y(0) = 0.1: y = 1 / (1 + 9 e^-t)
  void operator()(double, const StateVector<1>& y, StateVector<1>& dy) const { dy[0] = y[0] * (1.0 - y[0]); }
  static double exact(double t) { return 1.0 / (1.0 + 9.0 * std::exp(-t)); }
};

double end_error(double step, double* worst_dense = nullptr) {
  Logistic f;
  StateVector<1> y(0.1);
  IntegratorStatistics stats;
  double worst = 0.0;
  integrate_rk4<1>(f, y, 0.0, 4.0, step, stats, [&](const DenseStep<1>& s) {
    for (double theta : {0.25, 0.5, 0.75}) {
      const double t = s.t0 + theta * s.h;
      worst = std::max(worst, std::abs(s(t)[0] - Logistic::exact(t)));
    }
  });
  if (worst_dense != nullptr) *worst_dense = worst;
  return std::abs(y[0] - Logistic::exact(4.0));
}

TEST(RungeKutta4, ConvergesWithOrderFour) {
  EXPECT_NEAR(std::log2(end_error(0.2) / end_error(0.1)), 4.0, 0.2);
}

TEST(RungeKutta4, HermiteDenseOutputConverges) {
  double coarse = 0.0, fine = 0.0;
  end_error(0.2, &coarse);
  end_error(0.1, &fine);
  // The cubic Hermite interpolant's local error is O(h^4).
  EXPECT_GT(std::log2(coarse / fine), 3.7);
}

TEST(RungeKutta4, StepCountAndExactEnd) {
  EXPECT_EQ(fixed_step_count(15.0, 0.001), 15000);
  EXPECT_EQ(fixed_step_count(1.0, 0.3), 4);  // 0.3, 0.6, 0.9, then 0.1
  Logistic f;
  StateVector<1> y(0.1);
  IntegratorStatistics stats;
  double last = 0.0, last_h = 0.0;
  integrate_rk4<1>(f, y, 0.0, 1.0, 0.3, stats, [&](const DenseStep<1>& s) {
    last = s.t1();
    last_h = s.h;
  });
  EXPECT_EQ(last, 1.0);
  EXPECT_NEAR(last_h, 0.1, 1e-12);
  EXPECT_EQ(stats.accepted_steps, 4);
  EXPECT_EQ(stats.rhs_evaluations, 1 + 4 * 4);
}

TEST(RungeKutta4, InstabilityIsReported) {
  // y' = -1000 y with h = 0.01: |1 + z + z^2/2 + ...| at z = -10 is far above 1.
  auto stiff = [](double, const StateVector<1>& y, StateVector<1>& dy) { dy[0] = -1000.0 * y[0]; };
  StateVector<1> y(1.0);
  IntegratorStatistics stats;
  EXPECT_THROW(integrate_rk4<1>(stiff, y, 0.0, 1000.0, 0.01, stats, [](const DenseStep<1>&) {}),
               IntegrationError);
}

}  // namespace
}  // namespace legsync
