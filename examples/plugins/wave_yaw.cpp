// An effect plugin: a periodic yaw moment from waves, as an equivalent rudder
// angle added to the helm the ship responds to:
//
//   T r' + r = K (delta + a sin(2 pi t / P + phi))
//
// a [deg] and the encounter period P [s] are shared by every run in the same
// sea; the phase phi [deg] is each run's own (per file). Built against an
// installed nomoto, with no rebuild of nomoto (CMakeLists.txt beside it):
//
//   cmake -S examples/plugins -B build/plugins -DCMAKE_PREFIX_PATH=<nomoto prefix>
//   cmake --build build/plugins
//   nomoto diagnose runs/*.csv --plugin build/plugins/libwave_yaw.so --out diag
#include <cmath>

#include "nomoto/core/units.hpp"
#include "nomoto/model/plugin.hpp"

namespace {

class WaveYaw final : public nomoto::Effect {
 public:
  std::string name() const override { return "wave_yaw"; }
  std::string physics() const override {
    return "periodic wave-induced yaw moment at the encounter period, as an equivalent rudder angle "
           "a sin(2 pi t / P + phi); phase per run";
  }
  std::vector<nomoto::ParamInfo> params() const override {
    nomoto::ParamInfo a{"amplitude_deg", "deg", -90.0, 90.0, 0.5, "equivalent rudder amplitude (a wave moment is often tens of degrees of rudder)"};
    a.null_value = 0.0;
    a.scale = 0.1;
    nomoto::ParamInfo p{"period_s", "s", 1.0, 600.0, 10.0, "encounter period"};
    p.scale = 0.1;
    nomoto::ParamInfo phi{"phase_deg", "deg", -720.0, 720.0, 0.0, "phase at t = 0 of the run"};
    phi.scale = 10.0;
    phi.per_file = true;
    phi.period = 360.0;  // reported wrapped to [0, 360), their circular mean over the files
    return {a, p, phi};
  }
  bool has_forcing() const override { return true; }
  void force(nomoto::YawCoefficients& c, double t, const double* p) const override {
    c.bias_rad += p[0] * nomoto::kRad * std::sin(2.0 * M_PI * t / p[1] + p[2] * nomoto::kRad);
  }
  /// From the line the diagnosis saw in the residual: its period, and the
  /// equivalent rudder that makes a heading swing of that amplitude through
  /// the ship's response K / (i w (1 + i w T)).
  void start(const nomoto::DataSummary& d, double* p) const override {
    p[0] = 0.5;
    p[1] = 10.0;
    p[2] = 0.0;
    if (std::isfinite(d.residual_period_s) && d.residual_period_s > 0) {
      p[1] = d.residual_period_s;
      const double w = 2.0 * M_PI / p[1];
      if (std::isfinite(d.residual_amplitude_deg) && d.K0 != 0.0)
        p[0] = d.residual_amplitude_deg * w * std::sqrt(1.0 + w * w * d.T0 * d.T0) / std::abs(d.K0);
    }
  }
  /// The phase: from each quarter cycle, too.
  std::vector<std::vector<double>> more_starts(const nomoto::DataSummary& d) const override {
    std::vector<double> s(3);
    start(d, s.data());
    return {{s[0], s[1], 90.0}, {s[0], s[1], 180.0}, {s[0], s[1], 270.0}};
  }
};

}  // namespace

NOMOTO_PLUGIN_EFFECT(WaveYaw)
