// ARKODE's explicit Runge-Kutta (ERKStep) behind the Stepper interface, and
// make_stepper, which chooses between it and CVODES (integrator.hpp).
//
// Why: a closed loop under a PID law has a rudder kink at every tick (the
// command changes) and often one more within it (the gear reaches the
// command). CVODES's multistep method restarts at order 1 at each one (a
// CVodeReInit and 2-4 short steps to regain the tolerance). A one-step
// method holds nothing but the state at a step's end: stopped at a kink by
// the stop time, it goes on from the exact state with its step size, no
// restart. The ship's equation in the variables it is integrated in
// (ship_sim.hpp) has a right-hand side continuous across the kinks (delta
// is continuous; only its slope jumps), so the first stage after a kink is
// the last one before it.
//
// Bogacki-Shampine 3(2) or Dormand-Prince 5(4) (IntegratorOptions::erk_order,
// chosen by measurement there), a step controller of its own (adapt()), and
// the same tolerances as CVODES. Roots: ARKODE's own root finding. No
// sensitivities (the fit uses CVODES).
#include <arkode/arkode_erkstep.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "nomoto/sim/integrator.hpp"
#include "small_vector_ops.hpp"
#include "sundials_compat.hpp"

namespace nomoto {
namespace {

using sundials::FreeContext;
using sundials::FreeVector;
struct FreeErk {
  void operator()(void* mem) const { ERKStepFree(&mem); }
};

constexpr double kArkSafety = 0.999;  // (ARKODE's own factor must be below 1; adapt() has its own)

class ErkIntegrator final : public Stepper {
 public:
  ErkIntegrator(OdeSystem& system, int n, const IntegratorOptions& options) : system_(system), n_(n), options_(options) {
    SUNContext ctx = nullptr;
    check(sundials::context_create(&ctx), "SUNContext_Create", 0.0);
    ctx_.reset(ctx);
    y_.reset(N_VNew_Serial(n, ctx));
    if (!y_) throw SolverError("N_VNew_Serial failed", 0.0);
    check(N_VEnableFusedOps_Serial(y_.get(), SUNTRUE), "N_VEnableFusedOps_Serial", 0.0);
    // (before ERKStepCreate: ARKODE's own vectors are clones, with these ops)
    sundials::use_small_vector_ops(y_.get());
    N_VConst(0.0, y_.get());
    mem_.reset(ERKStepCreate(&ErkIntegrator::rhs_trampoline, 0.0, y_.get(), ctx));
    void* mem = mem_.get();
    if (!mem) throw SolverError("ERKStepCreate failed", 0.0);
    check(sundials::capture_erk_errors(mem, ctx, &last_error_), "error handler", 0.0);
    check(ERKStepSetTableNum(mem, options_.erk_order == 5 ? ARKODE_DORMAND_PRINCE_7_4_5 : ARKODE_BOGACKI_SHAMPINE_4_2_3), "ERKStepSetTableNum", 0.0);
    // the error weights 1 / (rtol |y| + atol), as ERKStepSStolerances makes
    // them (the same operations, the same digits) in one pass over the state
    // instead of five vector operations a step
    check(ERKStepWFtolerances(mem, &ErkIntegrator::weights_trampoline), "ERKStepWFtolerances", 0.0);
    check(ERKStepSetUserData(mem, this), "ERKStepSetUserData", 0.0);
    check(ERKStepSetMaxNumSteps(mem, options_.max_steps), "ERKStepSetMaxNumSteps", 0.0);
    // the step controller is adapt() below: the growth bound and the safety
    // factor are its own
    check(ERKStepSetAdaptivityFn(mem, &ErkIntegrator::adapt_trampoline, this), "ERKStepSetAdaptivityFn", 0.0);
    check(ERKStepSetMaxGrowth(mem, 1e12), "ERKStepSetMaxGrowth", 0.0);
    check(ERKStepSetSafetyFactor(mem, kArkSafety), "ERKStepSetSafetyFactor", 0.0);
    if (system_.num_roots() > 0)
      check(ERKStepRootInit(mem, system_.num_roots(), &ErkIntegrator::root_trampoline), "ERKStepRootInit", 0.0);
    // Without roots the interpolant is only read at a step's end (every
    // output time is a stop time), where each degree gives the step's own
    // solution: the linear one costs least. Root finding reads it inside
    // the step: ARKODE's default degree.
    else check(ERKStepSetInterpolantDegree(mem, 1), "ERKStepSetInterpolantDegree", 0.0);
  }

  /// The first start: ERKStepReInit (the step size estimated); later ones
  /// ERKStepReset, which keeps the step size the solver had reached.
  void reinit(double t0, const double* y0) override {
    std::memcpy(N_VGetArrayPointer(y_.get()), y0, sizeof(double) * n_);
    if (reinits_ == 0) check(ERKStepReInit(mem_.get(), &ErkIntegrator::rhs_trampoline, t0, y_.get()), "ERKStepReInit", t0);
    else check(ERKStepReset(mem_.get(), t0, y_.get()), "ERKStepReset", t0);
    if (std::isfinite(tstop_) && tstop_ > t0) set_stop_time(tstop_);  // (a reset lifts it)
    t_ = t0;
    ++reinits_;
  }
  void set_stop_time(double tstop) override {
    check(ERKStepSetStopTime(mem_.get(), tstop), "ERKStepSetStopTime", t_);
    tstop_ = tstop;
  }
  void clear_stop_time() override { set_stop_time(t_ + 1e12); }
  Result advance(double tout, double* y, double* t) override {
    if (reinits_ == 0) throw SolverError("advance before reinit", tout);
    double tret = t_;
    last_error_.clear();
    void* mem = mem_.get();
    const int flag = ERKStepEvolve(mem, tout, y_.get(), &tret, ARK_NORMAL);
    check(flag, "ERKStepEvolve", tret);
    t_ = tret;
    std::memcpy(y, N_VGetArrayPointer(y_.get()), sizeof(double) * n_);
    *t = tret;
    if (flag == ARK_ROOT_RETURN) return Result::kRoot;
    if (flag == ARK_TSTOP_RETURN) return Result::kStopTime;
    return Result::kReached;
  }
  long num_steps() const override {
    long v = 0;
    check(ERKStepGetNumSteps(mem_.get(), &v), "ERKStepGetNumSteps", t_);
    return v;
  }
  long num_rhs_evals() const override {
    long v = 0;
    check(ERKStepGetNumRhsEvals(mem_.get(), &v), "ERKStepGetNumRhsEvals", t_);
    return v;
  }
  long num_reinits() const override { return reinits_; }
  bool one_step() const override { return true; }
  std::string name() const override {
    return options_.erk_order == 5 ? "ARKODE ERK Dormand-Prince 5(4)" : "ARKODE ERK Bogacki-Shampine 3(2)";
  }

 private:
  void check(int flag, const char* call, double t) const { sundials::check(flag, call, t, last_error_); }
  static int rhs_trampoline(double t, N_Vector y, N_Vector ydot, void* user) {
    auto* self = static_cast<ErkIntegrator*>(user);
    try {
      return self->system_.rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
    } catch (...) {
      return -1;
    }
  }
  /// The next step from the last one's error: an I controller, h e^(-1/(p+1))
  /// with ARKODE's safety factor 0.96 and growth bound 20 (p the embedded
  /// method's order). A step cut short by a stop time (a kink just after a
  /// tick: the gear reaching its command) says nothing about the step the
  /// solution needs; after one the solver goes on with the step the last
  /// whole step asked for, where ARKODE's own controller would regrow it
  /// from the sliver (x17 a step: three steps where one will do).
  double adapt(double t, double h1, double e1, int p) {
    constexpr double kSafety = 0.96, kGrowth = 20.0, kShrink = 0.1;
    // (e^(-1/3), Bogacki-Shampine's, as a cube root: pow was 4 % of a PID hour)
    const auto root = [&] { return p == 2 ? 1.0 / std::cbrt(e1) : std::pow(e1, -1.0 / (p + 1)); };
    const double eta = e1 > 0 ? std::clamp(kSafety * root(), kShrink, kGrowth) : kGrowth;
    const double h = eta * h1;
    const bool cut = std::isfinite(tstop_) && std::abs(t - tstop_) <= 1e-12 * std::max(1.0, std::abs(t));
    if (!cut) return h_natural_ = h;
    return std::max(h, h_natural_);
  }
  static int adapt_trampoline(N_Vector, double t, double h1, double, double, double e1, double, double, int, int p,
                              double* hnew, void* user) {
    *hnew = static_cast<ErkIntegrator*>(user)->adapt(t, h1, e1, p) / kArkSafety;  // (ARKODE multiplies it back)
    return 0;
  }
  static int weights_trampoline(N_Vector y, N_Vector w, void* user) {
    const auto* self = static_cast<const ErkIntegrator*>(user);
    const double* yd = N_VGetArrayPointer(y);
    double* wd = N_VGetArrayPointer(w);
    for (int i = 0; i < self->n_; ++i) {
      const double tol = self->options_.rtol * std::abs(yd[i]) + self->options_.atol;
      if (!(tol > 0.0)) return -1;
      wd[i] = 1.0 / tol;
    }
    return 0;
  }
  static int root_trampoline(double t, N_Vector y, double* g, void* user) {
    auto* self = static_cast<ErkIntegrator*>(user);
    try {
      self->system_.roots(t, N_VGetArrayPointer(y), g);
      return 0;
    } catch (...) {
      return -1;
    }
  }

  OdeSystem& system_;
  int n_;
  IntegratorOptions options_;
  // (declared in the order made: the ERKStep memory freed first, the context last)
  std::unique_ptr<std::remove_pointer_t<SUNContext>, FreeContext> ctx_;
  std::unique_ptr<std::remove_pointer_t<N_Vector>, FreeVector> y_;
  std::unique_ptr<void, FreeErk> mem_;
  std::string last_error_;
  double t_ = 0.0;
  long reinits_ = 0;
  double tstop_ = NAN;
  double h_natural_ = 0.0;  // the step the error asked for after the last step not cut by a stop time
};

}  // namespace

const char* method_name(IntegratorOptions::Method m) {
  switch (m) {
    case IntegratorOptions::Method::kAdams: return "adams";
    case IntegratorOptions::Method::kBdf: return "bdf";
    case IntegratorOptions::Method::kErk: return "erk";
    case IntegratorOptions::Method::kAuto: return "auto";
  }
  return "?";
}

IntegratorOptions::Method parse_method(const std::string& name) {
  for (auto m : {IntegratorOptions::Method::kAdams, IntegratorOptions::Method::kBdf, IntegratorOptions::Method::kErk,
                 IntegratorOptions::Method::kAuto})
    if (name == method_name(m)) return m;
  throw std::invalid_argument("--integrator " + name + ": one of adams, bdf, erk, auto");
}

std::unique_ptr<Stepper> make_stepper(OdeSystem& system, int n, const IntegratorOptions& options) {
  if (options.method == IntegratorOptions::Method::kAuto)
    throw std::invalid_argument("make_stepper: the integrator 'auto' is chosen by the closed loop (closed_loop_method)");
  if (options.method == IntegratorOptions::Method::kErk) {
    if (options.erk_order != 3 && options.erk_order != 5)
      throw std::invalid_argument("erk_order " + std::to_string(options.erk_order) + ": 3 or 5");
    return std::make_unique<ErkIntegrator>(system, n, options);
  }
  return std::make_unique<Integrator>(system, n, options);
}

}  // namespace nomoto
