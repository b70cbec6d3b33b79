// Legs and random states shared by the tests.
#pragma once

#include <random>

#include "legsync/model/leg_model.hpp"

namespace legsync::test {

/// The paper's master leg (Table 1, l2 = 1 as SCENARIO.md), with a chosen delta_e.
inline PhysicalLegParameters paper_master(double delta_e = 0.0) {
  return {1.0, 1.0, 0.5, 1.0 / 12.0, 3.0, 1.0, 0.4, delta_e, 1.0};
}

/// The paper's slave leg (Table 1).
inline PhysicalLegParameters paper_slave() {
  return {2.2, 0.9, 2.0 / 3.0, 0.081, 7.75, 0.9, 0.43333333333333335, 0.0, 0.9};
}

/// A random but plausible leg, delta_e in [-0.6, 0.6].
inline PhysicalLegParameters random_leg(std::mt19937& rng) {
  std::uniform_real_distribution<double> mass(0.5, 10.0), length(0.3, 1.2), fraction(0.2, 0.8),
      inertia(0.01, 0.6), angle(-0.6, 0.6);
  PhysicalLegParameters p;
  p.m1 = mass(rng);
  p.l1 = length(rng);
  p.lc1 = fraction(rng) * p.l1;
  p.I1 = inertia(rng);
  p.me = mass(rng);
  p.l2 = length(rng);
  p.lce = fraction(rng) * p.l2;
  p.Ie = inertia(rng);
  p.delta_e = angle(rng);
  return p;
}

inline Eigen::Vector2d random_vector(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return {u(rng), u(rng)};
}

}  // namespace legsync::test
