#include <gtest/gtest.h>

#include <cmath>

#include "nomoto/model/model.hpp"

using nomoto::Model;

TEST(ModelSpec, BaseModelsHaveTheirParameters) {
  EXPECT_EQ(Model::parse("nomoto1").param_names(), (std::vector<std::string>{"nomoto1.K", "nomoto1.T"}));
  EXPECT_EQ(Model::parse("nomoto2").param_names(),
            (std::vector<std::string>{"nomoto2.K", "nomoto2.T1", "nomoto2.T2", "nomoto2.T3"}));
}

TEST(ModelSpec, EffectsComposeInOrder) {
  Model m = Model::parse("nomoto1+rudder_bias+cubic_yaw");
  EXPECT_EQ(m.param_names(),
            (std::vector<std::string>{"nomoto1.K", "nomoto1.T", "rudder_bias.bias_deg", "cubic_yaw.p"}));
  EXPECT_TRUE(m.has_effect("cubic_yaw"));
  EXPECT_FALSE(m.has_effect("sensor_delay"));
  EXPECT_EQ(*m.find_param("K"), 0u);
  EXPECT_EQ(*m.find_param("cubic_yaw.p"), 3u);
  EXPECT_FALSE(m.find_param("p").has_value());  // effect parameters need their block name
}

TEST(ModelSpec, SecondOrderEffectMakesNomoto2) {
  Model m = Model::parse("nomoto1+second_order+cubic_yaw");
  EXPECT_TRUE(m.second_order());
  EXPECT_EQ(m.param_names()[1], "nomoto2.T1");
  EXPECT_THROW(Model::parse("nomoto2+second_order"), std::invalid_argument);
}

TEST(ModelSpec, WhitespaceIsIgnored) {
  EXPECT_EQ(Model::parse(" nomoto1 + rudder_bias ").num_params(), 3u);
}

TEST(ModelSpec, UnknownNameListsTheKnownOnes) {
  try {
    Model::parse("nomoto1+wind_drag");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("wind_drag"), std::string::npos) << msg;
    for (const char* known : {"nomoto1", "nomoto2", "rudder_bias", "cubic_yaw", "second_order",
                              "rudder_rate_limit", "sensor_delay", "speed_dependence"})
      EXPECT_NE(msg.find(known), std::string::npos) << known << " missing from: " << msg;
  }
}

TEST(ModelSpec, BadSpecsAreErrors) {
  EXPECT_THROW(Model::parse(""), std::invalid_argument);
  EXPECT_THROW(Model::parse("rudder_bias"), std::invalid_argument);
  EXPECT_THROW(Model::parse("nomoto1++cubic_yaw"), std::invalid_argument);
  EXPECT_THROW(Model::parse("nomoto1+cubic_yaw+cubic_yaw"), std::invalid_argument);
  EXPECT_THROW(Model::parse("nomoto1+nomoto2"), std::invalid_argument);
}

TEST(ModelCheck, StabilityRulesAndRanges) {
  Model m1 = Model::parse("nomoto1");
  EXPECT_EQ(m1.check({0.05, 30}, false), "");
  EXPECT_NE(m1.check({0.05, -30}, false).find("allow_unstable"), std::string::npos);
  EXPECT_EQ(m1.check({-0.05, -30}, true), "");
  EXPECT_NE(m1.check({0.0, 30}, true), "");
  EXPECT_NE(m1.check({0.05, NAN}, true).find("finite"), std::string::npos);
  Model m2 = Model::parse("nomoto2");
  EXPECT_EQ(m2.check({0.09, 45, 6, 10}, false), "");
  EXPECT_NE(m2.check({0.09, 6, 45, 10}, false).find("abs(T2) <= abs(T1)"), std::string::npos);
  EXPECT_EQ(m2.check({-0.2, -11.78, 0.484, 0.895}, true), "");
  Model mb = Model::parse("nomoto1+rudder_bias+sensor_delay");
  EXPECT_NE(mb.check({0.05, 30, 40.0, 0.0}, false).find("rudder_bias.bias_deg = 40"), std::string::npos);
  EXPECT_NE(mb.check({0.05, 30, 1.0, -1.0}, false).find("sensor_delay.delay_s"), std::string::npos);
}

TEST(ModelCoefficients, EffectsContributeAndScale) {
  Model m = Model::parse("nomoto2+rudder_bias+cubic_yaw+speed_dependence");
  nomoto::Signals s;
  s.speed_mps = 4.0;
  nomoto::ModelContext ctx{8.0};
  auto c = m.coefficients({0.09, 45, 6, 10, 1.0, 100.0}, s, ctx);
  EXPECT_DOUBLE_EQ(c.K, 0.045);  // K ~ U/U0
  EXPECT_DOUBLE_EQ(c.T1, 90.0);  // T ~ U0/U
  EXPECT_DOUBLE_EQ(c.T3, 20.0);
  EXPECT_DOUBLE_EQ(c.p, 400.0);  // p ~ (U0/U)^2
  EXPECT_NEAR(c.bias_rad, 1.0 * M_PI / 180.0, 1e-15);
}

TEST(ModelCoefficients, ThePropellerRaceKeepsTheRudderGainWhenTheShipSlows) {
  // rudder inflow U_R^2 = (1-a) U^2 + a U0^2: K ~ U_R^2/(U U0); the hull as speed_dependence
  Model m = Model::parse("nomoto2+cubic_yaw+propeller_race");
  Model sd = Model::parse("nomoto2+cubic_yaw+speed_dependence");
  nomoto::Signals s;
  s.speed_mps = 4.0;
  nomoto::ModelContext ctx{8.0};
  const auto c = m.coefficients({0.09, 45, 6, 10, 100.0, 0.3}, s, ctx);
  EXPECT_DOUBLE_EQ(c.K, 0.09 * (0.7 * 0.25 + 0.3) / 0.5);  // 0.95 of its approach value, not half
  EXPECT_DOUBLE_EQ(c.T1, 90.0);
  EXPECT_DOUBLE_EQ(c.T3, 20.0);
  EXPECT_DOUBLE_EQ(c.p, 400.0);
  // a = 0 is speed_dependence
  const auto c0 = m.coefficients({0.09, 45, 6, 10, 100.0, 0.0}, s, ctx);
  const auto d0 = sd.coefficients({0.09, 45, 6, 10, 100.0}, s, ctx);
  EXPECT_DOUBLE_EQ(c0.K, d0.K);
  EXPECT_DOUBLE_EQ(c0.T1, d0.T1);
  EXPECT_DOUBLE_EQ(c0.p, d0.p);
}

TEST(ModelRhs, ANonlinearRudderIsTheRudderAngleTheHullRespondsTo) {
  // delta (1 - c delta^2/6): c = 1 is sin(delta) to third order; in both
  // bases, in r' (nomoto1), in z' and in the K T3 delta term of r' (nomoto2)
  const double delta = 0.6, c = 1.0, eff = delta * (1.0 - c * delta * delta / 6.0);
  EXPECT_NEAR(eff, std::sin(delta), 2e-3);
  {
    const Model m = Model::parse("nomoto1+rudder_bias+nonlinear_rudder");
    const Model lin = Model::parse("nomoto1+rudder_bias");
    const std::vector<double> p{0.05, 20.0, 1.0, c}, pl{0.05, 20.0, 1.0};
    const auto k = m.coefficients(p, {}, {});
    double y[2] = {0.0, 0.01}, yd[2], yl[2];
    m.yaw_rhs(k, p.data(), delta, y, yd);
    lin.yaw_rhs(lin.coefficients(pl, {}, {}), pl.data(), eff, y, yl);
    EXPECT_DOUBLE_EQ(yd[1], yl[1]);
    EXPECT_DOUBLE_EQ(yd[1], (0.05 * (eff + 1.0 * M_PI / 180.0) - 0.01) / 20.0);  // the bias is not bent
  }
  {
    const Model m = Model::parse("nomoto2+nonlinear_rudder");
    const Model lin = Model::parse("nomoto2");
    const std::vector<double> p{0.05, 20.0, 4.0, 2.0, c}, pl{0.05, 20.0, 4.0, 2.0};
    const auto k = m.coefficients(p, {}, {});
    const auto kl = lin.coefficients(pl, {}, {});
    EXPECT_DOUBLE_EQ(m.z_of(k, p.data(), delta, 0.001), lin.z_of(kl, pl.data(), eff, 0.001));
    double y[3] = {0.0, 0.01, 0.002}, yd[3], yl[3];
    m.yaw_rhs(k, p.data(), delta, y, yd);
    lin.yaw_rhs(kl, pl.data(), eff, y, yl);
    EXPECT_DOUBLE_EQ(yd[1], yl[1]);
    EXPECT_DOUBLE_EQ(yd[2], yl[2]);
  }
  // c = 0 is the linear rudder
  const Model m = Model::parse("nomoto1+nonlinear_rudder");
  EXPECT_DOUBLE_EQ(m.effective_rudder(delta, std::vector<double>{0.05, 20.0, 0.0}.data()), delta);
}

TEST(ModelSpec, AnEffectAndItsSpecialCaseAreNotOneModel) {
  try {
    Model::parse("nomoto1+speed_dependence+propeller_race");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("propeller_race holds speed_dependence"), std::string::npos) << msg;
  }
  EXPECT_THROW(Model::parse("nomoto1+propeller_race+speed_dependence"), std::invalid_argument);
}
