#pragma once
// The SUNDIALS calls whose form differs between versions, in one place (the
// rest of the integrator uses the API common to SUNDIALS 6 and 7). Built and
// tested against Debian's SUNDIALS 6.4; the SUNDIALS 7 branches follow its
// documentation (SUNContext_Create takes a communicator, errors go through
// SUNContext_PushErrHandler, CVodeClearStopTime exists) and are untested here.
#include <cvodes/cvodes.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_nvector.h>
#include <sundials/sundials_version.h>

#include <string>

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

/// Routes CVODES' error messages into *last (the integrator adds them to its
/// SolverError). Returns the SUNDIALS flag.
inline int capture_errors(void* cvode_mem, SUNContext ctx, std::string* last) {
#if SUNDIALS_VERSION_MAJOR >= 7
  (void)cvode_mem;
  return SUNContext_PushErrHandler(
      ctx,
      [](int line, const char* func, const char* file, const char* msg, SUNErrCode code, void* user, SUNContext) {
        *static_cast<std::string*>(user) = std::string(func) + " (" + std::to_string(code) + ", " + file + ":" +
                                           std::to_string(line) + "): " + (msg ? msg : "");
      },
      last);
#else
  (void)ctx;
  return CVodeSetErrHandlerFn(
      cvode_mem,
      [](int code, const char* module, const char* function, char* msg, void* user) {
        *static_cast<std::string*>(user) =
            std::string(module) + "/" + function + " (" + std::to_string(code) + "): " + msg;
      },
      last);
#endif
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
