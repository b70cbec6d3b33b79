// The joints' sines and cosines, the costliest part of a leg's dynamics, computed for both
// legs of the closed loop at once.
#pragma once

#include "legsync/model/dynamics.hpp"

namespace legsync {

/// JointTrig of two legs at once: one 4-wide sine and one 4-wide cosine of (a1, a2, b1, b2)
/// from glibc's vector math library (libmvec: AVX2 where the processor has it, else SSE2)
/// where legsync was built with it (x86-64 with glibc), else std::sin and std::cos.
/// libmvec's results are within 4 units in the last place of the exact values (glibc's
/// manual), the scalar functions' within 1; tests/model/joint_trig_test.cpp holds the two
/// within 4 eps. Measured in a scratch program on this project's 2-core machine (AVX2): 8.8 ns
/// for the four angles in a tight loop against 72 ns for the scalar functions, 26 against 45 ns
/// when each call waits for the last. Allocation-free, lock-free, noexcept.
void joint_trig_pair(const Vector2& qa, const Vector2& qb, JointTrig& a, JointTrig& b) noexcept;

/// One leg's JointTrig, with the 2-wide functions where available.
[[nodiscard]] JointTrig joint_trig(const Vector2& q) noexcept;

/// Which implementation the two functions use: "libmvec avx2", "libmvec sse2" or "scalar".
[[nodiscard]] const char* joint_trig_implementation() noexcept;

namespace internal {
/// sin and cos of four angles by the scalar functions, and (where built) by each libmvec
/// variant the processor runs; for the tests, which compare them. False: not available here.
void sincos4_scalar(const double* angles, double* sines, double* cosines) noexcept;
bool sincos4_sse2(const double* angles, double* sines, double* cosines) noexcept;
bool sincos4_avx2(const double* angles, double* sines, double* cosines) noexcept;
}  // namespace internal

}  // namespace legsync
