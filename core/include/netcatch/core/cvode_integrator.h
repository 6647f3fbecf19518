// netcatch/core/cvode_integrator.h — a thin, checked wrapper of SUNDIALS CVODE (v6 API).
//
// The model is an OdeSystem: y' = f(t, y) with, optionally, an analytic Jacobian in compressed
// sparse column (CSC) form with a fixed pattern. The wrapper selects the method and the linear
// solver, checks every CVODE return code, captures CVODE's own error message, and reports the
// integrator statistics. A failed step is returned as a flag; the caller keeps the partial
// trajectory and turns the flag into its RunStatus.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace netcatch {

/// y' = f(t, y). Implementations must not allocate in Rhs/JacobianValues (called per step).
class OdeSystem {
 public:
  virtual ~OdeSystem() = default;
  virtual std::int64_t size() const = 0;
  /// ydot = f(t, y); both arrays of size(). Returns 0, or > 0 for a recoverable failure
  /// (e.g. non-finite input), < 0 for an unrecoverable one.
  virtual int Rhs(double t, const double* y, double* ydot) = 0;

  /// Sparse analytic Jacobian df/dy in CSC with a fixed pattern that stores every diagonal entry.
  virtual bool HasSparseJacobian() const { return false; }
  virtual std::int64_t JacobianNnz() const { return 0; }
  /// colptr: size()+1 entries; rowind: JacobianNnz() entries (sorted within each column).
  virtual void JacobianPattern(std::int64_t* /*colptr*/, std::int64_t* /*rowind*/) const {}
  /// values: JacobianNnz() entries in the pattern's order.
  virtual int JacobianValues(double /*t*/, const double* /*y*/, double* /*values*/) { return -1; }

  /// Optional preconditioner for SPGMR: set up P ~ I - gamma J at (t, y); solve P z = r.
  virtual bool HasPreconditioner() const { return false; }
  virtual int PrecSetup(double /*t*/, const double* /*y*/, double /*gamma*/) { return -1; }
  virtual int PrecSolve(const double* /*r*/, double* /*z*/) const { return -1; }
};

struct CvodeOptions {
  enum class Method { kBdf, kAdams };
  enum class Linear {
    kKlu,        // Newton + KLU sparse direct, analytic Jacobian
    kDense,      // Newton + dense LU, analytic Jacobian scattered into a dense matrix
    kSpgmr,      // Newton + matrix-free SPGMR (difference-quotient J v), optional preconditioner
    kFixedPoint  // no linear solver: fixed-point (functional) iteration
  };
  Method method = Method::kBdf;
  Linear linear = Linear::kKlu;
  double rtol = 1e-6;
  std::vector<double> atol;  // size 1 (scalar) or size() (per component)
  double max_step = 0;       // s, 0 = no limit
  double init_step = 0;      // s, 0 = CVODE's estimate
  int max_order = 0;         // 0 = method's default (BDF 5, Adams 12)
  long max_num_steps = 10'000'000;
  int klu_ordering = 0;      // 0 AMD, 1 COLAMD, 2 natural
  int spgmr_krylov_dim = 0;  // 0 = SUNDIALS default (5)
  bool spgmr_precondition = false;
  int fixed_point_accel = 0; // Anderson acceleration vectors for fixed-point
  int max_nonlin_iters = 0;  // 0 = CVODE default (3)
  long lsetup_frequency = 0;  // steps between linear-solver setups (0 = CVODE default 20)
  long jac_eval_frequency = 0; // steps between Jacobian evaluations (0 = CVODE default 51)
  double delta_gamma_max = 0;  // relative gamma change forcing a setup (0 = CVODE default 0.3)
  bool fast_kernels = true;  // optimised vector/matrix kernels (Debian's libsundials is -O0)
};

struct CvodeStats {
  long steps = 0, rhs_evals = 0, jac_evals = 0, lin_setups = 0, nonlin_iters = 0,
       nonlin_conv_fails = 0, err_test_fails = 0, lin_iters = 0, prec_evals = 0,
       prec_solves = 0, jtimes_evals = 0, rhs_evals_ls = 0;
  int last_order = 0;
  double last_step = 0;
};

class CvodeIntegrator {
 public:
  /// Sets up CVODE for sys from (t0, y0). Throws std::runtime_error if a setup call fails
  /// (a programming or resource error, not a run failure).
  CvodeIntegrator(OdeSystem& sys, const CvodeOptions& opts, double t0, const double* y0);
  ~CvodeIntegrator();
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  /// Integrates to tout (CV_NORMAL). Returns CVODE's flag (>= 0 success, < 0 failure) and sets
  /// *t_reached. On failure, state() holds the last successful state.
  int AdvanceTo(double tout, double* t_reached);
  const double* state() const;
  CvodeStats Stats() const;
  /// "CV_CONV_FAILURE: <CVODE's message>" for the last failure (or the flag's name).
  std::string LastError(int flag) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace netcatch
