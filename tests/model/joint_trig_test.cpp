// The joints' trigonometry through glibc's vector math library agrees with std::sin and
// std::cos to a few units in the last place, whichever variant this processor runs.
#include "legsync/model/joint_trig.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

namespace legsync {
namespace {

std::vector<double> angles() {
  std::vector<double> values;
  for (double a = -20.0; a <= 20.0; a += 0.0137) values.push_back(a);
  // Unwrapped hip angles of long runs, and the exact values that round badly.
  for (double a : {1e3 + 0.1, -4.2e4, 1e5 / 3.0, std::numbers::pi / 2, std::numbers::pi, 0.0, -0.0, 1e-300})
    values.push_back(a);
  return values;
}

// glibc's manual: at most 4 ulp for the vector functions; |sin|, |cos| <= 1, so 4 ulp <= 4 eps.
constexpr double kSineTolerance = 4.0 * std::numeric_limits<double>::epsilon();

TEST(JointTrig, PairAgreesWithTheScalarFunctions) {
  const std::vector<double> a = angles();
  double worst = 0.0, worst_sum = 0.0;
  for (std::size_t i = 0; i + 3 < a.size(); i += 3) {
    const Vector2 qa(a[i], a[i + 1]), qb(a[i + 2], a[i + 3]);
    JointTrig ta, tb;
    joint_trig_pair(qa, qb, ta, tb);
    for (const auto& [trig, q] : {std::pair{ta, qa}, std::pair{tb, qb}}) {
      const JointTrig exact(q);
      for (double d : {trig.s1 - exact.s1, trig.c1 - exact.c1, trig.s2 - exact.s2, trig.c2 - exact.c2})
        worst = std::max(worst, std::abs(d));
      // The sum rules (as JointTrig's) on values each within 4 ulp: within about three times that.
      worst_sum = std::max({worst_sum, std::abs(trig.s12 - exact.s12), std::abs(trig.c12 - exact.c12)});
    }
    const JointTrig single = joint_trig(qa);
    EXPECT_NEAR(single.s1, std::sin(qa[0]), kSineTolerance);
    EXPECT_NEAR(single.c2, std::cos(qa[1]), kSineTolerance);
  }
  EXPECT_LE(worst, kSineTolerance) << joint_trig_implementation();
  EXPECT_LE(worst_sum, 4.0 * kSineTolerance) << joint_trig_implementation();
}

TEST(JointTrig, EveryVariantThisProcessorRunsAgreesWithTheScalarOne) {
  const std::string implementation = joint_trig_implementation();
  EXPECT_TRUE(implementation == "libmvec avx2" || implementation == "libmvec sse2" ||
              implementation == "scalar");
  const std::vector<double> a = angles();
  for (auto variant : {&internal::sincos4_sse2, &internal::sincos4_avx2}) {
    for (std::size_t i = 0; i + 3 < a.size(); i += 4) {
      double s[4], c[4], s_exact[4], c_exact[4];
      internal::sincos4_scalar(&a[i], s_exact, c_exact);
      if (!variant(&a[i], s, c)) break;  // not built or not this processor
      for (int k = 0; k < 4; ++k) {
        ASSERT_NEAR(s[k], s_exact[k], kSineTolerance) << a[i + k];
        ASSERT_NEAR(c[k], c_exact[k], kSineTolerance) << a[i + k];
      }
    }
  }
}

}  // namespace
}  // namespace legsync
