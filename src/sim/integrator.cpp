#include "nomoto/sim/integrator.hpp"

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include "sundials_compat.hpp"

#include <cstring>
#include <memory>
#include <type_traits>
#include <sstream>

namespace nomoto {
namespace {

using sundials::FreeContext;
using sundials::FreeVector;
struct FreeMatrix {
  void operator()(SUNMatrix m) const { SUNMatDestroy(m); }
};
struct FreeLinearSolver {
  void operator()(SUNLinearSolver s) const { SUNLinSolFree(s); }
};
struct FreeNonlinearSolver {
  void operator()(SUNNonlinearSolver s) const { SUNNonlinSolFree(s); }
};
struct FreeSens {
  int ns = 0;
  void operator()(N_Vector* v) const { N_VDestroyVectorArray(v, ns); }
};
struct FreeCvode {
  void operator()(void* mem) const { CVodeFree(&mem); }
};

}  // namespace

/// Declared in the order they are made: destroyed in reverse, the CVODES
/// memory first and the context last.
struct Integrator::Handles {
  std::unique_ptr<std::remove_pointer_t<SUNContext>, FreeContext> ctx;
  std::unique_ptr<std::remove_pointer_t<N_Vector>, FreeVector> y;
  std::unique_ptr<std::remove_pointer_t<SUNMatrix>, FreeMatrix> A;
  std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, FreeLinearSolver> ls;
  std::unique_ptr<std::remove_pointer_t<SUNNonlinearSolver>, FreeNonlinearSolver> nls;
  std::unique_ptr<N_Vector, FreeSens> yS;
  std::unique_ptr<void, FreeCvode> mem;
  std::string last_error;
};

Integrator::Integrator(OdeSystem& system, int n, const IntegratorOptions& options)
    : system_(system), n_(n), options_(options), h_(std::make_unique<Handles>()) {
  if (options_.method == IntegratorOptions::Method::kErk)
    throw std::invalid_argument("Integrator is CVODES (Adams or BDF); make_stepper gives ARKODE's explicit Runge-Kutta");
  SUNContext ctx = nullptr;
  check(sundials::context_create(&ctx), "SUNContext_Create", 0.0);
  h_->ctx.reset(ctx);
  h_->y.reset(N_VNew_Serial(n, ctx));
  if (!h_->y) throw SolverError("N_VNew_Serial failed", 0.0);
  // fused vector operations (one loop for a linear combination, not one
  // N_VLinearSum per term): the state is 2-4 long, so CVODES's interpolation
  // at each output (CVodeGetDky, CVodeGetSensDky) is call overhead without
  // them. Every vector CVODES clones from this one inherits them.
  check(N_VEnableFusedOps_Serial(h_->y.get(), SUNTRUE), "N_VEnableFusedOps_Serial", 0.0);
  N_VConst(0.0, h_->y.get());
  const int lmm = options_.method == IntegratorOptions::Method::kAdams ? CV_ADAMS : CV_BDF;
  h_->mem.reset(CVodeCreate(lmm, ctx));
  void* mem = h_->mem.get();
  if (!mem) throw SolverError("CVodeCreate failed", 0.0);
  check(sundials::capture_cvode_errors(mem, ctx, &h_->last_error), "error handler", 0.0);
  check(CVodeInit(mem, &Integrator::rhs_trampoline, 0.0, h_->y.get()), "CVodeInit", 0.0);
  check(CVodeSStolerances(mem, options_.rtol, options_.atol), "CVodeSStolerances", 0.0);
  check(CVodeSetUserData(mem, this), "CVodeSetUserData", 0.0);
  check(CVodeSetMaxNumSteps(mem, options_.max_steps), "CVodeSetMaxNumSteps", 0.0);
  if (options_.method == IntegratorOptions::Method::kAdams) {
    h_->nls.reset(SUNNonlinSol_FixedPoint(h_->y.get(), 0, ctx));
    if (!h_->nls) throw SolverError("SUNNonlinSol_FixedPoint failed", 0.0);
    check(CVodeSetNonlinearSolver(mem, h_->nls.get()), "CVodeSetNonlinearSolver", 0.0);
  } else {
    h_->A.reset(SUNDenseMatrix(n, n, ctx));
    if (!h_->A) throw SolverError("SUNDenseMatrix failed", 0.0);
    h_->ls.reset(SUNLinSol_Dense(h_->y.get(), h_->A.get(), ctx));
    if (!h_->ls) throw SolverError("SUNLinSol_Dense failed", 0.0);
    check(CVodeSetLinearSolver(mem, h_->ls.get(), h_->A.get()), "CVodeSetLinearSolver", 0.0);
    if (system_.has_jacobian()) {
      jac_.resize(static_cast<size_t>(n) * n);
      check(CVodeSetJacFn(mem, &Integrator::jac_trampoline), "CVodeSetJacFn", 0.0);
    }
  }
  const int nr = system_.num_roots();
  if (nr > 0) check(CVodeRootInit(mem, nr, &Integrator::root_trampoline), "CVodeRootInit", 0.0);
}

Integrator::~Integrator() = default;

std::string Integrator::name() const {
  return options_.method == IntegratorOptions::Method::kAdams ? "CVODES Adams" : "CVODES BDF";
}

void Integrator::check(int flag, const char* call, double t) const {
  sundials::check(flag, call, t, h_ ? h_->last_error : std::string());
}

int Integrator::rhs_trampoline(double t, N_Vector y, N_Vector ydot, void* user) {
  auto* self = static_cast<Integrator*>(user);
  try {
    return self->system_.rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
  } catch (...) {
    return -1;
  }
}

int Integrator::jac_trampoline(double t, N_Vector y, N_Vector /*fy*/, SUNMatrix J, void* user, N_Vector,
                               N_Vector, N_Vector) {
  auto* self = static_cast<Integrator*>(user);
  try {
    const int flag = self->system_.jacobian(t, N_VGetArrayPointer(y), self->jac_.data());
    if (flag != 0) return flag;
    const int n = self->n_;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) SM_ELEMENT_D(J, i, j) = self->jac_[static_cast<size_t>(i) * n + j];
    return 0;
  } catch (...) {
    return -1;
  }
}

int Integrator::sens_trampoline(int ns, double t, N_Vector y, N_Vector /*ydot*/, N_Vector* yS, N_Vector* ySdot,
                                void* user, N_Vector, N_Vector) {
  auto* self = static_cast<Integrator*>(user);
  try {
    for (int i = 0; i < ns; ++i) {
      self->sens_in_[i] = N_VGetArrayPointer(yS[i]);
      self->sens_out_[i] = N_VGetArrayPointer(ySdot[i]);
    }
    return self->system_.sensitivity_rhs(t, N_VGetArrayPointer(y), ns, self->plist_.data(), self->sens_in_.data(),
                                         self->sens_out_.data());
  } catch (...) {
    return -1;
  }
}

int Integrator::root_trampoline(double t, N_Vector y, double* g, void* user) {
  auto* self = static_cast<Integrator*>(user);
  try {
    self->system_.roots(t, N_VGetArrayPointer(y), g);
    return 0;
  } catch (...) {
    return -1;
  }
}

void Integrator::reinit(double t0, const double* y0) {
  std::memcpy(N_VGetArrayPointer(h_->y.get()), y0, sizeof(double) * n_);
  check(CVodeReInit(h_->mem.get(), t0, h_->y.get()), "CVodeReInit", t0);
  t_ = t0;
  step_a_ = step_b_ = sens_a_ = sens_b_ = NAN;
  ++reinits_;
  initialised_ = true;
}

void Integrator::set_stop_time(double tstop) { check(CVodeSetStopTime(h_->mem.get(), tstop), "CVodeSetStopTime", t_); }

void Integrator::clear_stop_time() { check(sundials::clear_stop_time(h_->mem.get(), t_), "clear stop time", t_); }


Integrator::Result Integrator::advance(double tout, double* y, double* t) {
  if (!initialised_) throw SolverError("Integrator::advance before reinit", tout);
  double tret = t_;
  h_->last_error.clear();
  step_a_ = step_b_ = NAN;  // (advance_on_step's step is not the last one any more)
  const int flag = CVode(h_->mem.get(), tout, h_->y.get(), &tret, CV_NORMAL);
  check(flag, "CVode", tret);
  t_ = tret;
  std::memcpy(y, N_VGetArrayPointer(h_->y.get()), sizeof(double) * n_);
  *t = tret;
  if (flag == CV_ROOT_RETURN) return Result::kRoot;
  if (flag == CV_TSTOP_RETURN) return Result::kStopTime;
  return Result::kReached;
}

void Integrator::enable_sensitivities(int ns, double* p, const std::vector<double>& pbar,
                                      const std::vector<int>& plist) {
  if (ns <= 0) return;
  ns_ = ns;
  h_->yS = std::unique_ptr<N_Vector, FreeSens>(N_VCloneVectorArray(ns, h_->y.get()), FreeSens{ns});
  if (!h_->yS) throw SolverError("N_VCloneVectorArray failed", t_);
  N_Vector* yS = h_->yS.get();
  for (int i = 0; i < ns; ++i) N_VConst(0.0, yS[i]);
  plist_ = plist;
  if (system_.has_sensitivity_rhs()) {
    sens_in_.assign(ns, nullptr);
    sens_out_.assign(ns, nullptr);
    check(CVodeSensInit(h_->mem.get(), ns, CV_STAGGERED, &Integrator::sens_trampoline, yS), "CVodeSensInit", t_);
  } else {
    check(CVodeSensInit1(h_->mem.get(), ns, CV_STAGGERED, nullptr, yS), "CVodeSensInit1", t_);
  }
  check(CVodeSensEEtolerances(h_->mem.get()), "CVodeSensEEtolerances", t_);
  check(CVodeSetSensErrCon(h_->mem.get(), options_.sensitivity_error_control ? SUNTRUE : SUNFALSE), "CVodeSetSensErrCon", t_);
  check(CVodeSetSensParams(h_->mem.get(), p, const_cast<double*>(pbar.data()), const_cast<int*>(plist.data())),
        "CVodeSetSensParams", t_);
}

void Integrator::set_initial_sensitivities(const std::vector<double>& yS0) {
  N_Vector* yS = h_->yS.get();
  for (int i = 0; i < ns_; ++i) std::memcpy(N_VGetArrayPointer(yS[i]), &yS0[i * n_], sizeof(double) * n_);
  check(CVodeSensReInit(h_->mem.get(), CV_STAGGERED, yS), "CVodeSensReInit", t_);
  step_a_ = step_b_ = sens_a_ = sens_b_ = NAN;
}

void Integrator::sensitivities(std::vector<double>* out) const {
  double tret = 0;
  check(CVodeGetSens(h_->mem.get(), &tret, h_->yS.get()), "CVodeGetSens", t_);
  copy_sensitivities(out);
}

void Integrator::copy_sensitivities(std::vector<double>* out) const {
  N_Vector* yS = h_->yS.get();
  out->resize(static_cast<size_t>(ns_) * n_);
  for (int i = 0; i < ns_; ++i) std::memcpy(&(*out)[i * n_], N_VGetArrayPointer(yS[i]), sizeof(double) * n_);
}

namespace {

/// The cubic Hermite interpolant at s in [0, 1] of a step of length h.
inline void hermite(double s, double h, const std::vector<double>& a, const std::vector<double>& da,
                    const std::vector<double>& b, const std::vector<double>& db, double* out) {
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = (s3 - 2 * s2 + s) * h, h01 = -2 * s3 + 3 * s2, h11 = (s3 - s2) * h;
  for (size_t j = 0; j < a.size(); ++j) out[j] = h00 * a[j] + h10 * da[j] + h01 * b[j] + h11 * db[j];
}

}  // namespace

/// The state's values and slopes at both ends of the solver's last step.
void Integrator::take_step_ends() {
  void* mem = h_->mem.get();
  double tn = 0, hu = 0;
  check(CVodeGetCurrentTime(mem, &tn), "CVodeGetCurrentTime", t_);
  check(CVodeGetLastStep(mem, &hu), "CVodeGetLastStep", t_);
  step_a_ = tn - hu;
  step_b_ = tn;
  N_Vector v = h_->y.get();  // (CVode has returned: y is scratch until the next call)
  auto take = [&](double t, int k, std::vector<double>* out) {
    check(CVodeGetDky(mem, t, k, v), "CVodeGetDky", t);
    out->assign(N_VGetArrayPointer(v), N_VGetArrayPointer(v) + n_);
  };
  take(step_a_, 0, &ya_);
  take(step_a_, 1, &dya_);
  take(step_b_, 1, &dyb_);
  take(step_b_, 0, &yb_);  // (last: y holds the step's end again)
}

Integrator::Result Integrator::advance_on_step(double tout, double* y, double* t) {
  if (!initialised_) throw SolverError("Integrator::advance_on_step before reinit", tout);
  if (system_.num_roots() > 0) return advance(tout, y, t);
  h_->last_error.clear();
  Result result = Result::kReached;
  if (tout < step_a_) throw SolverError("Integrator::advance_on_step: tout before the last step", tout);
  if (!(tout <= step_b_)) {
    double tret = t_;
    int flag = CV_SUCCESS;
    long steps = 0;  // (CV_NORMAL's own limit per call, CV_TOO_MUCH_WORK)
    do {
      flag = CVode(h_->mem.get(), tout, h_->y.get(), &tret, CV_ONE_STEP);
      check(flag, "CVode", tret);
      if (++steps > options_.max_steps)
        throw SolverError("CVode failed at t = " + std::to_string(tret) + " s: " + std::to_string(options_.max_steps) +
                              " steps towards t = " + std::to_string(tout) + " s (too much work)",
                          tret);
    } while (tret < tout && flag != CV_TSTOP_RETURN);
    take_step_ends();
    if (flag == CV_TSTOP_RETURN && tret < tout) tout = tret, result = Result::kStopTime;
  }
  t_ = tout;
  hermite((tout - step_a_) / (step_b_ - step_a_), step_b_ - step_a_, ya_, dya_, yb_, dyb_, y);
  *t = tout;
  return result;
}

void Integrator::sensitivities_on_step(std::vector<double>* out) {
  const size_t m = static_cast<size_t>(ns_) * n_;
  out->resize(m);
  void* mem = h_->mem.get();
  double tn = 0, hu = 0;  // the solver's last step, whichever call took it
  check(CVodeGetCurrentTime(mem, &tn), "CVodeGetCurrentTime", t_);
  check(CVodeGetLastStep(mem, &hu), "CVodeGetLastStep", t_);
  if (!(hu > 0) || !(t_ >= tn - hu && t_ <= tn)) {  // (no step yet)
    sensitivities(out);
    return;
  }
  if (sens_a_ != tn - hu || sens_b_ != tn) {
    sens_a_ = tn - hu;
    sens_b_ = tn;
    auto take = [&](double t, int k, std::vector<double>* v) {
      check(CVodeGetSensDky(mem, t, k, h_->yS.get()), "CVodeGetSensDky", t);
      copy_sensitivities(v);
    };
    take(sens_a_, 0, &sa_);
    take(sens_a_, 1, &dsa_);
    take(sens_b_, 0, &sb_);
    take(sens_b_, 1, &dsb_);
  }
  hermite((t_ - sens_a_) / (sens_b_ - sens_a_), sens_b_ - sens_a_, sa_, dsa_, sb_, dsb_, out->data());
}

long Integrator::num_steps() const {
  long v = 0;
  check(CVodeGetNumSteps(h_->mem.get(), &v), "CVodeGetNumSteps", t_);
  return v;
}

long Integrator::num_rhs_evals() const {
  long v = 0;
  check(CVodeGetNumRhsEvals(h_->mem.get(), &v), "CVodeGetNumRhsEvals", t_);
  return v;
}

}  // namespace nomoto
