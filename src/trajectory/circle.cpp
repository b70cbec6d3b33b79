#include "legsync/trajectory/circle.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

namespace legsync {

void CirclePath::foot(double t, Vector2& x, Vector2& dx, Vector2& ddx) const noexcept {
  const double angle = omega * t + phase;
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  x = center - radius * Vector2(c, s);
  dx = radius * omega * Vector2(s, -c);
  ddx = radius * omega * omega * Vector2(c, s);
}

double CirclePath::period() const noexcept {
  return omega == 0.0 ? std::numeric_limits<double>::infinity() : 2.0 * std::numbers::pi / std::abs(omega);
}

CircleTrajectory::CircleTrajectory(const CirclePath& path, const LegModel& leg, double duration,
                                   double check_spacing, double singularity_threshold)
    : path_(path), leg_(leg) {
  // The foot goes round the same circle every period: a run longer than one revolution is
  // checked over one, and q1 then gains 2 pi times the path's winding number about the hip
  // each revolution. So the check's cost is bounded by the path, not by the run's length.
  // With omega = 0 the foot stands still: its one point is the whole path.
  const double period = path.period();
  checked_span_ = path.omega == 0.0 ? 0.0 : std::min(duration, period);
  // Sample finely enough that q1 moves far less than pi between samples (the unwrapping
  // relies on it): at most 1/2000 of a revolution, and at least as finely as the caller
  // asks, within 10^7 samples (a slow path over a long run).
  double spacing = check_spacing;
  spacing = std::max(spacing, checked_span_ / 1e7);
  if (path.omega != 0.0) spacing = std::min(spacing, period / 2000.0);
  const auto intervals =
      checked_span_ > 0.0 ? static_cast<std::size_t>(std::ceil(checked_span_ / spacing)) : std::size_t{0};
  // (With one sample any spacing does: evaluate's index is clamped to it.)
  sample_spacing_ = intervals == 0 ? 1.0 : checked_span_ / static_cast<double>(intervals);
  inverse_spacing_ = 1.0 / sample_spacing_;
  unwrapped_q1_.reserve(intervals + 1);
  for (std::size_t k = 0; k <= intervals; ++k) {
    const double t = static_cast<double>(k) * sample_spacing_;
    Vector2 x, dx, ddx;
    path_.foot(t, x, dx, ddx);
    const InverseKinematicsResult ik = inverse_kinematics(leg_, x, path_.knee, singularity_threshold);
    if (ik.status != InverseKinematicsStatus::ok) {
      std::ostringstream message;
      message.precision(6);
      message << "trajectory: the foot path ";
      if (ik.status == InverseKinematicsStatus::unreachable) {
        message << "is out of the master leg's reach at t = " << t << " s, point (x, y) = (" << x[0] << ", "
                << x[1] << ") m: its distance from the hip, " << x.norm()
                << " m, is outside [|l1 - l2|, l1 + l2] = [" << std::abs(leg_.l1() - leg_.l2()) << ", "
                << leg_.l1() + leg_.l2() << "] m";
      } else {
        message << "passes a knee singularity (straight or folded knee, det J = 0) at t = " << t
                << " s, point (x, y) = (" << x[0] << ", " << x[1]
                << ") m: |sin q2| = " << std::sqrt(std::max(0.0, 1.0 - ik.D * ik.D)) << " < "
                << singularity_threshold;
      }
      throw PathError(message.str(), t, x);
    }
    double q1 = ik.q[0];
    if (!unwrapped_q1_.empty()) {
      const double previous = unwrapped_q1_.back();
      q1 += 2.0 * std::numbers::pi * std::round((previous - q1) / (2.0 * std::numbers::pi));
    }
    unwrapped_q1_.push_back(q1);
  }
  revolves_ = duration > period;
  if (revolves_) {
    // The last sample is the first one a revolution later: the same posture, q1 shifted.
    winding_shift_ = 2.0 * std::numbers::pi *
                     std::round((unwrapped_q1_.back() - unwrapped_q1_.front()) / (2.0 * std::numbers::pi));
  }
  if (checked_span_ > 0.0) {
    constexpr double kIntervalsPerRevolution = 1024.0;
    constexpr std::size_t kMaxIntervals = 65536;
    auto table_intervals =
        static_cast<std::size_t>(std::ceil(checked_span_ / period * kIntervalsPerRevolution));
    table_intervals = std::max<std::size_t>(table_intervals, 1);
    while (!build_table(table_intervals) && table_intervals < kMaxIntervals) table_intervals *= 2;
  }
}

namespace {

/// The quintic in theta in [0, 1] with value, first and second derivative p0, v0, a0 at 0 and
/// p1, v1, a1 at 1 (derivatives with respect to theta): its six coefficients c0 ... c5.
void quintic_hermite(double p0, double v0, double a0, double p1, double v1, double a1, double* c) {
  const double dp = p1 - p0;
  c[0] = p0;
  c[1] = v0;
  c[2] = 0.5 * a0;
  c[3] = 10.0 * dp - 6.0 * v0 - 4.0 * v1 - 1.5 * a0 + 0.5 * a1;
  c[4] = -15.0 * dp + 8.0 * v0 + 7.0 * v1 + 1.5 * a0 - a1;
  c[5] = 6.0 * dp - 3.0 * (v0 + v1) - 0.5 * (a0 - a1);
}

}  // namespace

bool CircleTrajectory::build_table(std::size_t intervals) {
  table_.clear();
  const double spacing = checked_span_ / static_cast<double>(intervals);
  // The channels' values and time derivatives at the interval ends: q1 is unwrapped next to
  // the checked samples (exact_evaluate), so it is continuous across the table.
  struct Node {
    Eigen::Vector4d value, rate, acceleration;
  };
  std::vector<Node> nodes(intervals + 1);
  double largest_dq = 0.0, largest_ddq = 0.0;
  for (std::size_t k = 0; k <= intervals; ++k) {
    const double t = static_cast<double>(k) * spacing;
    const DesiredState d = exact_evaluate(t);
    Vector2 x, dx, ddx;
    path_.foot(t, x, dx, ddx);
    nodes[k].value << d.joints.q, x;
    nodes[k].rate << d.joints.dq, dx;
    nodes[k].acceleration << d.joints.ddq, ddx;
    largest_dq = std::max(largest_dq, d.joints.dq.cwiseAbs().maxCoeff());
    largest_ddq = std::max(largest_ddq, d.joints.ddq.cwiseAbs().maxCoeff());
  }
  std::vector<TableInterval, Eigen::aligned_allocator<TableInterval>> table(intervals);
  for (std::size_t k = 0; k < intervals; ++k) {
    for (int channel = 0; channel < 4; ++channel) {
      double c[6];
      quintic_hermite(nodes[k].value[channel], spacing * nodes[k].rate[channel],
                      spacing * spacing * nodes[k].acceleration[channel], nodes[k + 1].value[channel],
                      spacing * nodes[k + 1].rate[channel],
                      spacing * spacing * nodes[k + 1].acceleration[channel], c);
      for (int power = 0; power < 6; ++power) table[k](channel, power) = c[power];
    }
  }
  table_ = std::move(table);
  table_spacing_ = spacing;
  table_inverse_spacing_ = 1.0 / spacing;
  // The check, at every interval's middle.
  TableError error;
  for (std::size_t k = 0; k < intervals; ++k) {
    const double t = (static_cast<double>(k) + 0.5) * spacing;
    const DesiredState exact = exact_evaluate(t);
    const DesiredState interpolated = table_evaluate(k, 0.5, 0.0);
    error.q = std::max(error.q, (exact.joints.q - interpolated.joints.q).cwiseAbs().maxCoeff());
    error.dq = std::max(error.dq, (exact.joints.dq - interpolated.joints.dq).cwiseAbs().maxCoeff());
    error.ddq = std::max(error.ddq, (exact.joints.ddq - interpolated.joints.ddq).cwiseAbs().maxCoeff());
    error.foot = std::max(error.foot, (exact.foot - interpolated.foot).cwiseAbs().maxCoeff());
  }
  table_error_ = error;
  // (Written so that a NaN fails.)
  const bool accurate = error.q <= kTableAngleTolerance && error.foot <= kTableAngleTolerance &&
                        error.dq <= kTableVelocityTolerance * (1.0 + largest_dq) &&
                        error.ddq <= kTableAccelerationTolerance * (1.0 + largest_ddq);
  if (!accurate) table_.clear();
  return accurate;
}

DesiredState CircleTrajectory::table_evaluate(std::size_t interval, double theta,
                                              double q1_shift) const noexcept {
  const TableInterval& c = table_[interval];
  const Eigen::Array4d value =
      c.col(0).array() +
      theta * (c.col(1).array() +
               theta * (c.col(2).array() +
                        theta * (c.col(3).array() + theta * (c.col(4).array() + theta * c.col(5).array()))));
  const Eigen::Array4d rate =
      c.col(1).array() +
      theta * (2.0 * c.col(2).array() +
               theta * (3.0 * c.col(3).array() +
                        theta * (4.0 * c.col(4).array() + theta * 5.0 * c.col(5).array())));
  const Eigen::Array4d acceleration =
      2.0 * c.col(2).array() +
      theta * (6.0 * c.col(3).array() + theta * (12.0 * c.col(4).array() + theta * 20.0 * c.col(5).array()));
  DesiredState state;
  state.joints.q = Vector2(value[0] + q1_shift, value[1]);
  state.joints.dq = rate.head<2>().matrix() * table_inverse_spacing_;
  state.joints.ddq = acceleration.head<2>().matrix() * (table_inverse_spacing_ * table_inverse_spacing_);
  state.foot = value.tail<2>().matrix();
  return state;
}

DesiredState CircleTrajectory::evaluate(double t) const noexcept {
  // Outside the table (before 0, or past the checked span of a run shorter than a revolution),
  // and without one, the inverse kinematics.
  if (table_.empty() || !(t >= 0.0) || (!revolves_ && t > checked_span_)) return exact_evaluate(t);
  double tau = t, shift = 0.0;
  if (revolves_ && t > checked_span_) {
    const double revolutions = std::floor(t / checked_span_);
    tau = t - revolutions * checked_span_;
    shift = revolutions * winding_shift_;
  }
  const double position = std::clamp(tau * table_inverse_spacing_, 0.0, static_cast<double>(table_.size()));
  const auto interval = std::min(static_cast<std::size_t>(position), table_.size() - 1);
  return table_evaluate(interval, position - static_cast<double>(interval), shift);
}

DesiredState CircleTrajectory::exact_evaluate(double t) const noexcept {
  DesiredState state;
  Vector2 dx, ddx;
  path_.foot(t, state.foot, dx, ddx);
  // Inverse kinematics (MODEL.md) with the sines and cosines of q found algebraically, so
  // that two atan2 calls and one square root are the only costly functions: c2 = D,
  // s2 = b sqrt(1 - D^2), and q1 = phi - psi, phi = atan2(y, x) the foot's angle and
  // psi = atan2(l2 s2, l1 + l2 c2); as (l1 + l2 c2)^2 + (l2 s2)^2 = r^2,
  // cos q1 = (x a + y b) / r^2 and sin q1 = (y a - x b) / r^2 with a = l1 + l2 c2, b = l2 s2.
  // The constructor has checked every sample, so D stays within [-1, 1] between samples.
  const double l1 = leg_.l1(), l2 = leg_.l2();
  const double x = state.foot[0], y = state.foot[1];
  const double r2 = x * x + y * y;
  JointTrig trig;
  trig.c2 = std::clamp((r2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2), -1.0, 1.0);
  trig.s2 = (path_.knee >= 0 ? 1.0 : -1.0) * std::sqrt(1.0 - trig.c2 * trig.c2);
  const double a = l1 + l2 * trig.c2, b = l2 * trig.s2;
  const double cos_q1 = x * a + y * b, sin_q1 = y * a - x * b;  // times r^2
  const double inverse_r2 = 1.0 / r2;
  trig.c1 = cos_q1 * inverse_r2;
  trig.s1 = sin_q1 * inverse_r2;
  trig.s12 = trig.s1 * trig.c2 + trig.c1 * trig.s2;
  trig.c12 = trig.c1 * trig.c2 - trig.s1 * trig.s2;
  // q1 continuous along the path: the principal value moved next to the checked sample, of
  // the revolution t is in (t = revolutions * period + tau).
  double tau = t, shift = 0.0;
  if (revolves_ && t > checked_span_) {
    const double revolutions = std::floor(t / checked_span_);
    tau = t - revolutions * checked_span_;
    shift = revolutions * winding_shift_;
  }
  const double index =
      std::clamp(std::round(tau * inverse_spacing_), 0.0, static_cast<double>(unwrapped_q1_.size() - 1));
  const double nearest = unwrapped_q1_[static_cast<std::size_t>(index)] + shift;
  Vector2 q(std::atan2(sin_q1, cos_q1), std::atan2(trig.s2, trig.c2));
  constexpr double kTurn = 2.0 * std::numbers::pi;
  q[0] += kTurn * std::round((nearest - q[0]) * (1.0 / kTurn));
  // J^-1 by its cofactors: det J = l1 l2 s2 (MODEL.md, "Kinematics").
  const Matrix2 J = jacobian(leg_, trig);
  const double inverse_det = 1.0 / (l1 * l2 * trig.s2);
  Matrix2 J_inverse;
  J_inverse << J(1, 1) * inverse_det, -J(0, 1) * inverse_det, -J(1, 0) * inverse_det, J(0, 0) * inverse_det;
  const Vector2 dq = J_inverse * dx;
  state.joints.q = q;
  state.joints.dq = dq;
  state.joints.ddq = J_inverse * (ddx - jacobian_derivative(leg_, trig, dq) * dq);
  return state;
}

}  // namespace legsync
