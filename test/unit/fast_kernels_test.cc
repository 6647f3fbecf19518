// core/src/fast_nvector.cc replaces SUNDIALS' N_Vector and sparse-matrix kernels (Debian's
// libsundials is built -O0). The replacement must not change the integration: the same shot with
// the stock kernels (CvodeOptions::fast_kernels = false) and with ours, for Adams + fixed point and
// BDF + Newton + KLU (which also uses the sparse copy / scale-add-identity / matvec kernels).
// Element-wise kernels do the same IEEE operations; the reductions (dot product, weighted RMS norm)
// sum in four fixed partial sums instead of one running sum, so the error norms differ in the last
// bits and CVODE's step sizes by as much: the trajectories agree to far below the solver tolerance,
// not bit for bit. A wrong kernel (a sign, a skipped element) moves them by millimetres or more.
//
// Our kernels have two builds of one source (fast_nvector_kernels.inc): baseline x86-64 (SSE2) and
// AVX2, the CPU's best chosen by default. They must agree bit for bit (same operations in the same
// order; FMA contraction or a reassociated reduction would break it): every kernel on the same
// vectors, and the same two shots with each build pinned (detail::PinKernelIsa). Skipped, with
// the reason, on a CPU without AVX2. Planted: the AVX2 build compiled with "avx2,fma" fails both.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>

#include "fast_nvector.h"  // core/src: the kernels' two builds
#include "netcatch/core/cvode_integrator.h"
#include "test_util.h"

namespace netcatch {
namespace {

struct Shot {
  std::vector<double> y;
  CvodeStats stats;
  int flag = 0;
};

Shot Fly(const NetShotConfig& cfg, bool fast) {
  const NetModel m = BuildNetModel(cfg.net, cfg.gravity);
  NetDynamics dyn(m);
  CvodeOptions o = NetCvodeOptions(cfg.solver, dyn.size(), dyn.size());
  o.fast_kernels = fast;
  const std::vector<double> s0 = FoldedLaunchState(m, cfg.net, cfg.launch);
  CvodeIntegrator cv(dyn, o, 0.0, s0.data());
  Shot s;
  double t = 0;
  s.flag = cv.AdvanceTo(cfg.duration, &t);
  s.y.assign(cv.state(), cv.state() + dyn.size());
  s.stats = cv.Stats();
  return s;
}

void ExpectSameShot(const std::vector<std::string>& sets) {
  const NetShotConfig cfg = test::Config(sets);
  const Shot stock = Fly(cfg, false), fast = Fly(cfg, true);
  ASSERT_GE(stock.flag, 0);
  ASSERT_GE(fast.flag, 0);
  const std::size_t n = stock.y.size() / 2;  // positions first, then velocities (eq. (5))
  double dp = 0, dv = 0, span = 0;
  for (std::size_t i = 0; i < n; ++i) {
    dp = std::max(dp, std::fabs(stock.y[i] - fast.y[i]));
    dv = std::max(dv, std::fabs(stock.y[n + i] - fast.y[n + i]));
    span = std::max(span, std::fabs(stock.y[i]));
  }
  std::printf("  stock vs fast kernels: max |dp| %.3g m, max |dv| %.3g m/s; steps %ld vs %ld\n", dp, dv,
              stock.stats.steps, fast.stats.steps);
  // The shot moved (the net is metres downrange): the comparison is not of two launch states.
  EXPECT_GT(span, 0.5);
  // rtol 1e-6 / atol 1e-8 m: agreement 100x below the tolerance the solver itself works to.
  EXPECT_LE(dp, 1e-8 * std::max(1.0, span)) << "positions, m";
  EXPECT_LE(dv, 1e-6) << "velocities, m/s";
  // Same work, to within a few steps of the step-size controller's last-bit differences.
  EXPECT_NEAR(double(fast.stats.steps), double(stock.stats.steps), 0.02 * stock.stats.steps + 2);
}

TEST(FastKernels, AdamsShotMatchesStockSundials) {
  ExpectSameShot({"net.nodes_per_side=7", "solver.method=adams", "solver.rtol=1e-6", "duration=0.03"});
}

TEST(FastKernels, BdfKluShotMatchesStockSundials) {
  ExpectSameShot({"net.nodes_per_side=7", "solver.method=bdf-klu", "solver.rtol=1e-6", "duration=0.03"});
}

// ---- The AVX2 build against the baseline build, bit for bit.
constexpr const char* kNoAvx2 = "this CPU has no AVX2 (or the build has no AVX2 kernels): only the baseline runs here";

bool SameBits(const double* a, const double* b, std::size_t n, std::size_t* first = nullptr) {
  for (std::size_t i = 0; i < n; ++i)
    if (std::memcmp(a + i, b + i, sizeof(double)) != 0) {
      if (first) *first = i;
      return false;
    }
  return true;
}

TEST(FastKernels, Avx2BuildEqualsBaselineBitwiseOnAShot) {
  if (!detail::CpuHasAvx2()) GTEST_SKIP() << kNoAvx2;
  for (const char* method : {"solver.method=adams", "solver.method=bdf-klu"}) {
    SCOPED_TRACE(method);
    const NetShotConfig cfg = test::Config({"net.nodes_per_side=7", method, "solver.rtol=1e-6", "duration=0.03"});
    detail::PinKernelIsa(detail::KernelIsa::kBaseline);
    const Shot base = Fly(cfg, true);
    detail::PinKernelIsa(detail::KernelIsa::kAvx2);
    const Shot avx2 = Fly(cfg, true);
    detail::PinKernelIsa(detail::KernelIsa::kBest);
    ASSERT_GE(base.flag, 0);
    ASSERT_EQ(avx2.flag, base.flag);
    ASSERT_EQ(avx2.y.size(), base.y.size());
    std::size_t k = 0;
    EXPECT_TRUE(SameBits(avx2.y.data(), base.y.data(), base.y.size(), &k))
        << "first differing state component " << k << ": " << avx2.y[k] << " vs " << base.y[k];
    EXPECT_EQ(avx2.stats.steps, base.stats.steps);
    EXPECT_EQ(avx2.stats.rhs_evals, base.stats.rhs_evals);
    EXPECT_EQ(avx2.stats.err_test_fails, base.stats.err_test_fails);
    EXPECT_EQ(avx2.stats.last_step, base.stats.last_step);
  }
}

// Every kernel, including those CVODE did not call on the shots, on the same vectors: a length that
// is no multiple of the 4-wide partial sums or of a vector register (the loops' tails), values of
// both signs over 8 decades and a few exact zeros (InvTest, Compare).
TEST(FastKernels, Avx2BuildEqualsBaselineBitwiseKernelByKernel) {
  if (!detail::CpuHasAvx2()) GTEST_SKIP() << kNoAvx2;
  SUNContext ctx = nullptr;
  ASSERT_EQ(SUNContext_Create(nullptr, &ctx), 0);
  constexpr sunindextype n = 1003;
  auto vec = [&] { return N_VNew_Serial(n, ctx); };
  N_Vector x = vec(), y = vec(), w = vec(), zb = vec(), za = vec(), ob = vec(), oa = vec(), x2 = vec();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0), e(-4.0, 4.0);
  for (sunindextype i = 0; i < n; ++i) {
    NV_Ith_S(x, i) = (i % 97 == 0) ? 0.0 : u(rng) * std::pow(10.0, e(rng));
    NV_Ith_S(y, i) = u(rng) * std::pow(10.0, e(rng));
    NV_Ith_S(w, i) = std::fabs(u(rng)) * 1e6 + 1.0;
    NV_Ith_S(x2, i) = u(rng);
  }
  detail::PinKernelIsa(detail::KernelIsa::kBaseline);  // ob / oa only carry the two builds' ops tables
  detail::InstallFastSerialOps(ob);
  detail::PinKernelIsa(detail::KernelIsa::kAvx2);
  detail::InstallFastSerialOps(oa);
  detail::PinKernelIsa(detail::KernelIsa::kBest);
  const N_Vector_Ops B = ob->ops, A = oa->ops;
  auto same = [&](const char* what) {
    std::size_t k = 0;
    EXPECT_TRUE(SameBits(NV_DATA_S(za), NV_DATA_S(zb), n, &k)) << what << ": element " << k;
  };
  auto same_value = [](const char* what, double a, double b) {
    EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0) << what << ": " << a << " vs " << b;
  };
  B->nvlinearsum(0.7, x, -1.3, y, zb), A->nvlinearsum(0.7, x, -1.3, y, za), same("LinearSum");
  B->nvconst(2.5, zb), A->nvconst(2.5, za), same("Const");
  B->nvprod(x, y, zb), A->nvprod(x, y, za), same("Prod");
  B->nvdiv(y, w, zb), A->nvdiv(y, w, za), same("Div");
  B->nvscale(-3.1, x, zb), A->nvscale(-3.1, x, za), same("Scale");
  B->nvabs(x, zb), A->nvabs(x, za), same("Abs");
  B->nvinv(w, zb), A->nvinv(w, za), same("Inv");
  B->nvaddconst(x, 0.125, zb), A->nvaddconst(x, 0.125, za), same("AddConst");
  B->nvcompare(0.01, x, zb), A->nvcompare(0.01, x, za), same("Compare");
  N_VConst(-9.0, zb), N_VConst(-9.0, za);
  EXPECT_EQ(B->nvinvtest(x, zb), A->nvinvtest(x, za));
  same("InvTest");
  same_value("DotProd", B->nvdotprod(x, y), A->nvdotprod(x, y));
  same_value("MaxNorm", B->nvmaxnorm(x), A->nvmaxnorm(x));
  same_value("WrmsNorm", B->nvwrmsnorm(x, w), A->nvwrmsnorm(x, w));
  same_value("WSqrSumLocal", B->nvwsqrsumlocal(x, w), A->nvwsqrsumlocal(x, w));
  same_value("Min", B->nvmin(y), A->nvmin(y));
  double c[3] = {0.3, -1.7, 2.9};
  N_Vector X[3] = {x, y, x2};
  B->nvlinearcombination(3, c, X, zb), A->nvlinearcombination(3, c, X, za), same("LinearCombination");
  B->nvlinearcombination(1, c, X, zb), A->nvlinearcombination(1, c, X, za), same("LinearCombination (1)");
  N_Vector Zb[2] = {zb, ob}, Za[2] = {za, oa}, Y[2] = {y, x2};
  B->nvscaleaddmulti(2, c, x, Y, Zb), A->nvscaleaddmulti(2, c, x, Y, Za), same("ScaleAddMulti");
  {
    std::size_t k = 0;
    EXPECT_TRUE(SameBits(NV_DATA_S(oa), NV_DATA_S(ob), n, &k)) << "ScaleAddMulti (2nd): element " << k;
  }
  double db[2], da[2];
  B->nvdotprodmulti(2, x, Y, db), A->nvdotprodmulti(2, x, Y, da);
  same_value("DotProdMulti 0", db[0], da[0]), same_value("DotProdMulti 1", db[1], da[1]);
  N_Vector W[2] = {w, w}, Xs[2] = {x, y};
  B->nvwrmsnormvectorarray(2, Xs, W, db), A->nvwrmsnormvectorarray(2, Xs, W, da);
  same_value("WrmsNormVectorArray 0", db[0], da[0]), same_value("WrmsNormVectorArray 1", db[1], da[1]);
  N_Vector Z1b[1] = {zb}, Z1a[1] = {za}, X1[1] = {x}, Y1[1] = {y};
  B->nvlinearsumvectorarray(1, 0.7, X1, -1.3, Y1, Z1b), A->nvlinearsumvectorarray(1, 0.7, X1, -1.3, Y1, Z1a);
  same("LinearSumVectorArray");
  B->nvscalevectorarray(1, c, X1, Z1b), A->nvscalevectorarray(1, c, X1, Z1a), same("ScaleVectorArray");
  B->nvconstvectorarray(1, 4.5, Z1b), A->nvconstvectorarray(1, 4.5, Z1a), same("ConstVectorArray");
  for (N_Vector v : {x, y, w, zb, za, ob, oa, x2}) N_VDestroy(v);
  SUNContext_Free(&ctx);
}

}  // namespace
}  // namespace netcatch
