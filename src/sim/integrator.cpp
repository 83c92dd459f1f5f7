#include "nomoto/sim/integrator.hpp"

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <cstring>
#include <sstream>

namespace nomoto {
namespace {
N_Vector nv(void* p) { return static_cast<N_Vector>(p); }
}  // namespace

Integrator::Integrator(OdeSystem& system, int n, const IntegratorOptions& options)
    : system_(system), n_(n), options_(options) {
  SUNContext ctx = nullptr;
  check(SUNContext_Create(nullptr, &ctx), "SUNContext_Create", 0.0);
  ctx_ = ctx;
  y_ = N_VNew_Serial(n, ctx);
  if (!y_) throw SolverError("N_VNew_Serial failed", 0.0);
  N_VConst(0.0, nv(y_));
  const int lmm = options_.method == IntegratorOptions::Method::kAdams ? CV_ADAMS : CV_BDF;
  mem_ = CVodeCreate(lmm, ctx);
  if (!mem_) throw SolverError("CVodeCreate failed", 0.0);
  check(CVodeSetErrHandlerFn(mem_, &Integrator::err_handler, this), "CVodeSetErrHandlerFn", 0.0);
  check(CVodeInit(mem_, &Integrator::rhs_trampoline, 0.0, nv(y_)),
        "CVodeInit", 0.0);
  check(CVodeSStolerances(mem_, options_.rtol, options_.atol), "CVodeSStolerances", 0.0);
  check(CVodeSetUserData(mem_, this), "CVodeSetUserData", 0.0);
  check(CVodeSetMaxNumSteps(mem_, options_.max_steps), "CVodeSetMaxNumSteps", 0.0);
  if (options_.method == IntegratorOptions::Method::kAdams) {
    SUNNonlinearSolver nls = SUNNonlinSol_FixedPoint(nv(y_), 0, ctx);
    if (!nls) throw SolverError("SUNNonlinSol_FixedPoint failed", 0.0);
    nls_ = nls;
    check(CVodeSetNonlinearSolver(mem_, nls), "CVodeSetNonlinearSolver", 0.0);
  } else {
    SUNMatrix A = SUNDenseMatrix(n, n, ctx);
    SUNLinearSolver ls = SUNLinSol_Dense(nv(y_), A, ctx);
    if (!A || !ls) throw SolverError("SUNDenseMatrix/SUNLinSol_Dense failed", 0.0);
    A_ = A;
    ls_ = ls;
    check(CVodeSetLinearSolver(mem_, ls, A), "CVodeSetLinearSolver", 0.0);
  }
  const int nr = system_.num_roots();
  if (nr > 0) {
    check(CVodeRootInit(mem_, nr, &Integrator::root_trampoline),
          "CVodeRootInit", 0.0);
  }
}

Integrator::~Integrator() {
  if (mem_) CVodeFree(&mem_);
  if (yS_) N_VDestroyVectorArray(static_cast<N_Vector*>(yS_), ns_);
  if (nls_) SUNNonlinSolFree(static_cast<SUNNonlinearSolver>(nls_));
  if (ls_) SUNLinSolFree(static_cast<SUNLinearSolver>(ls_));
  if (A_) SUNMatDestroy(static_cast<SUNMatrix>(A_));
  if (y_) N_VDestroy(nv(y_));
  if (ctx_) {
    SUNContext ctx = static_cast<SUNContext>(ctx_);
    SUNContext_Free(&ctx);
  }
}

void Integrator::err_handler(int code, const char* module, const char* function, char* msg,
                             void* user) {
  auto* self = static_cast<Integrator*>(user);
  std::ostringstream o;
  o << module << "/" << function << " (" << code << "): " << msg;
  self->last_error_ = o.str();
}

void Integrator::check(int flag, const char* call, double t) const {
  if (flag >= 0) return;
  std::ostringstream o;
  o << call << " failed at t = " << t << " s with flag " << flag;
  if (!last_error_.empty()) o << ": " << last_error_;
  throw SolverError(o.str(), t);
}

int Integrator::rhs_trampoline(double t, N_Vector y, N_Vector ydot, void* user) {
  auto* self = static_cast<Integrator*>(user);
  try {
    return self->system_.rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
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
  std::memcpy(N_VGetArrayPointer(nv(y_)), y0, sizeof(double) * n_);
  check(CVodeReInit(mem_, t0, nv(y_)), "CVodeReInit", t0);
  t_ = t0;
  ++reinits_;
  initialised_ = true;
}

void Integrator::set_stop_time(double tstop) { check(CVodeSetStopTime(mem_, tstop), "CVodeSetStopTime", t_); }


Integrator::Result Integrator::advance(double tout, double* y, double* t) {
  if (!initialised_) throw SolverError("Integrator::advance before reinit", tout);
  double tret = t_;
  last_error_.clear();
  const int flag = CVode(mem_, tout, nv(y_), &tret, CV_NORMAL);
  check(flag, "CVode", tret);
  t_ = tret;
  std::memcpy(y, N_VGetArrayPointer(nv(y_)), sizeof(double) * n_);
  *t = tret;
  if (flag == CV_ROOT_RETURN) return Result::kRoot;
  if (flag == CV_TSTOP_RETURN) return Result::kStopTime;
  return Result::kReached;
}

std::vector<int> Integrator::root_info() const {
  const int nr = system_.num_roots();
  std::vector<int> info(nr, 0);
  if (nr > 0) check(CVodeGetRootInfo(mem_, info.data()), "CVodeGetRootInfo", t_);
  return info;
}

void Integrator::interpolate(double t, double* y) const {
  N_Vector out = N_VClone(nv(y_));
  const int flag = CVodeGetDky(mem_, t, 0, out);
  if (flag >= 0) std::memcpy(y, N_VGetArrayPointer(out), sizeof(double) * n_);
  N_VDestroy(out);
  check(flag, "CVodeGetDky", t);
}

void Integrator::enable_sensitivities(int ns, double* p, const std::vector<double>& pbar,
                                      const std::vector<int>& plist) {
  if (ns <= 0) return;
  ns_ = ns;
  yS_ = N_VCloneVectorArray(ns, nv(y_));
  if (!yS_) throw SolverError("N_VCloneVectorArray failed", t_);
  auto* yS = static_cast<N_Vector*>(yS_);
  for (int i = 0; i < ns; ++i) N_VConst(0.0, yS[i]);
  check(CVodeSensInit1(mem_, ns, CV_STAGGERED, nullptr, yS), "CVodeSensInit1", t_);
  check(CVodeSensEEtolerances(mem_), "CVodeSensEEtolerances", t_);
  check(CVodeSetSensErrCon(mem_, SUNTRUE), "CVodeSetSensErrCon", t_);
  check(CVodeSetSensParams(mem_, p, const_cast<double*>(pbar.data()), const_cast<int*>(plist.data())),
        "CVodeSetSensParams", t_);
}

void Integrator::set_initial_sensitivities(const std::vector<double>& yS0) {
  auto* yS = static_cast<N_Vector*>(yS_);
  for (int i = 0; i < ns_; ++i) std::memcpy(N_VGetArrayPointer(yS[i]), &yS0[i * n_], sizeof(double) * n_);
  check(CVodeSensReInit(mem_, CV_STAGGERED, yS), "CVodeSensReInit", t_);
}

void Integrator::sensitivities(std::vector<double>* out) const {
  auto* yS = static_cast<N_Vector*>(yS_);
  double tret = 0;
  check(CVodeGetSens(mem_, &tret, yS), "CVodeGetSens", t_);
  out->resize(static_cast<size_t>(ns_) * n_);
  for (int i = 0; i < ns_; ++i) std::memcpy(&(*out)[i * n_], N_VGetArrayPointer(yS[i]), sizeof(double) * n_);
}

long Integrator::num_steps() const {
  long v = 0;
  check(CVodeGetNumSteps(mem_, &v), "CVodeGetNumSteps", t_);
  return v;
}

long Integrator::num_rhs_evals() const {
  long v = 0;
  check(CVodeGetNumRhsEvals(mem_, &v), "CVodeGetNumRhsEvals", t_);
  return v;
}

}  // namespace nomoto
