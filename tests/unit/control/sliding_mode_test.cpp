#include "robosync/control/sliding_mode.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace robosync::control {
namespace {

// Seed B's options with the terms a case does not look at switched off, so each test sees one
// branch of (6) alone.
SlidingModeOptions only(double alpha, double beta, double gamma, double m1s, double m1u, double m21) {
  SlidingModeOptions o;
  o.alpha = Vector2::Constant(alpha);
  o.beta = Vector2::Constant(beta);
  o.gamma = Vector2::Constant(gamma);
  o.m1_toward = Vector2::Constant(m1s);
  o.m1_away = Vector2::Constant(m1u);
  o.m21 = Vector2::Constant(m21);
  return o;
}

// c = 5.5: with e = 0.1, ė = +0.1 gives s = 0.65 (s e > 0), ė = −1 gives s = −0.45 (s e < 0).

TEST(SlidingModeLaw, PsiDIsAlphaWhenSETimesIsPositiveAndMinusAlphaWhenNegative) {
  const SlidingModeOptions o = only(-9.5, 0, 0, 0, 0, 0);

  EXPECT_DOUBLE_EQ(SlidingModeController::switching_law(o, 0, 0.1, 0.1, 0, 0, 0), -9.5 * 0.1);    // s e > 0
  EXPECT_DOUBLE_EQ(SlidingModeController::switching_law(o, 0, 0.1, -1.0, 0, 0, 0), 9.5 * 0.1);    // s e < 0
  EXPECT_DOUBLE_EQ(SlidingModeController::switching_law(o, 0, -0.1, -0.1, 0, 0, 0), 9.5 * 0.1);  // s e > 0, e < 0
  EXPECT_DOUBLE_EQ(SlidingModeController::switching_law(o, 0, -0.1, 1.0, 0, 0, 0), -9.5 * 0.1);  // s e < 0, e < 0
}

TEST(SlidingModeLaw, PsiThetaDotDIsBetaBySignOfSTimesEdot) {
  const SlidingModeOptions o = only(0, 1.5, 0, 0, 0, 0);
  const double thd_d = 2.0;

  EXPECT_DOUBLE_EQ(SlidingModeController::switching_law(o, 0, 0.1, 0.1, 0, thd_d, 0), 1.5 * thd_d);   // s ė > 0
  EXPECT_DOUBLE_EQ(SlidingModeController::switching_law(o, 0, 0.1, -1.0, 0, thd_d, 0), 1.5 * thd_d);  // s < 0, ė < 0
  EXPECT_DOUBLE_EQ(SlidingModeController::switching_law(o, 0, 0.1, -0.1, 0, thd_d, 0), -1.5 * thd_d);  // s > 0, ė < 0
  EXPECT_DOUBLE_EQ(SlidingModeController::switching_law(o, 0, -0.1, 0.1, 0, thd_d, 0), -1.5 * thd_d);  // s < 0, ė > 0
}

TEST(SlidingModeLaw, PsiThetaDDotDIsGammaBySignOfSTimesEddot) {
  const SlidingModeOptions o = only(0, 0, 0.08, 0, 0, 0);
  const double thdd_d = -3.0;

  EXPECT_DOUBLE_EQ(SlidingModeController::switching_law(o, 1, 0.1, 0.1, 4.0, 0, thdd_d), 0.08 * thdd_d);    // s ë > 0
  EXPECT_DOUBLE_EQ(SlidingModeController::switching_law(o, 1, 0.1, 0.1, -4.0, 0, thdd_d), -0.08 * thdd_d);  // s ë < 0
  EXPECT_DOUBLE_EQ(SlidingModeController::switching_law(o, 1, 0.1, -1.0, -4.0, 0, thdd_d), 0.08 * thdd_d);  // both < 0
}

TEST(SlidingModeLaw, SwitchedOnTheReferenceANegativeBetaAndGammaAlwaysPushSTowardTheLine) {
  // (7) carries −s (B θ̇_d + J θ̈_d)/J: with ψ = β sgn(s θ̇_d) and β < 0 the term is −|β θ̇_d| sgn(s),
  // against s whatever the sign of θ̇_d (and likewise γ with θ̈_d); ė and ë play no part.
  SlidingModeOptions o = only(0, -1.766, -0.082, 0, 0, 0);
  o.feed_forward_switch = FeedForwardSwitch::Reference;
  const double e = 0.1;

  for (const double thd_d : {2.0, -2.0}) {
    for (const double ed : {0.1, -0.2}) {  // s = 0.65 and 0.35 > 0, ė of either sign
      EXPECT_DOUBLE_EQ(SlidingModeController::switching_law(o, 0, e, ed, 0, thd_d, 0), -1.766 * 2.0) << thd_d << " " << ed;
    }
    EXPECT_DOUBLE_EQ(SlidingModeController::switching_law(o, 0, e, -1.0, 0, thd_d, 0), 1.766 * 2.0) << thd_d;  // s < 0
  }
  for (const double thdd_d : {3.0, -3.0}) {
    EXPECT_DOUBLE_EQ(SlidingModeController::switching_law(o, 0, e, 0.1, 4.0, 0, thdd_d), -0.082 * 3.0) << thdd_d;
    EXPECT_DOUBLE_EQ(SlidingModeController::switching_law(o, 0, e, -1.0, -4.0, 0, thdd_d), 0.082 * 3.0) << thdd_d;
  }
}

TEST(SlidingModeLaw, AConstantFeedForwardIsBetaThetaDotDPlusGammaThetaDDotDOnBothSidesOfTheLine) {
  SlidingModeOptions o = only(0, 1.766, 0.0416, 0, 0, 0);  // B/k, J/k of link 1
  o.feed_forward_switch = FeedForwardSwitch::Constant;

  for (const double ed : {0.1, -1.0, -0.55}) {  // s > 0, s < 0, s = 0
    EXPECT_DOUBLE_EQ(SlidingModeController::switching_law(o, 0, 0.1, ed, 0.3, 2.0, -3.0), 1.766 * 2.0 - 0.0416 * 3.0) << ed;
  }
}

TEST(SlidingModeLaw, PsiFUsesM1uAwayFromTheLineAndM1sTowardItWithTheSignOfS) {
  const SlidingModeOptions o = only(0, 0, 0, -2.5, -3.5, -0.2);
  const double e = 0.1;

  // s > 0, s e > 0: u_f⁻ = M1u + M21 |e|
  EXPECT_DOUBLE_EQ(SlidingModeController::switching_law(o, 0, e, 0.1, 0, 0, 0), -3.5 - 0.2 * e);
  // s < 0, s e < 0: u_f⁺ = −M1s − M21 |e|
  EXPECT_DOUBLE_EQ(SlidingModeController::switching_law(o, 0, e, -1.0, 0, 0, 0), 2.5 + 0.2 * e);
  // s < 0, s e > 0 (e < 0): −M1u − M21 |e|
  EXPECT_DOUBLE_EQ(SlidingModeController::switching_law(o, 0, -e, -0.1, 0, 0, 0), 3.5 + 0.2 * e);
  // s > 0, s e < 0 (e < 0): M1s + M21 |e|
  EXPECT_DOUBLE_EQ(SlidingModeController::switching_law(o, 0, -e, 1.0, 0, 0, 0), -2.5 - 0.2 * e);
}

TEST(SlidingModeLaw, ExactlyOnTheLineEveryTermSwitchedBySVanishes) {
  const SlidingModeOptions o;  // all of the seed's gains
  const double e = 0.1, ed = -5.5 * e;

  EXPECT_DOUBLE_EQ(SlidingModeController::switching_law(o, 0, e, ed, 1.0, 2.0, 3.0), 0.0);
}

TEST(SlidingModeLaw, AtZeroErrorWithMotionTheAwayGainActs) {
  const SlidingModeOptions o = only(-9.5, 0, 0, -2.5, -3.5, -0.2);

  // e = 0, ė > 0: s e = 0, the state leaves the origin along ė; the larger gain M1u pushes back.
  EXPECT_DOUBLE_EQ(SlidingModeController::switching_law(o, 0, 0.0, 0.2, 0, 0, 0), -3.5);
}

TEST(SlidingModeLaw, InsideTheDeadBandM1IsReplacedByMdAndOnlyThere) {
  SlidingModeOptions o = only(0, 0, 0, -2.5, -3.5, -0.2);
  o.dead_band_width = Vector2::Constant(0.01);
  const double e = 0.01;
  const double norm = std::sqrt(5.5 * 5.5 + 1.0);
  const double just_inside = -5.5 * e + 0.999 * 0.01 * norm;   // D = 0.999 DBW, s > 0, s e > 0
  const double just_outside = -5.5 * e + 1.001 * 0.01 * norm;  // D = 1.001 DBW

  EXPECT_NEAR(SlidingModeController::distance_to_line(5.5, e, just_inside), 0.999 * 0.01, 1e-15);
  EXPECT_DOUBLE_EQ(SlidingModeController::switching_law(o, 0, e, just_inside, 0, 0, 0), -0.5 - 0.2 * e);
  EXPECT_DOUBLE_EQ(SlidingModeController::switching_law(o, 0, e, just_outside, 0, 0, 0), -3.5 - 0.2 * e);
  // The dead-band is on both sides of the line: s < 0 inside uses −M_d.
  EXPECT_DOUBLE_EQ(SlidingModeController::switching_law(o, 0, e, -5.5 * e - 0.999 * 0.01 * norm, 0, 0, 0), 0.5 + 0.2 * e);
}

TEST(SlidingModeLaw, DistanceIsTheEuclideanDistanceFromTheLine) {
  // The foot of the perpendicular from (e, ė) onto ė = −c e, found independently.
  const double c = 5.5, e = 0.3, ed = 0.7;
  const double t = (e - c * ed) / (1.0 + c * c);  // the foot is (t, −c t)
  const double expected = std::hypot(e - t, ed + c * t);

  EXPECT_NEAR(SlidingModeController::distance_to_line(c, e, ed), expected, 1e-15);
}

// ---------------------------------------------------------------------------------------------
// The controller: hierarchy, reference handling, errors.

struct Step {
  Vector q = Vector::Zero(2), qd = Vector::Zero(2), qdd = Vector::Zero(2);
  CoupledReference ref{2};
  Vector u = Vector::Zero(2), qdd_expected = Vector::Zero(2);

  Step() {
    ref.q.setZero();
    ref.qd.setZero();
    ref.qdd_base.setZero();
    ref.own_accel_gain.setZero();
    ref.qdd.setZero();
  }
  ControlStatus run(SlidingModeController& sut, double t) { return sut.update({t, &q, &qd, &qdd, &ref}, u, qdd_expected); }
};

TEST(SlidingModeHierarchy, LinkTwoIsProportionalUntilLinkOneIsWithinEpsilonOfItsLine) {
  SlidingModeController sut;  // ε = 0.05, K_h = 5.5
  Step x;
  x.q << 0.2, 0.1;  // s_1 = 1.1

  ASSERT_EQ(x.run(sut, 0.0), ControlStatus::Ok);
  EXPECT_FALSE(sut.handed_over());
  EXPECT_FALSE(sut.joint_state(1).sliding);
  EXPECT_DOUBLE_EQ(x.u[1], -5.5 * 0.1);
  EXPECT_TRUE(sut.joint_state(0).sliding);

  x.qd[0] = -5.5 * 0.2 + 0.04;  // s_1 = 0.04 < ε
  ASSERT_EQ(x.run(sut, 0.001), ControlStatus::Ok);
  EXPECT_TRUE(sut.handed_over());
  EXPECT_TRUE(sut.joint_state(1).sliding);
  EXPECT_NE(x.u[1], -5.5 * 0.1);
}

TEST(SlidingModeHierarchy, ALatchedHandOverStaysWhenLinkOneLeavesItsLine) {
  SlidingModeController sut;
  Step x;
  x.q << 0.0, 0.1;  // s_1 = 0: on the line at once

  (void)x.run(sut, 0.0);
  x.q[0] = 0.3;  // s_1 = 1.65
  (void)x.run(sut, 0.001);

  EXPECT_TRUE(sut.handed_over());
  EXPECT_TRUE(sut.joint_state(1).sliding);
}

TEST(SlidingModeHierarchy, WithoutTheLatchLinkTwoFallsBackToProportionalControl) {
  SlidingModeOptions o;
  o.latch_handover = false;
  SlidingModeController sut(o);
  Step x;
  x.q << 0.0, 0.1;

  (void)x.run(sut, 0.0);
  const bool first = sut.handed_over();
  x.q[0] = 0.3;
  (void)x.run(sut, 0.001);

  EXPECT_TRUE(first);
  EXPECT_FALSE(sut.handed_over());
  EXPECT_DOUBLE_EQ(x.u[1], -5.5 * 0.1);
}

TEST(SlidingModeHierarchy, ResetForgetsTheHandOver) {
  SlidingModeController sut;
  Step x;
  (void)x.run(sut, 0.0);
  ASSERT_TRUE(sut.handed_over());

  sut.reset();

  EXPECT_FALSE(sut.handed_over());
}

TEST(SlidingModeController, TracksTheCoupledReferenceAndResolvesItsAccelerationWithTheMeasuredOne) {
  SlidingModeController sut;
  Step x;
  x.ref.q << 0.5, -0.2;
  x.ref.qd << 0.1, 0.0;
  x.ref.qdd_base << 1.0, 2.0;
  x.ref.own_accel_gain << 0.4, 0.4;
  x.qdd << 3.0, -1.0;

  ASSERT_EQ(x.run(sut, 0.0), ControlStatus::Ok);

  EXPECT_DOUBLE_EQ(x.ref.qdd[0], 1.0 - 0.4 * 3.0);
  EXPECT_DOUBLE_EQ(x.ref.qdd[1], 2.0 - 0.4 * -1.0);
  EXPECT_DOUBLE_EQ(sut.joint_state(0).e, -0.5);
  EXPECT_DOUBLE_EQ(sut.joint_state(0).ed, -0.1);
  EXPECT_DOUBLE_EQ(sut.joint_state(0).edd, 3.0 - x.ref.qdd[0]);
  // Model (3) with F = 0: q̈ = (k u − B q̇) / J.
  EXPECT_DOUBLE_EQ(x.qdd_expected[0], 5.0 * x.u[0] / 0.208);
}

TEST(SlidingModeController, TheOutputIsTheLawPlusTheTableThreePidTerm) {
  SlidingModeController sut;
  Step x;
  x.q << 0.0, 0.0;
  x.ref.q << -0.1, 0.0;  // e_1 = 0.1
  (void)x.run(sut, 0.0);
  const auto& o = sut.options();

  const double law = SlidingModeController::switching_law(o, 0, 0.1, 0.0, 0.0, 0.0, 0.0);
  EXPECT_DOUBLE_EQ(x.u[0], law + o.kp[0] * 0.1);  // ∫e = 0 at the first step
  (void)x.run(sut, 0.01);
  EXPECT_NEAR(x.u[0], law + o.kp[0] * 0.1 + o.ki[0] * 0.1 * 0.01, 1e-15);
}

TEST(SlidingModeController, MissingInputsGiveAZeroCommandAndAFault) {
  SlidingModeController sut;
  Step x;
  x.u << 1.0, 1.0;

  const ControlStatus status = sut.update({0.0, &x.q, &x.qd, nullptr, &x.ref}, x.u, x.qdd_expected);

  EXPECT_EQ(status, ControlStatus::NonFiniteOutput);
  EXPECT_EQ(x.u, Vector::Zero(2));
}

TEST(SlidingModeController, ANonFiniteStateGivesAZeroCommandAndAFault) {
  SlidingModeController sut;
  Step x;
  x.q[0] = std::nan("");

  EXPECT_EQ(x.run(sut, 0.0), ControlStatus::NonFiniteOutput);
  EXPECT_EQ(x.u, Vector::Zero(2));
}

struct BadOption {
  std::string name;
  void (*edit)(SlidingModeOptions&);
  std::string message;
};

class SlidingModeRefuses : public ::testing::TestWithParam<BadOption> {};

TEST_P(SlidingModeRefuses, AnOptionOutOfRangeNamingItAndTheRange) {
  SlidingModeOptions o;
  GetParam().edit(o);
  try {
    SlidingModeController sut(o);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(GetParam().message), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Options, SlidingModeRefuses,
    ::testing::Values(
        BadOption{"ZeroSlope", [](SlidingModeOptions& o) { o.c[1] = 0.0; }, "c[1] (link 2) = 0 must be finite and > 0"},
        BadOption{"PositiveAlpha", [](SlidingModeOptions& o) { o.alpha[0] = 9.5; }, "alpha[0] (link 1) = 9.5 must be finite and <= 0"},
        BadOption{"PositiveM1s", [](SlidingModeOptions& o) { o.m1_toward[0] = 1.0; }, "m1_toward (M1s)[0] (link 1) = 1 must be finite and <= 0"},
        BadOption{"NaNBeta", [](SlidingModeOptions& o) { o.beta[1] = std::nan(""); }, "beta[1] (link 2) = nan must be finite"},
        BadOption{"PositiveBetaSwitchedOnTheReference",
                  [](SlidingModeOptions& o) {
                    o.feed_forward_switch = FeedForwardSwitch::Reference;
                    o.beta[0] = 1.766;
                  },
                  "beta[0] (link 1) = 1.766 must be finite and <= 0 (feed_forward_switch reference"},
        BadOption{"NegativeConstantGamma",
                  [](SlidingModeOptions& o) {
                    o.feed_forward_switch = FeedForwardSwitch::Constant;
                    o.gamma[1] = -0.038;
                  },
                  "gamma[1] (link 2) = -0.038 must be finite and >= 0 (feed_forward_switch constant"},
        BadOption{"NegativeWidth", [](SlidingModeOptions& o) { o.dead_band_width[0] = -1e-3; }, "dead_band_width[0] (link 1) = -0.001 must be finite and >= 0"},
        BadOption{"PositiveMd", [](SlidingModeOptions& o) { o.dead_band_gain[1] = 0.5; }, "dead_band_gain (M_d)[1] (link 2) = 0.5 must be finite and <= 0"},
        BadOption{"ZeroEpsilon", [](SlidingModeOptions& o) { o.epsilon = 0.0; }, "epsilon = 0 must be finite and > 0"},
        BadOption{"NegativeHierarchyGain", [](SlidingModeOptions& o) { o.hierarchy_kp = -1.0; }, "hierarchy_kp = -1 must be finite and >= 0"},
        BadOption{"ZeroInertia", [](SlidingModeOptions& o) { o.inertia[0] = 0.0; }, "inertia[0] (link 1) = 0 must be finite and > 0"}),
    [](const auto& param_info) { return param_info.param.name; });

TEST(SlidingModeController, ChangingTheDeadBandWidthIsCheckedToo) {
  SlidingModeController sut;

  EXPECT_THROW(sut.set_dead_band_width(Vector2(-1.0, 0.0)), std::invalid_argument);
  sut.set_dead_band_width(Vector2(0.05, 0.01));
  EXPECT_EQ(sut.options().dead_band_width, Vector2(0.05, 0.01));
}

}  // namespace
}  // namespace robosync::control
