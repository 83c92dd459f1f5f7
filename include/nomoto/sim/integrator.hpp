#pragma once
/// RAII owner of the SUNDIALS CVODES objects (context, vector, nonlinear or
/// linear solver, integrator memory), after examples/cvode/serial/cvDisc_dns.c.
/// Every SUNDIALS return is checked; a failure throws SolverError naming the
/// call and the time. The right-hand side never throws into C.

#include <stdexcept>
#include <string>
#include <vector>

struct _generic_N_Vector;  // SUNDIALS N_Vector, kept out of the public header

namespace nomoto {

class SolverError : public std::runtime_error {
 public:
  SolverError(const std::string& what, double t) : std::runtime_error(what), t_(t) {}
  double time() const { return t_; }

 private:
  double t_;
};

struct IntegratorOptions {
  enum class Method { kAdams, kBdf };
  Method method = Method::kAdams;  ///< non-stiff Adams with fixed-point iteration, or BDF + dense Newton
  double rtol = 1e-8;
  double atol = 1e-10;
  long max_steps = 200000;  ///< CVodeSetMaxNumSteps per call
};

/// An ODE y' = f(t, y) with optional root functions g(t, y).
class OdeSystem {
 public:
  virtual ~OdeSystem() = default;
  /// Returns 0 on success, > 0 for a recoverable error, < 0 to stop. Must not throw.
  virtual int rhs(double t, const double* y, double* ydot) = 0;
  virtual int num_roots() const { return 0; }
  virtual void roots(double /*t*/, const double* /*y*/, double* /*g*/) {}
};

class Integrator {
 public:
  Integrator(OdeSystem& system, int n, const IntegratorOptions& options = {});
  ~Integrator();
  Integrator(const Integrator&) = delete;
  Integrator& operator=(const Integrator&) = delete;

  /// (Re)starts the integration at (t0, y0): CVodeReInit, roots re-armed.
  void reinit(double t0, const double* y0);
  /// The solver will not step past tstop (a kink or discontinuity of the
  /// input). SUNDIALS 6.4 has no way to clear it, and it persists across
  /// CVodeReInit: set a far one (e.g. t + 1e12) to lift it.
  void set_stop_time(double tstop);

  enum class Result { kReached, kRoot, kStopTime };
  /// Integrates towards tout (CV_NORMAL: steps past it and interpolates);
  /// writes y at the returned time into y and that time into t.
  Result advance(double tout, double* y, double* t);
  /// Which roots were found at the last kRoot (+1 rising, -1 falling, 0 none).
  std::vector<int> root_info() const;

  /// Forward sensitivities (CVODES, staggered corrector, difference-quotient
  /// sensitivity right-hand side) with respect to p[0..ns): the right-hand
  /// side must read its parameters from `p`, which CVODES perturbs; pbar are
  /// their scales, plist[i] the index in p of sensitivity i. Call before reinit(); reinit() then needs the initial
  /// sensitivities through set_initial_sensitivities().
  void enable_sensitivities(int ns, double* p, const std::vector<double>& pbar, const std::vector<int>& plist);
  /// yS0: ns vectors of size n, row-major (ns x n). Call right after reinit().
  void set_initial_sensitivities(const std::vector<double>& yS0);
  /// Sensitivities at the last returned time, ns x n row-major.
  void sensitivities(std::vector<double>* out) const;
  int num_sensitivities() const { return ns_; }

  int size() const { return n_; }
  long num_steps() const;
  long num_rhs_evals() const;
  long num_reinits() const { return reinits_; }
  double last_time() const { return t_; }
  /// Interpolated y at t within the last step (CVodeGetDky with k = 0).
  void interpolate(double t, double* y) const;

 private:
  void check(int flag, const char* call, double t) const;
  static int rhs_trampoline(double t, _generic_N_Vector* y, _generic_N_Vector* ydot, void* user);
  static int root_trampoline(double t, _generic_N_Vector* y, double* g, void* user);
  static void err_handler(int code, const char* module, const char* function, char* msg, void* user);

  OdeSystem& system_;
  int n_;
  IntegratorOptions options_;
  void* ctx_ = nullptr;   // SUNContext
  void* y_ = nullptr;     // N_Vector
  void* mem_ = nullptr;   // CVODES memory
  void* nls_ = nullptr;   // SUNNonlinearSolver
  void* A_ = nullptr;     // SUNMatrix
  void* ls_ = nullptr;    // SUNLinearSolver
  double t_ = 0.0;
  long reinits_ = 0;
  int ns_ = 0;
  void* yS_ = nullptr;  // N_Vector* (ns of them)
  bool sens_initialised_ = false;
  bool initialised_ = false;
  mutable std::string last_error_;
};

}  // namespace nomoto
