#pragma once
// The SUNDIALS calls whose form differs between versions, in one place (the
// rest of the integrator uses the API common to SUNDIALS 6 and 7). Built and
// tested against Debian's SUNDIALS 6.4; the SUNDIALS 7 branches follow its
// documentation (SUNContext_Create takes a communicator, errors go through
// SUNContext_PushErrHandler, CVodeClearStopTime exists) and are untested here.
#include <arkode/arkode_erkstep.h>
#include <cvodes/cvodes.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_nvector.h>
#include <sundials/sundials_version.h>

#include <sstream>
#include <string>

#include "nomoto/sim/integrator.hpp"

namespace nomoto::sundials {

/// The deleters of the handles both integrators hold (Integrator's CVODES,
/// ErkIntegrator's ARKODE), for their unique_ptrs.
struct FreeContext {
  void operator()(SUNContext c) const { SUNContext_Free(&c); }
};
struct FreeVector {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};

/// Creates a context; returns the SUNDIALS flag.
inline int context_create(SUNContext* ctx) {
#if SUNDIALS_VERSION_MAJOR >= 7
  return SUNContext_Create(SUN_COMM_NULL, ctx);
#else
  return SUNContext_Create(nullptr, ctx);
#endif
}

/// A SUNDIALS error message in the form the integrators add to their SolverError.
inline std::string error_text(int code, const char* module, const char* function, const char* msg) {
  return std::string(module) + "/" + function + " (" + std::to_string(code) + "): " + (msg ? msg : "");
}

/// Routes a solver's error messages into *last (the integrator adds them to
/// its SolverError); `set_handler` is the package's own setter under
/// SUNDIALS 6 (CVodeSetErrHandlerFn, ERKStepSetErrHandlerFn), the context's
/// handler stack under 7. Returns the SUNDIALS flag.
template <class SetHandler>
inline int capture_errors(void* mem, SUNContext ctx, std::string* last, SetHandler set_handler) {
#if SUNDIALS_VERSION_MAJOR >= 7
  (void)mem, (void)set_handler;
  return SUNContext_PushErrHandler(
      ctx,
      [](int line, const char* func, const char* file, const char* msg, SUNErrCode code, void* user, SUNContext) {
        *static_cast<std::string*>(user) = std::string(func) + " (" + std::to_string(code) + ", " + file + ":" +
                                           std::to_string(line) + "): " + (msg ? msg : "");
      },
      last);
#else
  (void)ctx;
  return set_handler(
      mem,
      [](int code, const char* module, const char* function, char* msg, void* user) {
        *static_cast<std::string*>(user) = error_text(code, module, function, msg);
      },
      last);
#endif
}
/// CVODES's messages (capture_errors).
inline int capture_cvode_errors(void* cvode_mem, SUNContext ctx, std::string* last) {
#if SUNDIALS_VERSION_MAJOR >= 7
  return capture_errors(cvode_mem, ctx, last, nullptr);
#else
  return capture_errors(cvode_mem, ctx, last, &CVodeSetErrHandlerFn);
#endif
}

/// ARKODE ERKStep's messages (capture_errors).
inline int capture_erk_errors(void* erk_mem, SUNContext ctx, std::string* last) {
#if SUNDIALS_VERSION_MAJOR >= 7
  return capture_errors(erk_mem, ctx, last, nullptr);
#else
  return capture_errors(erk_mem, ctx, last, &ERKStepSetErrHandlerFn);
#endif
}

/// Throws SolverError naming the call, the time and the solver's last
/// message where a SUNDIALS call failed (flag < 0).
inline void check(int flag, const char* call, double t, const std::string& last_error) {
  if (flag >= 0) return;
  std::ostringstream o;
  o << call << " failed at t = " << t << " s with flag " << flag;
  if (!last_error.empty()) o << ": " << last_error;
  throw SolverError(o.str(), t);
}

/// Lifts a stop time set by CVodeSetStopTime. SUNDIALS 6 has no call for it
/// and keeps the stop time across CVodeReInit: one 1e12 s ahead stands in.
inline int clear_stop_time(void* cvode_mem, double t_now) {
#if SUNDIALS_VERSION_MAJOR >= 7
  (void)t_now;
  return CVodeClearStopTime(cvode_mem);
#else
  return CVodeSetStopTime(cvode_mem, t_now + 1e12);
#endif
}

}  // namespace nomoto::sundials
