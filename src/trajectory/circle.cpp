#include "legsync/trajectory/circle.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>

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

namespace {

constexpr double kTurn = 2.0 * std::numbers::pi;

/// The first time t in [0, span] at which cos(angle0 + omega t) < bound, if there is one.
std::optional<double> first_time_cosine_below(double angle0, double omega, double bound, double span) {
  if (std::cos(angle0) < bound) return 0.0;
  if (!(bound > -1.0) || omega == 0.0 || !(span > 0.0)) return std::nullopt;
  // cos < bound on (alpha, 2 pi - alpha) modulo 2 pi (bound > 1 failed at t = 0). cos being
  // even, a decreasing angle is the increasing one of -angle.
  const double alpha = std::acos(std::min(bound, 1.0));
  const double start = omega > 0.0 ? angle0 : -angle0;
  const double position = start - kTurn * std::floor(start / kTurn);  // in [0, 2 pi)
  // Within the open arc only by rounding (cos said otherwise): on its boundary, now.
  if (position > alpha && position < kTurn - alpha) return 0.0;
  const double entry = position <= alpha ? alpha : kTurn + alpha;
  const double t = (entry - position) / std::abs(omega);
  return t <= span ? std::optional<double>(t) : std::nullopt;
}

/// The first time t >= from at which angle0 + omega t is `target` modulo 2 pi (omega != 0).
double next_time_at_angle(double angle0, double omega, double target, double from) {
  const double ahead = (omega > 0.0 ? 1.0 : -1.0) * (target - (angle0 + omega * from));
  return from + (ahead - kTurn * std::floor(ahead / kTurn)) / std::abs(omega);
}

Vector2 foot_at(const CirclePath& path, double t) {
  Vector2 x, dx, ddx;
  path.foot(t, x, dx, ddx);
  return x;
}

/// Where the foot path first goes beyond one of two squared distances from the hip.
struct PathExcursion {
  double first_time = 0.0;  ///< s
  bool beyond_farthest = false;
  /// s: where, from first_time to the span's end, the foot is farthest (beyond_farthest) or
  /// nearest; first_time itself when that is where.
  double worst_time = 0.0;
};

/// The first time in [0, span] at which |x_d|^2 leaves [nearest, farthest], if it does.
std::optional<PathExcursion> first_excursion(const CirclePath& path, double span, double nearest,
                                             double farthest) {
  // |x_d|^2 = A - B cos(psi), psi = omega t + phase - angle of the center (SCENARIO.md's circle).
  const double a = path.center.squaredNorm() + path.radius * path.radius;
  const double b = 2.0 * path.radius * path.center.norm();
  const double psi0 = path.phase - std::atan2(path.center[1], path.center[0]);
  std::optional<PathExcursion> first;
  for (const bool beyond_farthest : {true, false}) {
    // |x|^2 > farthest where cos psi < (A - farthest) / B; |x|^2 < nearest where
    // cos(psi + pi) < (nearest - A) / B. (B = 0: the hip at the center, a constant distance.)
    const double sign = beyond_farthest ? 1.0 : -1.0;
    const double bound = beyond_farthest ? farthest : nearest;
    const std::optional<double> start =
        b == 0.0 ? (sign * (a - bound) > 0.0 ? std::optional<double>(0.0) : std::nullopt)
                 : first_time_cosine_below(beyond_farthest ? psi0 : psi0 + std::numbers::pi, path.omega,
                                           sign * (a - bound) / b, span);
    if (!start) continue;
    // On [start, span] the extreme is at an end or where psi is pi (farthest) or 0 (nearest).
    const auto worse = [&](double t, double than) {
      return sign * (foot_at(path, t).squaredNorm() - foot_at(path, than).squaredNorm()) > 0.0;
    };
    PathExcursion excursion{*start, beyond_farthest, *start};
    if (path.omega != 0.0 && b != 0.0) {
      const double extreme =
          next_time_at_angle(psi0, path.omega, beyond_farthest ? std::numbers::pi : 0.0, *start);
      if (extreme <= span && worse(extreme, excursion.worst_time)) excursion.worst_time = extreme;
      if (worse(span, excursion.worst_time)) excursion.worst_time = span;
    }
    // A path that only touches the bound can cross it by rounding: the point itself decides.
    const double worst = foot_at(path, excursion.worst_time).squaredNorm();
    if (!(worst > farthest || worst < nearest)) continue;
    if (!first || excursion.first_time < first->first_time) first = excursion;
  }
  return first;
}

std::string point_text(const CirclePath& path, double t) {
  const Vector2 x = foot_at(path, t);
  std::ostringstream text;
  text.precision(6);
  text << "t = " << t << " s, point (x, y) = (" << x[0] << ", " << x[1] << ") m";
  return text.str();
}

}  // namespace

void CircleTrajectory::check_path(const CirclePath& path, const LegModel& leg, double duration,
                                  double singularity_threshold) {
  const double span = path.omega == 0.0 ? 0.0 : std::min(duration, path.period());
  const double l1 = leg.l1(), l2 = leg.l2();
  const double squares = l1 * l1 + l2 * l2, twice_product = 2.0 * l1 * l2;
  // |D| <= 1 (within reach) and |sin q2| >= threshold, i.e. |D| <= sqrt(1 - threshold^2), are
  // bands of |x|^2 = l1^2 + l2^2 + 2 l1 l2 D. A path that leaves the reach passes the
  // singularity first, unless it starts outside: the reach is the more basic refusal.
  const double singular_d = std::sqrt(std::max(0.0, 1.0 - singularity_threshold * singularity_threshold));
  std::ostringstream message;
  message.precision(6);
  message << "trajectory: the foot path ";
  // Each refusal names the first time and point, then the worst point from there on if it is
  // another.
  if (const auto out = first_excursion(path, span, (l1 - l2) * (l1 - l2), (l1 + l2) * (l1 + l2))) {
    const double first = foot_at(path, out->first_time).norm(), worst = foot_at(path, out->worst_time).norm();
    message << "is out of the master leg's reach ";
    if (out->worst_time == out->first_time) {
      message << "at " << point_text(path, out->first_time) << ": its distance from the hip, " << first
              << " m, is";
    } else {
      message << "from " << point_text(path, out->first_time) << ": its distance from the hip "
              << (out->beyond_farthest ? "grows" : "falls") << " to " << worst << " m at "
              << point_text(path, out->worst_time) << ",";
    }
    message << " outside [|l1 - l2|, l1 + l2] = [" << std::abs(l1 - l2) << ", " << l1 + l2 << "] m";
    throw PathError(message.str(), out->first_time, foot_at(path, out->first_time));
  }
  if (const auto singular = first_excursion(path, span, squares - twice_product * singular_d,
                                            squares + twice_product * singular_d)) {
    const auto sin_q2 = [&](double t) {
      const double d = (foot_at(path, t).squaredNorm() - squares) / twice_product;
      return std::sqrt(std::max(0.0, 1.0 - d * d));
    };
    message << "passes a knee singularity (" << (singular->beyond_farthest ? "straight" : "folded")
            << " knee, det J = 0) ";
    if (singular->worst_time == singular->first_time) {
      message << "at " << point_text(path, singular->first_time)
              << ": |sin q2| = " << sin_q2(singular->first_time) << " <";
    } else {
      message << "from " << point_text(path, singular->first_time) << ": |sin q2| falls to "
              << sin_q2(singular->worst_time) << " at " << point_text(path, singular->worst_time)
              << ", below";
    }
    message << " " << singularity_threshold;
    throw PathError(message.str(), singular->first_time, foot_at(path, singular->first_time));
  }
}

CircleTrajectory::CircleTrajectory(const CirclePath& path, const LegModel& leg, double duration,
                                   double singularity_threshold)
    : path_(path), leg_(leg) {
  check_path(path, leg, duration, singularity_threshold);
  // The foot goes round the same circle every period: a run longer than one revolution is
  // tabled over one, and q1 then gains 2 pi times the path's winding number about the hip
  // each revolution. With omega = 0 the foot stands still: its one point is the whole path.
  const double period = path.period();
  checked_span_ = path.omega == 0.0 ? 0.0 : std::min(duration, period);
  hip_inside_ = path.center.norm() < path.radius;
  center_angle_ = std::atan2(path.center[1], path.center[0]);
  revolves_ = duration > period;
  if (revolves_ && hip_inside_) winding_shift_ = path.omega > 0.0 ? kTurn : -kTurn;
  // q1(0) the principal value, in [-pi, pi], as the inverse kinematics gives it (kinematics.hpp).
  q1_offset_ = -kTurn * std::round(exact_evaluate(0.0).joints.q[0] / kTurn);
  if (checked_span_ > 0.0) {
    constexpr double kIntervalsPerRevolution = 1024.0;
    constexpr std::size_t kMaxIntervals = 65536;
    auto table_intervals =
        static_cast<std::size_t>(std::ceil(checked_span_ / period * kIntervalsPerRevolution));
    table_intervals = std::max<std::size_t>(table_intervals, 1);
    while (!build_table(table_intervals) && table_intervals < kMaxIntervals) table_intervals *= 2;
  }
}

double CircleTrajectory::foot_angle(double t, const Vector2& foot) const noexcept {
  // Measured from a direction that stays within 90 degrees of the foot's, so that atan2 never
  // wraps: the center's when the hip is outside the circle (center . x_d >= |c| (|c| - r) >= 0),
  // else the foot's own direction from the center, -u(omega t + phase), which turns with the
  // path ((-u) . x_d = r - center . u > 0).
  Vector2 axis;
  double axis_angle;
  if (hip_inside_) {
    axis = (foot - path_.center) / path_.radius;
    axis_angle = path_.omega * t + path_.phase + std::numbers::pi;
  } else {
    axis = path_.center;
    axis_angle = center_angle_;
  }
  return axis_angle + std::atan2(axis[0] * foot[1] - axis[1] * foot[0], axis.dot(foot));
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
  // The channels' values and time derivatives at the interval ends: q1 is continuous along
  // the path (exact_evaluate), so it is continuous across the table.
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
  // The constructor has checked the whole path (check_path): the clamp of D only absorbs rounding.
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
  // q1 continuous along the path: the principal value moved by the turns that bring it next
  // to foot angle - knee pi / 2, which is within pi / 2 of q1 (the header, hip_inside_).
  Vector2 q(std::atan2(sin_q1, cos_q1), std::atan2(trig.s2, trig.c2));
  const double estimate =
      foot_angle(t, state.foot) - (path_.knee >= 0 ? 0.5 : -0.5) * std::numbers::pi + q1_offset_;
  q[0] += kTurn * std::round((estimate - q[0]) * (1.0 / kTurn));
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
