// CVODE wrapper. Every SUNDIALS call is checked; setup failures throw, step failures return flags.
#include "netcatch/core/cvode_integrator.h"

#include "fast_nvector.h"

#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunlinsol/sunlinsol_spgmr.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

namespace netcatch {

struct CvodeIntegrator::Impl {
  OdeSystem* sys = nullptr;
  CvodeOptions opts;
  SUNContext ctx = nullptr;
  void* mem = nullptr;
  N_Vector y = nullptr;
  N_Vector atol = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  SUNNonlinearSolver NLS = nullptr;
  std::int64_t n = 0;
  // Sparse pattern (copied into CVODE's matrix on every Jacobian call; memcpy, no allocation).
  std::vector<std::int64_t> colptr, rowind;
  std::vector<double> jac_values;  // scratch for the dense path
  std::string last_message;
};

namespace {

// CVodeGetReturnFlagName returns a malloc'ed string that the caller must free.
std::string FlagName(int flag) {
  char* name = CVodeGetReturnFlagName(flag);
  std::string s = name ? name : "unknown flag";
  std::free(name);
  return s;
}

void Check(int flag, const char* what) {
  if (flag < 0) throw std::runtime_error(std::string("CVODE setup failed in ") + what + ": flag " + std::to_string(flag) +
                                         " (" + FlagName(flag) + ")");
}
template <class P>
P CheckPtr(P p, const char* what) {
  if (!p) throw std::runtime_error(std::string("SUNDIALS allocation failed in ") + what);
  return p;
}

int RhsCb(sunrealtype t, N_Vector y, N_Vector ydot, void* ud) {
  auto* im = static_cast<CvodeIntegrator::Impl*>(ud);
  return im->sys->Rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
}

int SparseJacCb(sunrealtype t, N_Vector y, N_Vector, SUNMatrix J, void* ud, N_Vector, N_Vector, N_Vector) {
  auto* im = static_cast<CvodeIntegrator::Impl*>(ud);
  const std::int64_t nnz = static_cast<std::int64_t>(im->rowind.size());
  if (SUNSparseMatrix_NNZ(J) < nnz) return -1;  // CVODE never shrinks it; guard anyway
  std::memcpy(SUNSparseMatrix_IndexPointers(J), im->colptr.data(), im->colptr.size() * sizeof(sunindextype));
  std::memcpy(SUNSparseMatrix_IndexValues(J), im->rowind.data(), im->rowind.size() * sizeof(sunindextype));
  return im->sys->JacobianValues(t, N_VGetArrayPointer(y), SUNSparseMatrix_Data(J));
}

int DenseJacCb(sunrealtype t, N_Vector y, N_Vector, SUNMatrix J, void* ud, N_Vector, N_Vector, N_Vector) {
  auto* im = static_cast<CvodeIntegrator::Impl*>(ud);
  int rc = im->sys->JacobianValues(t, N_VGetArrayPointer(y), im->jac_values.data());
  if (rc != 0) return rc;
  SUNMatZero(J);
  for (std::int64_t c = 0; c < im->n; ++c) {
    double* col = SUNDenseMatrix_Column(J, c);
    for (std::int64_t k = im->colptr[c]; k < im->colptr[c + 1]; ++k) col[im->rowind[k]] = im->jac_values[k];
  }
  return 0;
}

int PsetupCb(sunrealtype t, N_Vector y, N_Vector, booleantype, booleantype* jcur, sunrealtype gamma, void* ud) {
  auto* im = static_cast<CvodeIntegrator::Impl*>(ud);
  *jcur = SUNTRUE;
  return im->sys->PrecSetup(t, N_VGetArrayPointer(y), gamma);
}

int PsolveCb(sunrealtype, N_Vector, N_Vector, N_Vector r, N_Vector z, sunrealtype, sunrealtype, int, void* ud) {
  auto* im = static_cast<CvodeIntegrator::Impl*>(ud);
  return im->sys->PrecSolve(N_VGetArrayPointer(r), N_VGetArrayPointer(z));
}

void ErrCb(int, const char* module, const char* function, char* msg, void* ud) {
  auto* im = static_cast<CvodeIntegrator::Impl*>(ud);
  im->last_message = std::string(module) + "::" + function + ": " + msg;
}

}  // namespace

CvodeIntegrator::CvodeIntegrator(OdeSystem& sys, const CvodeOptions& o, double t0, const double* y0)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.sys = &sys;
  m.opts = o;
  m.n = sys.size();
  Check(SUNContext_Create(nullptr, &m.ctx), "SUNContext_Create");
  m.y = CheckPtr(N_VNew_Serial(m.n, m.ctx), "N_VNew_Serial");
  std::memcpy(N_VGetArrayPointer(m.y), y0, sizeof(double) * m.n);
  if (o.fast_kernels) detail::InstallFastSerialOps(m.y);  // CVODE's clones of y inherit the ops
  m.mem = CheckPtr(CVodeCreate(o.method == CvodeOptions::Method::kBdf ? CV_BDF : CV_ADAMS, m.ctx), "CVodeCreate");
  Check(CVodeSetErrHandlerFn(m.mem, ErrCb, &m), "CVodeSetErrHandlerFn");
  Check(CVodeInit(m.mem, RhsCb, t0, m.y), "CVodeInit");
  Check(CVodeSetUserData(m.mem, &m), "CVodeSetUserData");
  if (o.atol.size() == 1) {
    Check(CVodeSStolerances(m.mem, o.rtol, o.atol[0]), "CVodeSStolerances");
  } else if (static_cast<std::int64_t>(o.atol.size()) == m.n) {
    m.atol = CheckPtr(N_VNew_Serial(m.n, m.ctx), "N_VNew_Serial");
    if (o.fast_kernels) detail::InstallFastSerialOps(m.atol);
    std::memcpy(N_VGetArrayPointer(m.atol), o.atol.data(), sizeof(double) * m.n);
    Check(CVodeSVtolerances(m.mem, o.rtol, m.atol), "CVodeSVtolerances");
  } else {
    throw std::invalid_argument("CvodeOptions.atol must have 1 or size() entries");
  }
  Check(CVodeSetMaxNumSteps(m.mem, o.max_num_steps), "CVodeSetMaxNumSteps");
  if (o.max_step > 0) Check(CVodeSetMaxStep(m.mem, o.max_step), "CVodeSetMaxStep");
  if (o.init_step > 0) Check(CVodeSetInitStep(m.mem, o.init_step), "CVodeSetInitStep");
  if (o.max_order > 0) Check(CVodeSetMaxOrd(m.mem, o.max_order), "CVodeSetMaxOrd");
  if (o.max_nonlin_iters > 0) Check(CVodeSetMaxNonlinIters(m.mem, o.max_nonlin_iters), "CVodeSetMaxNonlinIters");

  if (o.lsetup_frequency > 0) Check(CVodeSetLSetupFrequency(m.mem, o.lsetup_frequency), "CVodeSetLSetupFrequency");
  if (o.delta_gamma_max > 0) Check(CVodeSetDeltaGammaMaxLSetup(m.mem, o.delta_gamma_max), "CVodeSetDeltaGammaMaxLSetup");

  const bool needs_jac = o.linear == CvodeOptions::Linear::kKlu || o.linear == CvodeOptions::Linear::kDense;
  if (needs_jac && !sys.HasSparseJacobian())
    throw std::invalid_argument("the KLU and dense linear solvers need the system's analytic Jacobian");
  if (needs_jac) {
    m.colptr.resize(m.n + 1);
    m.rowind.resize(sys.JacobianNnz());
    sys.JacobianPattern(m.colptr.data(), m.rowind.data());
  }
  auto jac_frequency = [&] {
    if (o.jac_eval_frequency > 0) Check(CVodeSetJacEvalFrequency(m.mem, o.jac_eval_frequency), "CVodeSetJacEvalFrequency");
  };
  switch (o.linear) {
    case CvodeOptions::Linear::kKlu:
      m.A = CheckPtr(SUNSparseMatrix(m.n, m.n, sys.JacobianNnz(), CSC_MAT, m.ctx), "SUNSparseMatrix");
      if (o.fast_kernels) detail::InstallFastSparseOps(m.A);
      m.LS = CheckPtr(SUNLinSol_KLU(m.y, m.A, m.ctx), "SUNLinSol_KLU");
      Check(SUNLinSol_KLUSetOrdering(m.LS, o.klu_ordering), "SUNLinSol_KLUSetOrdering");
      Check(CVodeSetLinearSolver(m.mem, m.LS, m.A), "CVodeSetLinearSolver");
      Check(CVodeSetJacFn(m.mem, SparseJacCb), "CVodeSetJacFn");
      jac_frequency();
      break;
    case CvodeOptions::Linear::kDense:
      m.jac_values.resize(sys.JacobianNnz());
      m.A = CheckPtr(SUNDenseMatrix(m.n, m.n, m.ctx), "SUNDenseMatrix");
      m.LS = CheckPtr(SUNLinSol_Dense(m.y, m.A, m.ctx), "SUNLinSol_Dense");
      Check(CVodeSetLinearSolver(m.mem, m.LS, m.A), "CVodeSetLinearSolver");
      Check(CVodeSetJacFn(m.mem, DenseJacCb), "CVodeSetJacFn");
      jac_frequency();
      break;
    case CvodeOptions::Linear::kSpgmr: {
      const bool prec = o.spgmr_precondition && sys.HasPreconditioner();
      m.LS = CheckPtr(SUNLinSol_SPGMR(m.y, prec ? SUN_PREC_LEFT : SUN_PREC_NONE, o.spgmr_krylov_dim, m.ctx),
                      "SUNLinSol_SPGMR");
      Check(CVodeSetLinearSolver(m.mem, m.LS, nullptr), "CVodeSetLinearSolver");
      if (prec) Check(CVodeSetPreconditioner(m.mem, PsetupCb, PsolveCb), "CVodeSetPreconditioner");
      break;
    }
    case CvodeOptions::Linear::kFixedPoint:
      m.NLS = CheckPtr(SUNNonlinSol_FixedPoint(m.y, o.fixed_point_accel, m.ctx), "SUNNonlinSol_FixedPoint");
      Check(CVodeSetNonlinearSolver(m.mem, m.NLS), "CVodeSetNonlinearSolver");
      break;
  }
}

CvodeIntegrator::~CvodeIntegrator() {
  Impl& m = *impl_;
  if (m.mem) CVodeFree(&m.mem);
  if (m.NLS) SUNNonlinSolFree(m.NLS);
  if (m.LS) SUNLinSolFree(m.LS);
  if (m.A) SUNMatDestroy(m.A);
  if (m.atol) N_VDestroy(m.atol);
  if (m.y) N_VDestroy(m.y);
  if (m.ctx) SUNContext_Free(&m.ctx);
}

int CvodeIntegrator::AdvanceTo(double tout, double* t_reached) {
  impl_->last_message.clear();
  sunrealtype t = 0;
  const int flag = CVode(impl_->mem, tout, impl_->y, &t, CV_NORMAL);
  *t_reached = t;
  return flag;
}

const double* CvodeIntegrator::state() const { return N_VGetArrayPointer(impl_->y); }

CvodeStats CvodeIntegrator::Stats() const {
  const Impl& m = *impl_;
  CvodeStats s;
  // Every getter's flag is checked: a failure here is a programming error (wrong memory block).
  auto get = [](int flag, const char* what) {
    if (flag < 0) throw std::logic_error(std::string("CVODE ") + what + " failed: " + FlagName(flag));
  };
  get(CVodeGetNumSteps(m.mem, &s.steps), "CVodeGetNumSteps");
  get(CVodeGetNumRhsEvals(m.mem, &s.rhs_evals), "CVodeGetNumRhsEvals");
  get(CVodeGetNumLinSolvSetups(m.mem, &s.lin_setups), "CVodeGetNumLinSolvSetups");
  get(CVodeGetNumErrTestFails(m.mem, &s.err_test_fails), "CVodeGetNumErrTestFails");
  get(CVodeGetNumNonlinSolvIters(m.mem, &s.nonlin_iters), "CVodeGetNumNonlinSolvIters");
  get(CVodeGetNumNonlinSolvConvFails(m.mem, &s.nonlin_conv_fails), "CVodeGetNumNonlinSolvConvFails");
  get(CVodeGetLastOrder(m.mem, &s.last_order), "CVodeGetLastOrder");
  get(CVodeGetLastStep(m.mem, &s.last_step), "CVodeGetLastStep");
  if (m.LS) {  // linear-solver counters exist only with a linear solver attached
    get(CVodeGetNumJacEvals(m.mem, &s.jac_evals), "CVodeGetNumJacEvals");
    get(CVodeGetNumLinIters(m.mem, &s.lin_iters), "CVodeGetNumLinIters");
    get(CVodeGetNumPrecEvals(m.mem, &s.prec_evals), "CVodeGetNumPrecEvals");
    get(CVodeGetNumPrecSolves(m.mem, &s.prec_solves), "CVodeGetNumPrecSolves");
    get(CVodeGetNumJtimesEvals(m.mem, &s.jtimes_evals), "CVodeGetNumJtimesEvals");
    get(CVodeGetNumLinRhsEvals(m.mem, &s.rhs_evals_ls), "CVodeGetNumLinRhsEvals");
  }
  return s;
}

std::string CvodeIntegrator::LastError(int flag) const {
  std::string s = FlagName(flag);
  if (!impl_->last_message.empty()) s += ": " + impl_->last_message;
  return s;
}

}  // namespace netcatch
