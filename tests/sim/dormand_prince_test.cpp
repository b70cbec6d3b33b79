// Dormand-Prince 5(4): the tableau's order conditions, convergence order 5, the dense
// output's accuracy, and error control that meets the tolerance.
#include "legsync/sim/dormand_prince.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

namespace legsync {
namespace {

using namespace dopri5_tableau;

// The tableau as arrays (stage 7 is the FSAL stage, a7j = b_j).
struct Tableau {
  std::array<std::array<double, 7>, 7> a{};
  std::array<double, 7> b{}, bhat{}, c{};
};

Tableau tableau() {
  Tableau t;
  t.a[1] = {a21};
  t.a[2] = {a31, a32};
  t.a[3] = {a41, a42, a43};
  t.a[4] = {a51, a52, a53, a54};
  t.a[5] = {a61, a62, a63, a64, a65};
  t.b = {b1, 0.0, b3, b4, b5, b6, 0.0};
  t.a[6] = t.b;
  for (int i = 0; i < 7; ++i) t.bhat[i] = t.b[i] - std::array<double, 7>{e1, 0.0, e3, e4, e5, e6, e7}[i];
  t.c = {0.0, c2, c3, c4, c5, 1.0, 1.0};
  return t;
}

TEST(DormandPrince, RowSumsAreTheNodes) {
  const Tableau t = tableau();
  for (int i = 0; i < 7; ++i) {
    double sum = 0.0;
    for (int j = 0; j < 7; ++j) sum += t.a[i][j];
    EXPECT_NEAR(sum, t.c[i], 1e-15) << "row " << i;
  }
}

// The order conditions up to order 5 (Butcher's 17 trees), as sums over the tableau.
std::vector<std::pair<double, double>> order_conditions(const std::array<double, 7>& b, const Tableau& t,
                                                        int order) {
  auto A = [&](const std::array<double, 7>& v) {
    std::array<double, 7> out{};
    for (int i = 0; i < 7; ++i)
      for (int j = 0; j < 7; ++j) out[i] += t.a[i][j] * v[j];
    return out;
  };
  auto mul = [](std::array<double, 7> x, const std::array<double, 7>& y) {
    for (int i = 0; i < 7; ++i) x[i] *= y[i];
    return x;
  };
  auto dot = [&](const std::array<double, 7>& v) {
    double s = 0.0;
    for (int i = 0; i < 7; ++i) s += b[i] * v[i];
    return s;
  };
  const std::array<double, 7> one{1, 1, 1, 1, 1, 1, 1};
  const auto& c = t.c;
  const auto c2v = mul(c, c), c3v = mul(c2v, c);
  const auto Ac = A(c), Ac2 = A(c2v), AAc = A(Ac);
  std::vector<std::pair<double, double>> conditions = {{dot(one), 1.0}};
  if (order >= 2) conditions.push_back({dot(c), 1.0 / 2});
  if (order >= 3) {
    conditions.push_back({dot(c2v), 1.0 / 3});
    conditions.push_back({dot(Ac), 1.0 / 6});
  }
  if (order >= 4) {
    conditions.push_back({dot(c3v), 1.0 / 4});
    conditions.push_back({dot(mul(c, Ac)), 1.0 / 8});
    conditions.push_back({dot(Ac2), 1.0 / 12});
    conditions.push_back({dot(AAc), 1.0 / 24});
  }
  if (order >= 5) {
    conditions.push_back({dot(mul(c3v, c)), 1.0 / 5});
    conditions.push_back({dot(mul(c2v, Ac)), 1.0 / 10});
    conditions.push_back({dot(mul(Ac, Ac)), 1.0 / 20});
    conditions.push_back({dot(mul(c, Ac2)), 1.0 / 15});
    conditions.push_back({dot(mul(c, AAc)), 1.0 / 30});
    conditions.push_back({dot(A(c3v)), 1.0 / 20});
    conditions.push_back({dot(A(mul(c, Ac))), 1.0 / 40});
    conditions.push_back({dot(A(Ac2)), 1.0 / 60});
    conditions.push_back({dot(A(AAc)), 1.0 / 120});
  }
  return conditions;
}

TEST(DormandPrince, FifthOrderWeightsSatisfyAllSeventeenConditions) {
  const Tableau t = tableau();
  const auto conditions = order_conditions(t.b, t, 5);
  ASSERT_EQ(conditions.size(), 17u);
  for (const auto& [value, expected] : conditions) EXPECT_NEAR(value, expected, 1e-14);
}

TEST(DormandPrince, EmbeddedWeightsAreFourthOrderButNotFifth) {
  const Tableau t = tableau();
  for (const auto& [value, expected] : order_conditions(t.bhat, t, 4)) EXPECT_NEAR(value, expected, 1e-14);
  double worst = 0.0;
  for (const auto& [value, expected] : order_conditions(t.bhat, t, 5))
    worst = std::max(worst, std::abs(value - expected));
  EXPECT_GT(worst, 1e-4);  // the error estimate needs bhat to differ at order 5
}

// y' = -2 t y^2 (scalar) and a rotation, together: y(t) = 1 / (1 + t^2), (cos t, sin t).
struct TestProblem {
  long evaluations = 0;
  void operator()(double t, const StateVector<3>& y, StateVector<3>& dy) {
    ++evaluations;
    dy << -2.0 * t * y[0] * y[0], -y[2], y[1];
  }
  static StateVector<3> exact(double t) { return {1.0 / (1.0 + t * t), std::cos(t), std::sin(t)}; }
};

double fixed_step_error(int steps, double t_end) {
  TestProblem f;
  IntegratorStatistics stats;
  StateVector<3> y = TestProblem::exact(0.0), k1;
  const double h = t_end / steps;
  Dopri5Step<3> step;
  for (int n = 0; n < steps; ++n) {
    f(n * h, y, k1);
    dopri5_step<3>(f, n * h, y, k1, h, step, nullptr, stats);
    y = step.y1;
  }
  return (y - TestProblem::exact(t_end)).cwiseAbs().maxCoeff();
}

TEST(DormandPrince, ConvergesWithOrderFive) {
  const double coarse = fixed_step_error(20, 3.0), fine = fixed_step_error(40, 3.0);
  const double order = std::log2(coarse / fine);
  EXPECT_NEAR(order, 5.0, 0.3) << "errors " << coarse << " and " << fine;
}

TEST(DormandPrince, DenseOutputIsFourthOrderAccurate) {
  auto worst_interpolation_error = [](int steps) {
    TestProblem f;
    IntegratorStatistics stats;
    const double t_end = 3.0, h = t_end / steps;
    StateVector<3> k1;
    Dopri5Step<3> step;
    DenseStep<3> dense;
    double worst = 0.0;
    for (int n = 0; n < steps; ++n) {
      // Start each step on the exact solution: this measures the interpolant alone.
      const StateVector<3> y = TestProblem::exact(n * h);
      f(n * h, y, k1);
      dopri5_step(f, n * h, y, k1, h, step, &dense, stats);
      for (double theta : {0.1, 0.3, 0.5, 0.7, 0.9}) {
        const double t = n * h + theta * h;
        worst = std::max(worst, (dense(t) - TestProblem::exact(t)).cwiseAbs().maxCoeff());
      }
      EXPECT_EQ(dense(n * h), y);
      EXPECT_NEAR((dense((n + 1) * h) - step.y1).norm(), 0.0, 1e-15);
    }
    return worst;
  };
  const double coarse = worst_interpolation_error(10), fine = worst_interpolation_error(20);
  // Local interpolation error O(h^5) for a 4th-order continuous extension.
  EXPECT_NEAR(std::log2(coarse / fine), 5.0, 0.5) << coarse << " " << fine;
}

TEST(DormandPrince, ErrorControlMeetsTheTolerance) {
  double previous_error = 1.0;
  long previous_steps = 0;
  for (double tolerance : {1e-4, 1e-6, 1e-8, 1e-10}) {
    TestProblem f;
    IntegratorStatistics stats;
    AdaptiveOptions options;
    options.rtol = tolerance;
    options.atol = tolerance;
    StateVector<3> y = TestProblem::exact(0.0);
    double last_t = 0.0;
    double worst_dense = 0.0;
    integrate_dopri5<3>(f, y, 0.0, 10.0, options, stats, [&](const DenseStep<3>& step) {
      EXPECT_DOUBLE_EQ(step.t0, last_t);  // steps tile [0, 10]
      last_t = step.t1();
      const double mid = step.t0 + 0.5 * step.h;
      worst_dense = std::max(worst_dense, (step(mid) - TestProblem::exact(mid)).cwiseAbs().maxCoeff());
    });
    EXPECT_DOUBLE_EQ(last_t, 10.0);
    const double error = (y - TestProblem::exact(10.0)).cwiseAbs().maxCoeff();
    // A global error within a small multiple of the tolerance (10 s, errors add up), and
    // the same for the dense output between steps.
    EXPECT_LT(error, 20.0 * tolerance) << "tolerance " << tolerance;
    EXPECT_LT(worst_dense, 20.0 * tolerance) << "tolerance " << tolerance;
    EXPECT_LT(error, previous_error);
    EXPECT_GT(stats.accepted_steps, previous_steps);
    EXPECT_EQ(stats.rhs_evaluations, f.evaluations);
    EXPECT_EQ(stats.rhs_evaluations, 1 + 6 * (stats.accepted_steps + stats.rejected_steps));
    previous_error = error;
    previous_steps = stats.accepted_steps;
  }
}

TEST(DormandPrince, BlowUpIsReportedWithTimeAndState) {
  // y' = y^2, y(0) = 1: y = 1 / (1 - t) leaves every bound at t = 1.
  auto blow_up = [](double, const StateVector<1>& y, StateVector<1>& dy) { dy[0] = y[0] * y[0]; };
  StateVector<1> y(1.0);
  IntegratorStatistics stats;
  AdaptiveOptions options;
  options.rtol = 1e-6;
  options.atol = 1e-9;
  try {
    integrate_dopri5<1>(blow_up, y, 0.0, 2.0, options, stats, [](const DenseStep<1>&) {});
    FAIL() << "integrated through a singularity";
  } catch (const IntegrationError& error) {
    EXPECT_NEAR(error.time(), 1.0, 1e-3);
    ASSERT_EQ(error.state().size(), 1u);
    EXPECT_GT(error.state()[0], 1e3);
    EXPECT_NE(std::string(error.what()).find("at t = "), std::string::npos);
  }
}

TEST(DormandPrince, MaxStepIsRespected) {
  TestProblem f;
  IntegratorStatistics stats;
  AdaptiveOptions options;
  options.rtol = 1e-3;
  options.atol = 1e-3;
  options.max_step = 0.01;
  StateVector<3> y = TestProblem::exact(0.0);
  integrate_dopri5<3>(f, y, 0.0, 1.0, options, stats,
                      [](const DenseStep<3>& step) { EXPECT_LE(step.h, 0.01 * (1 + 1e-12)); });
  EXPECT_GE(stats.accepted_steps, 100);
}

}  // namespace
}  // namespace legsync

namespace legsync {
namespace {

TEST(DormandPrince, StepBudgetStopsARunawayIntegration) {
  // y' = -sign(y): a sliding mode at y = 0 that an explicit method can only chatter across,
  // at ever smaller steps under a tight tolerance.
  auto chatter = [](double, const StateVector<1>& y, StateVector<1>& dy) {
    dy[0] = y[0] > 0.0 ? -1.0 : (y[0] < 0.0 ? 1.0 : 0.0);
  };
  StateVector<1> y(0.5);
  IntegratorStatistics stats;
  AdaptiveOptions options;
  options.rtol = 1e-12;
  options.atol = 1e-14;
  options.max_steps = 2000;
  try {
    integrate_dopri5<1>(chatter, y, 0.0, 10.0, options, stats, [](const DenseStep<1>&) {});
    FAIL() << "the budget did not stop the run";
  } catch (const IntegrationError& error) {
    EXPECT_NE(std::string(error.what()).find("gave up after 2000 accepted steps"), std::string::npos)
        << error.what();
    EXPECT_GT(error.time(), 0.4);  // it reached the sliding point before it stalled
  }
}

}  // namespace
}  // namespace legsync
