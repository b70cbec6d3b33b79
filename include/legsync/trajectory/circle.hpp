// The circular foot path of SCENARIO.md, mapped to joint space by inverse kinematics.
#pragma once

#include <Eigen/StdVector>
#include <stdexcept>
#include <string>
#include <vector>

#include "legsync/model/kinematics.hpp"
#include "legsync/trajectory/joint_reference.hpp"

namespace legsync {

/// x_d(t) = center - radius [cos(omega t + phase), sin(omega t + phase)] (SCENARIO.md).
struct CirclePath {
  Vector2 center = {0.5, -1.0};  ///< m, in the hip frame
  double radius = 0.4;           ///< m, > 0
  double omega = 0.0;            ///< rad/s
  double phase = 0.0;            ///< rad
  int knee = 1;                  ///< inverse-kinematics branch b, +1 or -1 (MODEL.md)

  /// Foot position, velocity and acceleration at time t (m, m/s, m/s^2).
  void foot(double t, Vector2& x, Vector2& dx, Vector2& ddx) const noexcept;
  /// 2 pi / |omega|, s (infinite for omega = 0).
  [[nodiscard]] double period() const noexcept;

  /// Every field equal (a sweep's runs share a trajectory built from an equal path).
  friend bool operator==(const CirclePath& a, const CirclePath& b) = default;
};

/// A path that cannot be followed: names the time and the point.
class PathError : public std::invalid_argument {
 public:
  PathError(const std::string& message, double time, const Vector2& point)
      : std::invalid_argument(message), time_(time), point_(point) {}
  [[nodiscard]] double time() const noexcept { return time_; }
  [[nodiscard]] const Vector2& point() const noexcept { return point_; }

 private:
  double time_;
  Vector2 point_;
};

/// The circle in joint space for one leg over [0, duration]: q_d by inverse kinematics
/// with q1 continuous along the path, dq_d = J^-1 dx_d, ddq_d = J^-1 (ddx_d - dJ dq_d)
/// (MODEL.md, "Kinematics"). The constructor checks the whole path (check_path) and throws
/// PathError if the leg cannot follow it.
class CircleTrajectory {
 public:
  CircleTrajectory(const CirclePath& path, const LegModel& leg, double duration,
                   double singularity_threshold = kDefaultSingularityThreshold);

  /// Throws PathError if the foot path over [0, duration] leaves the leg's reach (|D| > 1,
  /// MODEL.md) or comes within `singularity_threshold` of a knee singularity (|sin q2| below
  /// it), naming the first time it does, the point there and the worst point after it. Exact,
  /// not sampled: on a circle the foot's squared distance from the hip is
  /// |center|^2 + radius^2 - 2 radius |center| cos(omega t + phase - angle of center), and D
  /// (so |sin q2|) is a function of it, so the first time each bound is crossed is an arccosine.
  /// A run longer than one revolution goes round the same circle again, so it is checked over one.
  static void check_path(const CirclePath& path, const LegModel& leg, double duration,
                         double singularity_threshold = kDefaultSingularityThreshold);

  /// The desired state at t, checked in [0, duration]: from the path table (below) where it
  /// holds, else by inverse kinematics (exact_evaluate).
  [[nodiscard]] DesiredState evaluate(double t) const noexcept;
  /// The desired state by the inverse kinematics of the circle itself (MODEL.md, "Kinematics").
  [[nodiscard]] DesiredState exact_evaluate(double t) const noexcept;
  /// Whether evaluate() reads the path table (false: every call is exact_evaluate).
  [[nodiscard]] bool has_table() const noexcept { return !table_.empty(); }
  /// The table's intervals over the checked span (0 without a table).
  [[nodiscard]] std::size_t table_intervals() const noexcept { return table_.size(); }
  /// The largest difference found between the table and exact_evaluate when it was built, at
  /// each interval's middle: q (rad), dq (rad/s), ddq (rad/s^2) and the foot (m).
  struct TableError {
    double q = 0.0, dq = 0.0, ddq = 0.0, foot = 0.0;
  };
  [[nodiscard]] const TableError& table_error() const noexcept { return table_error_; }

  /// The table's acceptance: at every interval's middle, q and the foot within 1e-12 (rad, m),
  /// dq within 1e-10 and ddq within 1e-8 times (1 + their largest magnitude on the path).
  static constexpr double kTableAngleTolerance = 1e-12;
  static constexpr double kTableVelocityTolerance = 1e-10;
  static constexpr double kTableAccelerationTolerance = 1e-8;
  [[nodiscard]] const CirclePath& path() const noexcept { return path_; }
  [[nodiscard]] double period() const noexcept { return path_.period(); }

 private:
  CirclePath path_;
  LegModel leg_;
  double checked_span_;         // min(duration, period), 0 for omega = 0: the span checked and tabled, s
  bool revolves_ = false;       // the run is longer than one revolution
  double winding_shift_ = 0.0;  // q1's gain over one revolution (2 pi w), rad
  // q1 is made continuous along the path without sampling it: q1 = (the foot's angle about the
  // hip) - atan2(l2 s2, l1 + l2 c2), where the second angle stays within (0, pi) (knee +1) or
  // (-pi, 0) (knee -1) as s2 keeps its sign on a checked path, and the foot's angle is
  // continuous in closed form (foot_angle). It turns once per revolution if the hip is inside
  // the circle (winding number 1), else not at all.
  bool hip_inside_ = false;    // |center| < radius
  double center_angle_ = 0.0;  // atan2 of the center, rad
  double q1_offset_ = 0.0;     // a multiple of 2 pi: q1(0) is the principal value (in [-pi, pi])
  /// The foot's angle about the hip at `foot` = x_d(t), continuous in t, rad.
  [[nodiscard]] double foot_angle(double t, const Vector2& foot) const noexcept;

  // The path table. The desired state is a function of time alone, and the same one in every
  // right-hand side, output row and run of a sweep: evaluating it (a sine, a cosine, two atan2,
  // a square root) was 40 % of a Rosenbrock run of the paper scenario. So the checked span is
  // cut into intervals of at most 1/1024 of a revolution, and on each the channels q1
  // (unwrapped), q2, x_d, y_d are the quintic Hermite polynomials through their exact values,
  // first and second derivatives at both ends: exact at the ends, O(h^6) between. The
  // constructor compares them with exact_evaluate at every interval's middle and halves the
  // intervals (at most 65536) until kTable*Tolerance hold, or builds no table.
  using TableInterval = Eigen::Matrix<double, 4, 6>;  // channel x power of theta
  std::vector<TableInterval, Eigen::aligned_allocator<TableInterval>> table_;
  double table_spacing_ = 0.0;          // s
  double table_inverse_spacing_ = 0.0;  // 1/s
  TableError table_error_;
  [[nodiscard]] DesiredState table_evaluate(std::size_t interval, double theta,
                                            double q1_shift) const noexcept;
  bool build_table(std::size_t intervals);
};

}  // namespace legsync
