#include "legsync/model/joint_trig.hpp"

#include <cmath>

#if defined(LEGSYNC_HAVE_LIBMVEC)
#include <immintrin.h>

// glibc's vector math library, by the names of the x86-64 vector function ABI (the names
// GCC's vectorizer calls): "b" SSE2, 2 lanes; "d" AVX2, 4 lanes. Declared here, as glibc's
// <math.h> declares them only under -ffast-math.
extern "C" {
__m128d _ZGVbN2v_sin(__m128d);
__m128d _ZGVbN2v_cos(__m128d);
__attribute__((target("avx2"))) __m256d _ZGVdN4v_sin(__m256d);
__attribute__((target("avx2"))) __m256d _ZGVdN4v_cos(__m256d);
}
#endif

namespace legsync {
namespace {

/// JointTrig from sin and cos of q1 and q2 (sin(q1 + q2) and cos(q1 + q2) by the sum rules,
/// as JointTrig's constructor).
JointTrig from_sines(double s1, double c1, double s2, double c2) noexcept {
  JointTrig trig;
  trig.s1 = s1;
  trig.c1 = c1;
  trig.s2 = s2;
  trig.c2 = c2;
  trig.s12 = s1 * c2 + c1 * s2;
  trig.c12 = c1 * c2 - s1 * s2;
  return trig;
}

#if defined(LEGSYNC_HAVE_LIBMVEC)
// The angles come in registers, not as an array: a 256-bit load of four doubles just stored one
// by one cannot be forwarded from the stores and stalls.
__attribute__((target("avx2"))) void avx2_sincos4(double a0, double a1, double a2, double a3, double* sines,
                                                  double* cosines) noexcept {
  const __m256d x = _mm256_set_pd(a3, a2, a1, a0);
  _mm256_storeu_pd(sines, _ZGVdN4v_sin(x));
  _mm256_storeu_pd(cosines, _ZGVdN4v_cos(x));
}

void sse2_sincos2(double a0, double a1, double* sines, double* cosines) noexcept {
  const __m128d x = _mm_set_pd(a1, a0);
  _mm_storeu_pd(sines, _ZGVbN2v_sin(x));
  _mm_storeu_pd(cosines, _ZGVbN2v_cos(x));
}

bool processor_has_avx2() noexcept {
  __builtin_cpu_init();  // may run before libgcc's own initialization (a static initializer)
  return __builtin_cpu_supports("avx2") != 0;
}

// Decided once, before main: no check, lock or branch on a guard variable in the loop.
const bool kAvx2 = processor_has_avx2();
#endif

void sincos4(double a0, double a1, double a2, double a3, double* sines, double* cosines) noexcept {
#if defined(LEGSYNC_HAVE_LIBMVEC)
  if (kAvx2) {
    avx2_sincos4(a0, a1, a2, a3, sines, cosines);
  } else {
    sse2_sincos2(a0, a1, sines, cosines);
    sse2_sincos2(a2, a3, sines + 2, cosines + 2);
  }
#else
  const double angles[4] = {a0, a1, a2, a3};
  internal::sincos4_scalar(angles, sines, cosines);
#endif
}

}  // namespace

void joint_trig_pair(const Vector2& qa, const Vector2& qb, JointTrig& a, JointTrig& b) noexcept {
  double s[4], c[4];
  sincos4(qa[0], qa[1], qb[0], qb[1], s, c);
  a = from_sines(s[0], c[0], s[1], c[1]);
  b = from_sines(s[2], c[2], s[3], c[3]);
}

JointTrig joint_trig(const Vector2& q) noexcept {
#if defined(LEGSYNC_HAVE_LIBMVEC)
  double s[2], c[2];
  sse2_sincos2(q[0], q[1], s, c);
  return from_sines(s[0], c[0], s[1], c[1]);
#else
  return JointTrig(q);
#endif
}

const char* joint_trig_implementation() noexcept {
#if defined(LEGSYNC_HAVE_LIBMVEC)
  return kAvx2 ? "libmvec avx2" : "libmvec sse2";
#else
  return "scalar";
#endif
}

namespace internal {

void sincos4_scalar(const double* angles, double* sines, double* cosines) noexcept {
  for (int i = 0; i < 4; ++i) {
    sines[i] = std::sin(angles[i]);
    cosines[i] = std::cos(angles[i]);
  }
}

bool sincos4_sse2(const double* angles, double* sines, double* cosines) noexcept {
#if defined(LEGSYNC_HAVE_LIBMVEC)
  sse2_sincos2(angles[0], angles[1], sines, cosines);
  sse2_sincos2(angles[2], angles[3], sines + 2, cosines + 2);
  return true;
#else
  (void)angles, (void)sines, (void)cosines;
  return false;
#endif
}

bool sincos4_avx2(const double* angles, double* sines, double* cosines) noexcept {
#if defined(LEGSYNC_HAVE_LIBMVEC)
  if (!kAvx2) return false;
  avx2_sincos4(angles[0], angles[1], angles[2], angles[3], sines, cosines);
  return true;
#else
  (void)angles, (void)sines, (void)cosines;
  return false;
#endif
}

}  // namespace internal
}  // namespace legsync
