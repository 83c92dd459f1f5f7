#pragma once
/// RAII owner of the SUNDIALS CVODES objects (context, vector, nonlinear or
/// linear solver, integrator memory, sensitivity vectors), after SUNDIALS'
/// examples/cvode/serial/cvDisc_dns.c: each handle is held by a unique_ptr
/// with its deleter from the line that creates it, so a failed check in the
/// constructor leaks nothing. Every SUNDIALS return is checked; a failure
/// throws SolverError naming the call and the time. The right-hand side never
/// throws into C. The calls that differ between SUNDIALS 6 and 7 live in
/// src/sim/sundials_compat.hpp only.

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

struct _generic_N_Vector;  // SUNDIALS N_Vector, kept out of the public header
struct _generic_SUNMatrix;  // SUNDIALS SUNMatrix

namespace nomoto {

class SolverError : public std::runtime_error {
 public:
  SolverError(const std::string& what, double t) : std::runtime_error(what), t_(t) {}
  double time() const { return t_; }

 private:
  double t_;
};

struct IntegratorOptions {
  /// CVODES's non-stiff Adams with fixed-point iteration, CVODES's BDF with
  /// dense Newton, or ARKODE's explicit Runge-Kutta (ERKStep, Bogacki-Shampine
  /// 3(2)): a one-step method, which carries nothing across a kink of the
  /// input and so needs no restart there (a multistep method restarts at
  /// order 1 at each one).
  /// kAuto: the closed loop's choice, by measurement (bench/loop_bench, 1 h
  /// of each law): ARKODE's ERK where the command changes at most ticks (a
  /// PID: 3x faster than Adams, 72,000 kinks an hour; a dead band), CVODES
  /// Adams for a relay and for a manoeuvre programme (a kink every few tens
  /// of seconds: Adams 2.5x faster than ERK). See closed_loop_method.
  enum class Method { kAdams, kBdf, kErk, kAuto };
  Method method = Method::kAdams;
  /// kErk's table: 3, Bogacki-Shampine 3(2) (4 stages, 3 new a step); 5,
  /// Dormand-Prince 5(4) (7 stages, 6 new). By measurement (bench/loop_bench,
  /// 1 h PID): calm, 3 is 1.4x faster (63 ms against 88; both within 1e-7
  /// deg of the RK4 reference); in a seaway, 5 is (108 ms against 170: the
  /// waves' higher frequencies cut 3's steps at these tolerances). The ship
  /// simulator takes 5 where the ship's sea moves, 3 in calm water.
  int erk_order = 3;
  double rtol = 1e-8;
  double atol = 1e-10;
  long max_steps = 200000;  ///< CVodeSetMaxNumSteps per call
  /// Whether the sensitivities enter the local error test (CVodeSetSensErrCon).
  /// Off (CVODES's default), the steps are those the state needs; on, a
  /// sensitivity that wants smaller steps gets them (twice as many steps on
  /// a 2,000 s turning circle, for a Jacobian whose accuracy only steers the
  /// fit's steps: its residuals are the state's).
  bool sensitivity_error_control = true;
};

/// An ODE y' = f(t, y) with optional root functions g(t, y).
class OdeSystem {
 public:
  virtual ~OdeSystem() = default;
  /// Returns 0 on success, > 0 for a recoverable error, < 0 to stop. Must not throw.
  virtual int rhs(double t, const double* y, double* ydot) = 0;
  virtual int num_roots() const { return 0; }
  virtual void roots(double /*t*/, const double* /*y*/, double* /*g*/) {}
  /// An analytic Jacobian df/dy for BDF's Newton iteration (otherwise CVODE's
  /// difference quotients): J row-major n x n. Must not throw.
  virtual bool has_jacobian() const { return false; }
  virtual int jacobian(double /*t*/, const double* /*y*/, double* /*J*/) { return -1; }
  /// Analytic forward-sensitivity right-hand sides, all at once:
  /// ySdot[i] = (df/dy) yS[i] + df/dp[plist[i]] (otherwise CVODES' difference
  /// quotients). Must not throw.
  virtual bool has_sensitivity_rhs() const { return false; }
  virtual int sensitivity_rhs(double /*t*/, const double* /*y*/, int /*ns*/, const int* /*plist*/,
                              const double* const* /*yS*/, double* const* /*ySdot*/) {
    return -1;
  }
};

/// What a simulation asks of an integrator: CVODES (Integrator) or ARKODE's
/// explicit Runge-Kutta (make_stepper with Method::kErk).
class Stepper {
 public:
  virtual ~Stepper() = default;
  /// (Re)starts the integration at (t0, y0), roots re-armed.
  virtual void reinit(double t0, const double* y0) = 0;
  /// The solver will not step past tstop (a kink or discontinuity of the
  /// input). It persists across reinit().
  virtual void set_stop_time(double tstop) = 0;
  /// Lifts the stop time (SUNDIALS 6 cannot clear one: a far one stands in).
  virtual void clear_stop_time() = 0;
  enum class Result { kReached, kRoot, kStopTime };
  /// Integrates towards tout (steps past it and interpolates, unless a stop
  /// time holds it); writes y at the returned time into y and that time into t.
  virtual Result advance(double tout, double* y, double* t) = 0;
  virtual long num_steps() const = 0;
  virtual long num_rhs_evals() const = 0;
  virtual long num_reinits() const = 0;
  /// A one-step method: at a stop time it holds the exact state and no
  /// history, so a kink of a continuous input there needs no reinit().
  virtual bool one_step() const = 0;
  /// "CVODES Adams", "CVODES BDF", "ARKODE ERK Bogacki-Shampine 3(2)", "ARKODE ERK Dormand-Prince 5(4)".
  virtual std::string name() const = 0;
};

/// "adams", "bdf", "erk", "auto"; parse_method throws std::invalid_argument
/// naming the choices.
const char* method_name(IntegratorOptions::Method m);
IntegratorOptions::Method parse_method(const std::string& name);

/// The integrator `options.method` names (not kAuto: resolved by the caller), for `system` of size n.
std::unique_ptr<Stepper> make_stepper(OdeSystem& system, int n, const IntegratorOptions& options);

class Integrator final : public Stepper {
 public:
  Integrator(OdeSystem& system, int n, const IntegratorOptions& options = {});
  ~Integrator() override;
  Integrator(const Integrator&) = delete;
  Integrator& operator=(const Integrator&) = delete;

  /// (Re)starts the integration at (t0, y0): CVodeReInit, roots re-armed.
  void reinit(double t0, const double* y0) override;
  void set_stop_time(double tstop) override;
  void clear_stop_time() override;
  /// Integrates towards tout (CV_NORMAL: steps past it and interpolates);
  /// writes y at the returned time into y and that time into t.
  Result advance(double tout, double* y, double* t) override;
  bool one_step() const override { return false; }
  std::string name() const override;
  /// The same for outputs many to a step (a recording's samples): the solver
  /// steps (CV_ONE_STEP) until a step ends at or past tout, and y there is
  /// the cubic Hermite interpolant on that step (its ends' values and slopes
  /// from CVODES's own interpolant, taken once per step): exact where the
  /// method's order is 3 or less, within h^4/384 of the fourth derivative
  /// above (far below the local error the tolerances allow at the steps a
  /// smooth solution takes). tout must not be before the last one;
  /// advance() where the system has root functions.
  Result advance_on_step(double tout, double* y, double* t);

  /// Forward sensitivities (CVODES, staggered corrector; the system's
  /// sensitivity_rhs() where it has one, else CVODES' difference-quotient
  /// sensitivity right-hand side) with respect to p[0..ns): the right-hand
  /// side must read its parameters from `p`, which CVODES perturbs; pbar are
  /// their scales, plist[i] the index in p of sensitivity i. Call before reinit(); reinit() then needs the initial
  /// sensitivities through set_initial_sensitivities().
  void enable_sensitivities(int ns, double* p, const std::vector<double>& pbar, const std::vector<int>& plist);
  /// yS0: ns vectors of size n, row-major (ns x n). Call right after reinit().
  void set_initial_sensitivities(const std::vector<double>& yS0);
  /// Sensitivities at the last returned time, ns x n row-major.
  void sensitivities(std::vector<double>* out) const;
  /// The same, from the cubic Hermite interpolant on the solver's last
  /// internal step (its ends' values and slopes from CVODES's own
  /// interpolant, taken once per step): exact where the method's order is 3
  /// or less, and within h^4/384 of the slope's third derivative above;
  /// for outputs many to a step (a recording's samples), one pass over the
  /// sensitivities per step instead of one per output.
  void sensitivities_on_step(std::vector<double>* out);
  int num_sensitivities() const { return ns_; }

  int size() const { return n_; }
  long num_steps() const override;
  long num_rhs_evals() const override;
  long num_reinits() const override { return reinits_; }
  double last_time() const { return t_; }

 private:
  void check(int flag, const char* call, double t) const;
  static int rhs_trampoline(double t, _generic_N_Vector* y, _generic_N_Vector* ydot, void* user);
  static int root_trampoline(double t, _generic_N_Vector* y, double* g, void* user);
  static int jac_trampoline(double t, _generic_N_Vector* y, _generic_N_Vector* fy, _generic_SUNMatrix* J,
                            void* user, _generic_N_Vector* t1, _generic_N_Vector* t2, _generic_N_Vector* t3);
  static int sens_trampoline(int ns, double t, _generic_N_Vector* y, _generic_N_Vector* ydot, _generic_N_Vector** yS,
                             _generic_N_Vector** ySdot, void* user, _generic_N_Vector* t1, _generic_N_Vector* t2);

  struct Handles;  // the SUNDIALS objects, each in its unique_ptr (integrator.cpp)
  OdeSystem& system_;
  int n_;
  IntegratorOptions options_;
  std::unique_ptr<Handles> h_;
  double t_ = 0.0;
  long reinits_ = 0;
  int ns_ = 0;
  std::vector<int> plist_;
  std::vector<const double*> sens_in_;
  std::vector<double*> sens_out_;
  std::vector<double> jac_;
  bool initialised_ = false;
  /// The Hermite data of the solver's last step [a, b]: the state's values
  /// and slopes at its ends (advance_on_step), the sensitivities' (ns x n
  /// each, sensitivities_on_step).
  double step_a_ = NAN, step_b_ = NAN;
  std::vector<double> ya_, dya_, yb_, dyb_;
  double sens_a_ = NAN, sens_b_ = NAN;
  std::vector<double> sa_, dsa_, sb_, dsb_;
  void take_step_ends();
  /// The sensitivity vectors CVODES last wrote (yS), ns x n row-major.
  void copy_sensitivities(std::vector<double>* out) const;
};

}  // namespace nomoto
