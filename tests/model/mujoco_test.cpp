// Checks legsync's rigid-body dynamics against an independent engine, MuJoCo: the same leg,
// built from its physical parameters as an MJCF model, must give the same inverse dynamics,
// mass matrix, bias and gravity forces, and forward dynamics. MODEL.md asks for this because
// the algebraic identities (H symmetric positive definite, dH - 2C skew, energy conservation)
// all pass for a leg whose inertia and gravity describe mirrored centres of mass (a wrong sign
// of eta); only an independent engine with delta_e != 0 catches that, and the negative control
// below proves this test does.

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <memory>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "legsync/model/dynamics.hpp"
#include "legsync/model/leg_model.hpp"
#include "legsync/model/leg_parameters.hpp"

namespace legsync {
namespace {

// Both sides are double-precision evaluations of the same closed-form physics, so they agree
// to rounding; 1e-9 leaves room for the different operation orders without hiding any
// modelling error (the wrong COM sign below is off by more than 1e-3).
constexpr double kTolerance = 1e-9;
constexpr int kStatesPerLeg = 200;

/// Where the MJCF model puts the shank's centre of mass relative to its axis. MODEL.md measures
/// delta_e clockwise; the counter-clockwise variant is the deliberately wrong negative control.
enum class ComSide { kClockwise, kCounterClockwise };

/// |actual - expected|_max / max(1, |expected|_max), over all coefficients: a relative error for
/// large values that degrades gracefully to an absolute one where the expected value is near 0.
template <typename T>
double relative_error(const T& actual, const T& expected) {
  return (actual - expected).template lpNorm<Eigen::Infinity>() /
         std::max(1.0, expected.template lpNorm<Eigen::Infinity>());
}

/// The MJCF text of the leg. Each hinge rotates about +z (out of the x-y plane), so a positive
/// joint angle is counter-clockwise as in MODEL.md, and qpos = 0 lays the thigh along +x.
std::string leg_mjcf(const PhysicalLegParameters& leg, ComSide side) {
  // Only Izz enters planar motion (the angular velocity stays along z, a principal axis, so the
  // gyroscopic term vanishes). MuJoCo rejects diagonal inertias that break the triangle
  // inequality A + B >= C, which rules out tiny x/y values; a thin lamina in the x-y plane
  // (Ixx = Iyy = Izz / 2, the perpendicular-axis theorem) satisfies it exactly, and its unequal
  // entries would reveal any reordering of the principal axes by the compiler.
  const auto inertial = [](double x, double y, double mass, double izz) {
    std::ostringstream out;
    out << std::setprecision(17) << "<inertial pos=\"" << x << ' ' << y << " 0\" mass=\"" << mass
        << "\" diaginertia=\"" << izz / 2.0 << ' ' << izz / 2.0 << ' ' << izz << "\"/>";
    return out.str();
  };
  // Clockwise delta_e puts the shank COM at angle -delta_e from the shank axis (body x).
  const double com_angle = side == ComSide::kClockwise ? -leg.delta_e : leg.delta_e;
  std::ostringstream xml;
  xml << std::setprecision(17);
  // The compiler settings are MuJoCo's defaults except inertiafromgeom, spelled out so that no
  // default can rescale or rebalance the inertias we give; the flags switch off every force
  // besides gravity and qfrc_applied (there are no contacts, limits, actuators or springs anyway).
  xml << "<mujoco model=\"legsync_leg\">"
      << "<compiler inertiafromgeom=\"false\" boundmass=\"0\" boundinertia=\"0\""
      << " balanceinertia=\"false\"/>"
      << "<option gravity=\"0 " << -kStandardGravity << " 0\">"
      << "<flag constraint=\"disable\" passive=\"disable\" actuation=\"disable\"/>"
      << "</option>"
      << "<worldbody>"
      << "<body name=\"thigh\">"
      << "<joint name=\"hip\" type=\"hinge\" axis=\"0 0 1\"/>" << inertial(leg.lc1, 0.0, leg.m1, leg.I1)
      << "<body name=\"shank\" pos=\"" << leg.l1 << " 0 0\">"
      << "<joint name=\"knee\" type=\"hinge\" axis=\"0 0 1\"/>"
      << inertial(leg.lce * std::cos(com_angle), leg.lce * std::sin(com_angle), leg.me, leg.Ie)
      << "</body></body></worldbody></mujoco>";
  return xml.str();
}

struct ModelDeleter {
  void operator()(mjModel* model) const { mj_deleteModel(model); }
};
struct DataDeleter {
  void operator()(mjData* data) const { mj_deleteData(data); }
};

/// A leg compiled by MuJoCo, loaded from memory through MuJoCo's virtual file system (no
/// temporary files, so parallel test runs cannot collide).
class MujocoLeg {
 public:
  MujocoLeg(const PhysicalLegParameters& leg, ComSide side) {
    const std::string xml = leg_mjcf(leg, side);
    const auto vfs = std::make_unique<mjVFS>();  // ~2 MB of fixed tables: keep it off the stack
    mj_defaultVFS(vfs.get());
    if (mj_makeEmptyFileVFS(vfs.get(), "leg.xml", static_cast<int>(xml.size())) != 0) {
      throw std::runtime_error("mj_makeEmptyFileVFS failed");
    }
    std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), "leg.xml")], xml.data(), xml.size());
    char error[1000] = "";
    model_.reset(mj_loadXML("leg.xml", vfs.get(), error, sizeof error));
    mj_deleteVFS(vfs.get());
    if (!model_) throw std::runtime_error(std::string("mj_loadXML: ") + error + "\n" + xml);
    data_.reset(mj_makeData(model_.get()));
  }

  [[nodiscard]] const mjModel& model() const { return *model_; }

  /// What mj_inverse computes from one state.
  struct Inverse {
    Vector2 tau;   ///< qfrc_inverse
    Matrix2 H;     ///< the mass matrix, expanded by mj_fullM
    Vector2 bias;  ///< qfrc_bias = C(q, dq) dq + g(q)
  };

  [[nodiscard]] Inverse inverse(const Vector2& q, const Vector2& dq, const Vector2& ddq) {
    set_state(q, dq);
    std::copy(ddq.begin(), ddq.end(), data_->qacc);
    mj_inverse(model_.get(), data_.get());
    Inverse result;
    result.tau = Eigen::Map<const Vector2>(data_->qfrc_inverse);
    // mj_fullM writes row-major; H is symmetric, so the storage order cannot matter.
    mj_fullM(model_.get(), result.H.data(), data_->qM);
    result.bias = Eigen::Map<const Vector2>(data_->qfrc_bias);
    return result;
  }

  /// qfrc_bias at rest, which is the gravity force alone.
  [[nodiscard]] Vector2 gravity(const Vector2& q) {
    set_state(q, Vector2::Zero());
    mj_forward(model_.get(), data_.get());
    return Eigen::Map<const Vector2>(data_->qfrc_bias);
  }

  /// The acceleration mj_forward finds under the joint torques tau.
  [[nodiscard]] Vector2 forward(const Vector2& q, const Vector2& dq, const Vector2& tau) {
    set_state(q, dq);
    std::copy(tau.begin(), tau.end(), data_->qfrc_applied);
    mj_forward(model_.get(), data_.get());
    return Eigen::Map<const Vector2>(data_->qacc);
  }

 private:
  // Every input a call reads is overwritten here, so calls never see each other's leftovers.
  void set_state(const Vector2& q, const Vector2& dq) {
    std::copy(q.begin(), q.end(), data_->qpos);
    std::copy(dq.begin(), dq.end(), data_->qvel);
    std::fill_n(data_->qfrc_applied, model_->nv, 0.0);
  }

  std::unique_ptr<mjModel, ModelDeleter> model_;
  std::unique_ptr<mjData, DataDeleter> data_;
};

/// The paper's master leg (MODEL.md) with a chosen COM angle.
PhysicalLegParameters master_leg(double delta_e) {
  return {.m1 = 1.0,
          .l1 = 1.0,
          .lc1 = 0.5,
          .I1 = 1.0 / 12.0,
          .me = 3.0,
          .lce = 1.0,
          .Ie = 0.4,
          .delta_e = delta_e,
          .l2 = 1.0};
}

double uniform(std::mt19937& rng, double low, double high) {
  return std::uniform_real_distribution<double>(low, high)(rng);
}

Vector2 uniform2(std::mt19937& rng, double bound) {
  return {uniform(rng, -bound, bound), uniform(rng, -bound, bound)};
}

/// A random physical leg; `sign` fixes the side of delta_e so both sides are always covered.
PhysicalLegParameters random_leg(std::mt19937& rng, double sign) {
  PhysicalLegParameters leg;
  leg.m1 = uniform(rng, 0.5, 5.0);
  leg.l1 = uniform(rng, 0.3, 1.2);
  leg.lc1 = uniform(rng, 0.1, 1.0) * leg.l1;
  leg.I1 = uniform(rng, 0.01, 0.5);
  leg.me = uniform(rng, 0.5, 5.0);
  leg.lce = uniform(rng, 0.1, 1.0);
  leg.Ie = uniform(rng, 0.01, 0.5);
  leg.delta_e = sign * uniform(rng, 0.05, 0.6);
  leg.l2 = uniform(rng, 0.3, 1.2);
  return leg;
}

/// The worst relative error (see relative_error) of each quantity over a sweep of states.
struct Disagreement {
  double inverse_dynamics = 0.0;
  double inertia = 0.0;
  double bias = 0.0;
  double gravity = 0.0;
  double forward_dynamics = 0.0;

  void include(const Disagreement& other) {
    inverse_dynamics = std::max(inverse_dynamics, other.inverse_dynamics);
    inertia = std::max(inertia, other.inertia);
    bias = std::max(bias, other.bias);
    gravity = std::max(gravity, other.gravity);
    forward_dynamics = std::max(forward_dynamics, other.forward_dynamics);
  }
};

std::ostream& operator<<(std::ostream& out, const Disagreement& d) {
  return out << "inverse dynamics " << d.inverse_dynamics << ", inertia " << d.inertia << ", bias " << d.bias
             << ", gravity " << d.gravity << ", forward dynamics " << d.forward_dynamics;
}

/// Compares legsync with MuJoCo at `states` random states drawn from `rng`. Joint angles cover
/// the full circle, so every sign of every sine and cosine in H, C and g is exercised.
Disagreement compare(const LegModel& ours, MujocoLeg& engine, std::mt19937& rng, int states) {
  Disagreement worst;
  for (int i = 0; i < states; ++i) {
    const Vector2 q = uniform2(rng, std::numbers::pi);
    const Vector2 dq = uniform2(rng, 4.0);
    const Vector2 ddq = uniform2(rng, 10.0);
    const Vector2 tau = uniform2(rng, 50.0);
    const JointTrig trig(q);
    const MujocoLeg::Inverse theirs = engine.inverse(q, dq, ddq);
    Disagreement here;
    here.inverse_dynamics = relative_error(theirs.tau, inverse_dynamics(ours, q, dq, ddq));
    here.inertia = relative_error(theirs.H, inertia(ours, trig));
    here.bias =
        relative_error(theirs.bias, Vector2(coriolis(ours, trig, dq) * dq + legsync::gravity(ours, trig)));
    here.gravity = relative_error(engine.gravity(q), legsync::gravity(ours, trig));
    here.forward_dynamics = relative_error(engine.forward(q, dq, tau), forward_dynamics(ours, q, dq, tau));
    worst.include(here);
  }
  return worst;
}

/// Every quantity within kTolerance.
void expect_agreement(const Disagreement& worst) {
  EXPECT_LE(worst.inverse_dynamics, kTolerance) << worst;
  EXPECT_LE(worst.inertia, kTolerance) << worst;
  EXPECT_LE(worst.bias, kTolerance) << worst;
  EXPECT_LE(worst.gravity, kTolerance) << worst;
  EXPECT_LE(worst.forward_dynamics, kTolerance) << worst;
}

// MuJoCo must compile exactly the leg we wrote, with nothing but gravity acting on it: no
// inertia altered by the compiler and no damping, armature, friction, springs or limits.
TEST(MujocoLegTest, CompiledModelIsTheLegAsWritten) {
  const PhysicalLegParameters leg = master_leg(0.3);
  const MujocoLeg engine(leg, ComSide::kClockwise);
  const mjModel& m = engine.model();
  ASSERT_EQ(m.nq, 2);
  ASSERT_EQ(m.nv, 2);
  ASSERT_EQ(m.nbody, 3);  // the world, the thigh and the shank
  EXPECT_EQ(m.ngeom, 0);
  EXPECT_EQ(m.nu, 0);
  EXPECT_EQ(m.neq, 0);
  EXPECT_EQ(m.opt.disableflags & mjDSBL_GRAVITY, 0);
  EXPECT_NE(m.opt.disableflags & mjDSBL_CONSTRAINT, 0);
  EXPECT_NE(m.opt.disableflags & mjDSBL_PASSIVE, 0);
  EXPECT_DOUBLE_EQ(m.opt.gravity[1], -kStandardGravity);
  EXPECT_EQ(m.opt.gravity[0], 0.0);
  EXPECT_EQ(m.opt.gravity[2], 0.0);
  for (int j = 0; j < m.nv; ++j) {
    EXPECT_EQ(m.dof_damping[j], 0.0);
    EXPECT_EQ(m.dof_armature[j], 0.0);
    EXPECT_EQ(m.dof_frictionloss[j], 0.0);
    EXPECT_EQ(m.jnt_stiffness[j], 0.0);
    EXPECT_EQ(m.jnt_limited[j], 0);
  }
  const double expected[2][5] = {
      // mass, COM x, COM y, Izz, and Ixx = Iyy of the lamina, in the body frame
      {leg.m1, leg.lc1, 0.0, leg.I1, leg.I1 / 2.0},
      {leg.me, leg.lce * std::cos(leg.delta_e), -leg.lce * std::sin(leg.delta_e), leg.Ie, leg.Ie / 2.0}};
  for (int b = 1; b <= 2; ++b) {
    const double* e = expected[b - 1];
    EXPECT_DOUBLE_EQ(m.body_mass[b], e[0]) << "body " << b;
    EXPECT_DOUBLE_EQ(m.body_ipos[3 * b + 0], e[1]) << "body " << b;
    EXPECT_DOUBLE_EQ(m.body_ipos[3 * b + 1], e[2]) << "body " << b;
    EXPECT_EQ(m.body_ipos[3 * b + 2], 0.0) << "body " << b;
    EXPECT_DOUBLE_EQ(m.body_inertia[3 * b + 0], e[4]) << "body " << b;
    EXPECT_DOUBLE_EQ(m.body_inertia[3 * b + 1], e[4]) << "body " << b;
    EXPECT_DOUBLE_EQ(m.body_inertia[3 * b + 2], e[3]) << "body " << b;
    // An identity inertial frame: the principal axes were neither rotated nor permuted.
    EXPECT_EQ(m.body_iquat[4 * b + 0], 1.0) << "body " << b;
    for (int k = 1; k < 4; ++k) EXPECT_EQ(m.body_iquat[4 * b + k], 0.0) << "body " << b;
  }
  EXPECT_DOUBLE_EQ(m.body_pos[3 * 2 + 0], leg.l1);  // the knee, at l1 along the thigh
}

// The hand-checked values of MODEL.md validate the MJCF construction itself, independently of
// legsync's formulas.
TEST(MujocoLegTest, ReproducesModelMdHandValues) {
  const Vector2 q(-1.2, 0.9);
  const Vector2 dq(0.7, -1.3);
  const Vector2 ddq(2.5, -1.5);
  MujocoLeg tilted(master_leg(0.3), ComSide::kClockwise);
  EXPECT_LE(relative_error(tilted.inverse(q, dq, ddq).tau, Vector2(57.3507485012575, 34.7096686945051)),
            kTolerance);
  MujocoLeg straight(master_leg(0.0), ComSide::kClockwise);
  EXPECT_LE(relative_error(straight.inverse(q, dq, ddq).tau, Vector2(59.1228418698532, 37.329118194149)),
            kTolerance);
}

TEST(MujocoLegTest, DynamicsAgreeWithMujoco) {
  std::mt19937 rng(20240611);
  std::vector<PhysicalLegParameters> legs = {master_leg(0.3)};
  for (int i = 0; i < 8; ++i) legs.push_back(random_leg(rng, i % 2 == 0 ? 1.0 : -1.0));
  Disagreement overall;
  for (std::size_t i = 0; i < legs.size(); ++i) {
    const LegModel ours = LegModel::from_physical(legs[i]);
    MujocoLeg engine(legs[i], ComSide::kClockwise);
    const Disagreement worst = compare(ours, engine, rng, kStatesPerLeg);
    SCOPED_TRACE(::testing::Message() << "leg " << i << " (delta_e = " << legs[i].delta_e << ")");
    expect_agreement(worst);
    overall.include(worst);
  }
  // Printed so a run documents how much margin the tolerance has.
  std::cout << "worst relative error over " << legs.size() << " legs x " << kStatesPerLeg
            << " states: " << overall << '\n';
}

// Negative control: a shank COM mirrored about the shank axis (delta_e counter-clockwise, i.e.
// eta of the wrong sign) must fail the very comparison above by orders of magnitude, so the
// test can catch the error the algebraic identities cannot. The mirrored model is exactly
// legsync's leg with -delta_e, which shows the control changes nothing but that sign.
TEST(MujocoLegTest, WrongComSignIsDetected) {
  std::mt19937 rng(20240612);
  const PhysicalLegParameters leg = master_leg(0.3);
  MujocoLeg mirrored(leg, ComSide::kCounterClockwise);
  const Disagreement wrong = compare(LegModel::from_physical(leg), mirrored, rng, kStatesPerLeg);
  std::cout << "worst relative error with the wrong COM sign: " << wrong << '\n';
  EXPECT_GT(wrong.inverse_dynamics, 1e6 * kTolerance);
  EXPECT_GT(wrong.inertia, 1e6 * kTolerance);
  EXPECT_GT(wrong.bias, 1e6 * kTolerance);
  EXPECT_GT(wrong.gravity, 1e6 * kTolerance);
  EXPECT_GT(wrong.forward_dynamics, 1e6 * kTolerance);

  PhysicalLegParameters flipped = leg;
  flipped.delta_e = -leg.delta_e;
  expect_agreement(compare(LegModel::from_physical(flipped), mirrored, rng, kStatesPerLeg));
}

}  // namespace
}  // namespace legsync
