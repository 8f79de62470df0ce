// The Eigen-backed SUNDIALS kernels (src/cvode_kernels.cpp) against SUNDIALS' own serial vector,
// dense matrix and dense LU, operation by operation, and a stiff CVODE run with each.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <doctest/doctest.h>

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_version.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "cvode_kernels.hpp"
#include "frictionctl/integrate/cvode.hpp"

namespace fc = frictionctl;
namespace ck = frictionctl::cvode_kernels;

namespace {

struct Ctx {
  SUNContext ctx = nullptr;
  Ctx() {
#if SUNDIALS_VERSION_MAJOR >= 7
    SUNContext_Create(SUN_COMM_NULL, &ctx);
#else
    SUNContext_Create(nullptr, &ctx);
#endif
  }
  ~Ctx() { SUNContext_Free(&ctx); }
};

// Two vectors with the same data: `ref` keeps SUNDIALS' operations, `ours` gets the Eigen ones.
struct Pair {
  N_Vector ref, ours;
  Pair(int n, SUNContext ctx, std::mt19937& rng, double lo = -2.0, double hi = 2.0) {
    ref = N_VNew_Serial(n, ctx);
    ours = N_VNew_Serial(n, ctx);
    ck::install_vector_ops(ours);
    std::uniform_real_distribution<double> u(lo, hi);
    for (int i = 0; i < n; ++i) NV_Ith_S(ref, i) = NV_Ith_S(ours, i) = u(rng);
  }
  ~Pair() {
    N_VDestroy(ref);
    N_VDestroy(ours);
  }
  Pair(const Pair&) = delete;
  Pair& operator=(const Pair&) = delete;
};

// Largest componentwise difference relative to the larger magnitude (1 where one is 0 and the other not).
double rel_diff(N_Vector a, N_Vector b) {
  double m = 0.0;
  for (sunindextype i = 0; i < NV_LENGTH_S(a); ++i) {
    const double x = NV_Ith_S(a, i), y = NV_Ith_S(b, i);
    const double s = std::max(std::abs(x), std::abs(y));
    if (s > 0) m = std::max(m, std::abs(x - y) / s);
  }
  return m;
}
double rel(double x, double y) {
  const double s = std::max(std::abs(x), std::abs(y));
  return s > 0 ? std::abs(x - y) / s : 0.0;
}

constexpr double tight = 1e-14;  // only summation order may differ
constexpr int kOk = 0;            // SUNMAT_SUCCESS / SUNLS_SUCCESS (SUN_SUCCESS from SUNDIALS 7)

}  // namespace

TEST_CASE("cvode kernels: every installed vector operation agrees with SUNDIALS' serial vector") {
  Ctx c;
  std::mt19937 rng(7);
  // Sizes with fixed-size kernels (1, 4, 10, 16) and the dynamic fallback (17, 40).
  for (int n : {1, 2, 4, 10, 16, 17, 40}) {
    CAPTURE(n);
    Pair x(n, c.ctx, rng), y(n, c.ctx, rng), w(n, c.ctx, rng, 0.1, 3.0), z(n, c.ctx, rng);
    // The clone of a vector with our ops must carry them (CVODE's work vectors are clones).
    N_Vector cl = N_VClone(x.ours);
    CHECK((cl->ops->nvlinearsum == x.ours->ops->nvlinearsum));
    CHECK((cl->ops->nvlinearsum != x.ref->ops->nvlinearsum));
    N_VDestroy(cl);

    // N_VLinearSum_Serial has a dozen special cases (a or b = +-1, a = +-b, z aliasing x or y).
    for (double a : {1.0, -1.0, 0.5, 2.5}) {
      for (double b : {1.0, -1.0, 0.5, -2.5}) {
        CAPTURE(a);
        CAPTURE(b);
        N_VLinearSum(a, x.ref, b, y.ref, z.ref);
        N_VLinearSum(a, x.ours, b, y.ours, z.ours);
        CHECK(rel_diff(z.ref, z.ours) <= tight);
        N_VScale(1.0, y.ref, z.ref);
        N_VScale(1.0, y.ours, z.ours);
        N_VLinearSum(a, x.ref, b, z.ref, z.ref);  // z = a x + b z
        N_VLinearSum(a, x.ours, b, z.ours, z.ours);
        CHECK(rel_diff(z.ref, z.ours) <= tight);
      }
    }
    N_VConst(0.25, z.ref);
    N_VConst(0.25, z.ours);
    CHECK(rel_diff(z.ref, z.ours) == 0.0);
    N_VProd(x.ref, y.ref, z.ref);
    N_VProd(x.ours, y.ours, z.ours);
    CHECK(rel_diff(z.ref, z.ours) == 0.0);
    N_VDiv(x.ref, w.ref, z.ref);
    N_VDiv(x.ours, w.ours, z.ours);
    CHECK(rel_diff(z.ref, z.ours) == 0.0);
    N_VScale(-3.0, x.ref, z.ref);
    N_VScale(-3.0, x.ours, z.ours);
    CHECK(rel_diff(z.ref, z.ours) == 0.0);
    N_VAbs(x.ref, z.ref);
    N_VAbs(x.ours, z.ours);
    CHECK(rel_diff(z.ref, z.ours) == 0.0);
    N_VInv(w.ref, z.ref);
    N_VInv(w.ours, z.ours);
    CHECK(rel_diff(z.ref, z.ours) == 0.0);
    N_VAddConst(x.ref, 1.5, z.ref);
    N_VAddConst(x.ours, 1.5, z.ours);
    CHECK(rel_diff(z.ref, z.ours) == 0.0);

    // Relative to sum |x_i y_i|: the dot product itself may nearly cancel.
    double abs_sum = 0.0;
    for (int i = 0; i < n; ++i) abs_sum += std::abs(NV_Ith_S(x.ref, i) * NV_Ith_S(y.ref, i));
    CHECK(std::abs(N_VDotProd(x.ref, y.ref) - N_VDotProd(x.ours, y.ours)) <= tight * abs_sum);
    CHECK(N_VMaxNorm(x.ref) == N_VMaxNorm(x.ours));
    CHECK(N_VMin(x.ref) == N_VMin(x.ours));
    CHECK(rel(N_VWrmsNorm(x.ref, w.ref), N_VWrmsNorm(x.ours, w.ours)) <= tight);
    CHECK(rel(N_VWSqrSumLocal(x.ref, w.ref), N_VWSqrSumLocal(x.ours, w.ours)) <= tight);

    // Fused and array operations (SUNDIALS' generic fallbacks for the reference vectors).
    Pair a(n, c.ctx, rng), b(n, c.ctx, rng), z2(n, c.ctx, rng);
    double cs[3] = {0.7, -1.3, 2.0};
    N_Vector Xr[3] = {x.ref, y.ref, a.ref}, Xo[3] = {x.ours, y.ours, a.ours};
    N_VLinearCombination(3, cs, Xr, z.ref);
    N_VLinearCombination(3, cs, Xo, z.ours);
    CHECK(rel_diff(z.ref, z.ours) <= 1e-13);
    // z = X[0] is the one alias SUNDIALS allows.
    N_Vector Zr0[3] = {z.ref, y.ref, a.ref}, Zo0[3] = {z.ours, y.ours, a.ours};
    N_VLinearCombination(3, cs, Zr0, z.ref);
    N_VLinearCombination(3, cs, Zo0, z.ours);
    CHECK(rel_diff(z.ref, z.ours) <= 1e-13);
    double one[3] = {1.0, 0.5, -0.25};
    N_VLinearCombination(3, one, Zr0, z.ref);
    N_VLinearCombination(3, one, Zo0, z.ours);
    CHECK(rel_diff(z.ref, z.ours) <= 1e-13);

    N_Vector Yr[2] = {y.ref, a.ref}, Yo[2] = {y.ours, a.ours};
    N_Vector Zr[2] = {z.ref, z2.ref}, Zo[2] = {z.ours, z2.ours};
    N_VScaleAddMulti(2, cs, x.ref, Yr, Zr);
    N_VScaleAddMulti(2, cs, x.ours, Yo, Zo);
    CHECK(rel_diff(z.ref, z.ours) <= tight);
    CHECK(rel_diff(z2.ref, z2.ours) <= tight);
    N_Vector Br[2] = {b.ref, x.ref}, Bo[2] = {b.ours, x.ours};
    N_VLinearSumVectorArray(2, 0.3, Yr, -1.7, Br, Zr);
    N_VLinearSumVectorArray(2, 0.3, Yo, -1.7, Bo, Zo);
    CHECK(rel_diff(z.ref, z.ours) <= tight);
    CHECK(rel_diff(z2.ref, z2.ours) <= tight);
    N_VScaleVectorArray(2, cs, Yr, Zr);
    N_VScaleVectorArray(2, cs, Yo, Zo);
    CHECK(rel_diff(z.ref, z.ours) == 0.0);
    CHECK(rel_diff(z2.ref, z2.ours) == 0.0);
    N_VConstVectorArray(2, -4.0, Zr);
    N_VConstVectorArray(2, -4.0, Zo);
    CHECK(rel_diff(z.ref, z.ours) == 0.0);
    CHECK(rel_diff(z2.ref, z2.ours) == 0.0);
  }
}

TEST_CASE("cvode kernels: dense matrix operations and the Eigen LU agree with SUNDIALS' dense solver") {
  Ctx c;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n : {1, 3, 10, 16, 17, 30}) {
    CAPTURE(n);
    SUNMatrix Ar = SUNDenseMatrix(n, n, c.ctx), Ao = SUNDenseMatrix(n, n, c.ctx);
    ck::install_matrix_ops(Ao);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) SM_ELEMENT_D(Ar, i, j) = SM_ELEMENT_D(Ao, i, j) = u(rng);
    // CVODE's Newton matrix: M = I - gamma J, formed by copy and scale-add-identity on a clone.
    SUNMatrix Cr = SUNMatClone(Ar), Co = SUNMatClone(Ao);
    CHECK((Co->ops->scaleaddi == Ao->ops->scaleaddi));
    REQUIRE(SUNMatCopy(Ar, Cr) == kOk);
    REQUIRE(SUNMatCopy(Ao, Co) == kOk);
    REQUIRE(SUNMatScaleAddI(-0.05, Cr) == kOk);
    REQUIRE(SUNMatScaleAddI(-0.05, Co) == kOk);
    double mdiff = 0.0;
    for (int k = 0; k < n * n; ++k) mdiff = std::max(mdiff, std::abs(SM_DATA_D(Cr)[k] - SM_DATA_D(Co)[k]));
    CHECK(mdiff == 0.0);

    // Solve M x = b with both solvers; M is well conditioned (I - 0.05 J, |J| <= 1 entrywise).
    Pair b(n, c.ctx, rng), x(n, c.ctx, rng);
    SUNLinearSolver Lr = SUNLinSol_Dense(b.ref, Cr, c.ctx);
    SUNLinearSolver Lo = ck::make_dense_lu_solver(n, c.ctx);
    REQUIRE(Lo != nullptr);
    CHECK(SUNLinSolGetType(Lo) == SUNLINEARSOLVER_DIRECT);
    REQUIRE(SUNLinSolInitialize(Lr) == kOk);
    REQUIRE(SUNLinSolInitialize(Lo) == kOk);
    REQUIRE(SUNLinSolSetup(Lr, Cr) == kOk);  // factors Cr in place
    REQUIRE(SUNLinSolSetup(Lo, Co) == kOk);  // Co is left as it is
    REQUIRE(SUNLinSolSolve(Lr, Cr, x.ref, b.ref, 0.0) == kOk);
    REQUIRE(SUNLinSolSolve(Lo, Co, x.ours, b.ours, 0.0) == kOk);
    CHECK(rel_diff(x.ref, x.ours) <= 1e-12);
    // Residual of our solution against the unfactored matrix.
    double res = 0.0;
    for (int i = 0; i < n; ++i) {
      double s = -NV_Ith_S(b.ours, i);
      for (int j = 0; j < n; ++j) s += SM_ELEMENT_D(Co, i, j) * NV_Ith_S(x.ours, j);
      res = std::max(res, std::abs(s));
    }
    CHECK(res < 1e-13);
    // In place (x = b): the same answer.
    REQUIRE(SUNLinSolSolve(Lo, Co, b.ours, b.ours, 0.0) == kOk);
    CHECK(rel_diff(b.ours, x.ours) == 0.0);
    long lrw = 0, liw = 0;
    CHECK(SUNLinSolSpace(Lo, &lrw, &liw) == kOk);
    CHECK(lrw == static_cast<long>(n) * n + 2 * n);  // LU factors, work vector, reciprocal pivots

    // A zero column is singular: a recoverable failure naming that column (1-based), as SUNDIALS does.
    if (n >= 3) {
      for (int i = 0; i < n; ++i) SM_ELEMENT_D(Co, i, 2) = 0.0;
      CHECK(SUNLinSolSetup(Lo, Co) == SUNLS_LUFACT_FAIL);
      CHECK(SUNLinSolLastFlag(Lo) == 3);
      // A NaN entry (a Jacobian gone bad) also fails recoverably instead of returning NaN solutions.
      for (int i = 0; i < n; ++i) SM_ELEMENT_D(Co, i, 2) = 1.0 + i;
      SM_ELEMENT_D(Co, 1, 1) = std::nan("");
      CHECK(SUNLinSolSetup(Lo, Co) == SUNLS_LUFACT_FAIL);
    }
    SUNLinSolFree(Lr);
    SUNLinSolFree(Lo);
    SUNMatDestroy(Cr);
    SUNMatDestroy(Co);
    SUNMatDestroy(Ar);
    SUNMatDestroy(Ao);
  }
}

namespace {
// Robertson's chemical kinetics: the classic stiff test (rate constants 0.04, 1e4, 3e7).
struct Robertson {
  using State = Eigen::Vector3d;
  void operator()(double, const State& y, State& dy) const {
    dy(0) = -0.04 * y(0) + 1e4 * y(1) * y(2);
    dy(2) = 3e7 * y(1) * y(1);
    dy(1) = -dy(0) - dy(2);
  }
  void jacobian(double, const State& y, Eigen::Matrix3d& J) const {
    J << -0.04, 1e4 * y(2), 1e4 * y(1),  //
        0.04, -1e4 * y(2) - 6e7 * y(1), -1e4 * y(1),  //
        0.0, 6e7 * y(1), 0.0;
  }
};
}  // namespace

TEST_CASE("cvode kernels: a subnormal pivot fails the factorisation instead of giving NaN") {
  Ctx c;
  SUNMatrix A = SUNDenseMatrix(2, 2, c.ctx);
  SM_ELEMENT_D(A, 0, 0) = 1.0;
  SM_ELEMENT_D(A, 1, 0) = 0.0;
  SM_ELEMENT_D(A, 0, 1) = 0.0;
  SM_ELEMENT_D(A, 1, 1) = 1e-310;  // 1 / 1e-310 overflows to inf
  SUNLinearSolver L = ck::make_dense_lu_solver(2, c.ctx);
  CHECK(SUNLinSolSetup(L, A) == SUNLS_LUFACT_FAIL);
  CHECK(SUNLinSolLastFlag(L) == 2);
  SUNLinSolFree(L);
  SUNMatDestroy(A);
}

TEST_CASE("cvode kernels: Robertson's stiff problem is solved alike with Eigen and SUNDIALS kernels") {
  fc::CvodeOptions o;
  o.rtol = 1e-8;
  o.atol_vec = {1e-12, 1e-16, 1e-10};
  o.max_steps = 50000;
  const Eigen::Vector3d y0(1.0, 0.0, 0.0);
  fc::CvodeOptions os = o;
  os.kernels = fc::CvodeKernels::sundials;
  fc::CvodeOde<Robertson> e(Robertson{}, 0.0, y0, o), s(Robertson{}, 0.0, y0, os);
  // Reference values at t = 40 and 4e5 from Hairer & Wanner's tables (y1, y3; y2 = 1 - y1 - y3).
  e.advance(40.0);
  s.advance(40.0);
  CHECK(e.state()(0) == doctest::Approx(0.7158270687).epsilon(1e-6));
  CHECK(s.state()(0) == doctest::Approx(0.7158270687).epsilon(1e-6));
  CHECK(e.state()(2) == doctest::Approx(0.2841637457).epsilon(1e-6));
  e.advance(4e5);
  s.advance(4e5);
  CHECK(e.state()(0) == doctest::Approx(s.state()(0)).epsilon(1e-6));
  CHECK(e.state()(0) == doctest::Approx(0.0049394).epsilon(1e-3));
  CHECK(std::abs(e.state().sum() - 1.0) < 1e-8);  // mass is conserved
  // The option really switches the code: the two runs round differently.
  CHECK((e.state().array() != s.state().array()).any());
  const fc::CvodeStats se = e.stats(), ss = s.stats();
  // The same method on the same problem: step counts agree to within rounding-driven variation.
  CHECK(std::abs(se.steps - ss.steps) <= ss.steps / 10 + 5);
  CHECK(se.jac_evals > 0);
}
