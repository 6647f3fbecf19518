// The N_Vector kernels of fast_nvector.cc, compiled twice (included there into struct Kernels of
// namespace baseline, and of namespace avx2 under `#pragma GCC target("avx2")`): the same source, so
// the two builds do the same IEEE operations in the same order (no FMA: AVX2 alone does not enable
// it). Not a header: no include guard, no includes; Len and Data come from the including file.
struct Kernels {

  static void LinearSum(double a, N_Vector x, double b, N_Vector y, N_Vector z) {
    const sunindextype n = Len(x);
    const double* xd = Data(x);
    const double* yd = Data(y);
    double* zd = Data(z);
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
  }
  static void Const(double c, N_Vector z) {
    double* zd = Data(z);
    std::fill(zd, zd + Len(z), c);
  }
  static void Prod(N_Vector x, N_Vector y, N_Vector z) {
    const sunindextype n = Len(x);
    const double *xd = Data(x), *yd = Data(y);
    double* zd = Data(z);
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] * yd[i];
  }
  static void Div(N_Vector x, N_Vector y, N_Vector z) {
    const sunindextype n = Len(x);
    const double *xd = Data(x), *yd = Data(y);
    double* zd = Data(z);
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] / yd[i];
  }
  static void Scale(double c, N_Vector x, N_Vector z) {
    const sunindextype n = Len(x);
    const double* xd = Data(x);
    double* zd = Data(z);
    for (sunindextype i = 0; i < n; ++i) zd[i] = c * xd[i];
  }
  static void Abs(N_Vector x, N_Vector z) {
    const sunindextype n = Len(x);
    const double* xd = Data(x);
    double* zd = Data(z);
    for (sunindextype i = 0; i < n; ++i) zd[i] = std::fabs(xd[i]);
  }
  static void Inv(N_Vector x, N_Vector z) {
    const sunindextype n = Len(x);
    const double* xd = Data(x);
    double* zd = Data(z);
    for (sunindextype i = 0; i < n; ++i) zd[i] = 1.0 / xd[i];
  }
  static void AddConst(N_Vector x, double b, N_Vector z) {
    const sunindextype n = Len(x);
    const double* xd = Data(x);
    double* zd = Data(z);
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] + b;
  }
  // Reductions keep 4 partial sums (a fixed, deterministic order): a single running sum is bound by
  // the latency of one addition per element.
  static double DotProd(N_Vector x, N_Vector y) {
    const sunindextype n = Len(x);
    const double *xd = Data(x), *yd = Data(y);
    double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
    sunindextype i = 0;
    for (; i + 4 <= n; i += 4) {
      s0 += xd[i] * yd[i];
      s1 += xd[i + 1] * yd[i + 1];
      s2 += xd[i + 2] * yd[i + 2];
      s3 += xd[i + 3] * yd[i + 3];
    }
    for (; i < n; ++i) s0 += xd[i] * yd[i];
    return (s0 + s1) + (s2 + s3);
  }
  static double MaxNorm(N_Vector x) {
    const sunindextype n = Len(x);
    const double* xd = Data(x);
    double m = 0;
    for (sunindextype i = 0; i < n; ++i) m = std::max(m, std::fabs(xd[i]));
    return m;
  }
  static double WSqrSum(N_Vector x, N_Vector w) {
    const sunindextype n = Len(x);
    const double *xd = Data(x), *wd = Data(w);
    double s[4] = {0, 0, 0, 0};
    sunindextype i = 0;
    for (; i + 4 <= n; i += 4)
      for (int k = 0; k < 4; ++k) {
        const double p = xd[i + k] * wd[i + k];
        s[k] += p * p;
      }
    for (; i < n; ++i) s[0] += (xd[i] * wd[i]) * (xd[i] * wd[i]);
    return (s[0] + s[1]) + (s[2] + s[3]);
  }
  static double WrmsNorm(N_Vector x, N_Vector w) { return std::sqrt(WSqrSum(x, w) / Len(x)); }
  static double Min(N_Vector x) {
    const sunindextype n = Len(x);
    const double* xd = Data(x);
    double m = xd[0];
    for (sunindextype i = 1; i < n; ++i) m = std::min(m, xd[i]);
    return m;
  }
  static void Compare(double c, N_Vector x, N_Vector z) {
    const sunindextype n = Len(x);
    const double* xd = Data(x);
    double* zd = Data(z);
    for (sunindextype i = 0; i < n; ++i) zd[i] = std::fabs(xd[i]) >= c ? 1.0 : 0.0;
  }
  static booleantype InvTest(N_Vector x, N_Vector z) {
    const sunindextype n = Len(x);
    const double* xd = Data(x);
    double* zd = Data(z);
    booleantype ok = SUNTRUE;
    for (sunindextype i = 0; i < n; ++i) {
      if (xd[i] == 0.0) ok = SUNFALSE;
      else zd[i] = 1.0 / xd[i];
    }
    return ok;
  }
  // Fused: z = sum_i c_i X_i.
  static int LinearCombination(int nv, double* c, N_Vector* X, N_Vector z) {
    const sunindextype n = Len(z);
    double* zd = Data(z);
    if (nv == 1) {
      Scale(c[0], X[0], z);
      return 0;
    }
    // z may alias X[0] (CVODE does z = X[0] + sum ...): handle the first term in place.
    const double* x0 = Data(X[0]);
    const double* x1 = Data(X[1]);
    for (sunindextype j = 0; j < n; ++j) zd[j] = c[0] * x0[j] + c[1] * x1[j];
    for (int i = 2; i < nv; ++i) {
      const double* xi = Data(X[i]);
      const double ci = c[i];
      for (sunindextype j = 0; j < n; ++j) zd[j] += ci * xi[j];
    }
    return 0;
  }
  // Fused: Z_i = c_i x + Y_i.
  static int ScaleAddMulti(int nv, double* c, N_Vector x, N_Vector* Y, N_Vector* Z) {
    const sunindextype n = Len(x);
    const double* xd = Data(x);
    for (int i = 0; i < nv; ++i) {
      const double* yd = Data(Y[i]);
      double* zd = Data(Z[i]);
      const double ci = c[i];
      for (sunindextype j = 0; j < n; ++j) zd[j] = ci * xd[j] + yd[j];
    }
    return 0;
  }
  static int DotProdMulti(int nv, N_Vector x, N_Vector* Y, double* d) {
    for (int i = 0; i < nv; ++i) d[i] = DotProd(x, Y[i]);
    return 0;
  }
  static int LinearSumVectorArray(int nv, double a, N_Vector* X, double b, N_Vector* Y, N_Vector* Z) {
    for (int i = 0; i < nv; ++i) LinearSum(a, X[i], b, Y[i], Z[i]);
    return 0;
  }
  static int ScaleVectorArray(int nv, double* c, N_Vector* X, N_Vector* Z) {
    for (int i = 0; i < nv; ++i) Scale(c[i], X[i], Z[i]);
    return 0;
  }
  static int ConstVectorArray(int nv, double c, N_Vector* Z) {
    for (int i = 0; i < nv; ++i) Const(c, Z[i]);
    return 0;
  }
  static int WrmsNormVectorArray(int nv, N_Vector* X, N_Vector* W, double* nrm) {
    for (int i = 0; i < nv; ++i) nrm[i] = WrmsNorm(X[i], W[i]);
    return 0;
  }
};
