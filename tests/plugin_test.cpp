// Effect plugins: loaded by path with an interface-version check.
#include <gtest/gtest.h>

#include <stdexcept>

#include "nomoto/model/model.hpp"
#include "nomoto/model/plugin.hpp"

using namespace nomoto;

namespace {
std::string error_of(const std::string& path) {
  try {
    load_plugin(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Plugin, TheWaveExampleRegistersItsEffect) {
  EXPECT_THROW(Model::parse("nomoto1+wave_yaw"), std::invalid_argument);  // not before loading
  EXPECT_EQ(load_plugin(NOMOTO_WAVE_PLUGIN), "wave_yaw");
  EXPECT_EQ(load_plugin(NOMOTO_WAVE_PLUGIN), "wave_yaw");  // twice: harmless
  const Model m = Model::parse("nomoto1+wave_yaw");
  EXPECT_TRUE(m.has_forcing());
  EXPECT_NE(effect_origin("wave_yaw"), "built-in");
  const auto builtin = builtin_effect_names();
  EXPECT_EQ(std::find(builtin.begin(), builtin.end(), "wave_yaw"), builtin.end());
  // the forcing is an equivalent rudder a sin(2 pi t / P + phi)
  const std::vector<double> p = {0.06, 25.0, 10.0, 20.0, 90.0};
  const auto c = m.coefficients(p, Signals{NAN, 5.0}, ModelContext{});
  EXPECT_NEAR(c.bias_rad, 10.0 * M_PI / 180.0 * std::sin(2 * M_PI * 5.0 / 20.0 + M_PI / 2), 1e-12);
}

TEST(Plugin, AnotherInterfaceVersionIsRefusedWithBothVersions) {
  const std::string e = error_of(NOMOTO_OLD_ABI_PLUGIN);
  EXPECT_NE(e.find("interface version 1"), std::string::npos) << e;
  EXPECT_NE(e.find("version " + std::to_string(kEffectAbiVersion)), std::string::npos) << e;
  EXPECT_NE(e.find("rebuild"), std::string::npos) << e;
}

TEST(Plugin, ALibraryThatIsNoPluginOrNoFileIsRefused) {
  EXPECT_NE(error_of(NOMOTO_NOT_A_PLUGIN).find("not a nomoto effect plugin"), std::string::npos);
  const std::string e = error_of("/nonexistent/libnothing.so");
  EXPECT_NE(e.find("/nonexistent/libnothing.so: cannot be loaded"), std::string::npos) << e;
}
