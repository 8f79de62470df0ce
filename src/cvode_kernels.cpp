// Eigen-backed N_Vector, dense-matrix and dense-LU operations for CVODE; see cvode_kernels.hpp.
#include "cvode_kernels.hpp"

#include <cmath>
#include <new>
#include <type_traits>
#include <utility>

#include <Eigen/Core>
#include <Eigen/LU>

#include <sundials/sundials_version.h>

namespace frictionctl::cvode_kernels {

namespace {

using R = sunrealtype;

// SUNDIALS 7 replaced the module-specific success and bad-argument codes by SUNErrCode values.
#if SUNDIALS_VERSION_MAJOR >= 7
constexpr int kOk = SUN_SUCCESS;
constexpr int kMatBadArg = SUN_ERR_ARG_INCOMPATIBLE;
constexpr int kLsBadArg = SUN_ERR_ARG_INCOMPATIBLE;
constexpr int kLsMemFail = SUN_ERR_MEM_FAIL;
#else
constexpr int kOk = 0;  // SUNMAT_SUCCESS, SUNLS_SUCCESS
constexpr int kMatBadArg = SUNMAT_ILL_INPUT;
constexpr int kLsBadArg = SUNLS_ILL_INPUT;
constexpr int kLsMemFail = SUNLS_MEM_FAIL;
#endif
static_assert(SUNLS_LUFACT_FAIL > 0, "a singular matrix must be a recoverable failure");

// Fixed-size views for N > 0 (loops unroll and vectorise), dynamic ones for N = 0.
template <int N>
using Vec = Eigen::Matrix<R, N == 0 ? Eigen::Dynamic : N, 1>;
template <int N>
using Mat = Eigen::Matrix<R, N == 0 ? Eigen::Dynamic : N, N == 0 ? Eigen::Dynamic : N>;

template <int N>
Eigen::Map<Vec<N>> vec(N_Vector v) noexcept {
  if constexpr (N > 0)
    return Eigen::Map<Vec<N>>(NV_DATA_S(v));
  else
    return Eigen::Map<Vec<N>>(NV_DATA_S(v), NV_LENGTH_S(v));
}

template <int N>
Eigen::Map<Mat<N>> mat(SUNMatrix A) noexcept {
  if constexpr (N > 0)
    return Eigen::Map<Mat<N>>(SM_DATA_D(A));
  else
    return Eigen::Map<Mat<N>>(SM_DATA_D(A), SM_ROWS_D(A), SM_COLUMNS_D(A));
}

// ---- N_Vector ----
// Every operation is coefficient-wise or a reduction, so an output that is also an input is safe.

template <int N>
struct VectorOps {
  static void linear_sum(R a, N_Vector x, R b, N_Vector y, N_Vector z) noexcept { vec<N>(z) = a * vec<N>(x) + b * vec<N>(y); }
  static void constant(R c, N_Vector z) noexcept { vec<N>(z).setConstant(c); }
  static void prod(N_Vector x, N_Vector y, N_Vector z) noexcept { vec<N>(z) = vec<N>(x).cwiseProduct(vec<N>(y)); }
  static void div(N_Vector x, N_Vector y, N_Vector z) noexcept { vec<N>(z) = vec<N>(x).cwiseQuotient(vec<N>(y)); }
  static void scale(R c, N_Vector x, N_Vector z) noexcept { vec<N>(z) = c * vec<N>(x); }
  static void abs(N_Vector x, N_Vector z) noexcept { vec<N>(z) = vec<N>(x).cwiseAbs(); }
  static void inv(N_Vector x, N_Vector z) noexcept { vec<N>(z) = vec<N>(x).cwiseInverse(); }
  static void add_const(N_Vector x, R b, N_Vector z) noexcept { vec<N>(z) = vec<N>(x).array() + b; }
  static R dot(N_Vector x, N_Vector y) noexcept { return vec<N>(x).dot(vec<N>(y)); }
  static R max_norm(N_Vector x) noexcept { return vec<N>(x).cwiseAbs().maxCoeff(); }
  static R wsqr_sum(N_Vector x, N_Vector w) noexcept { return vec<N>(x).cwiseProduct(vec<N>(w)).squaredNorm(); }
  static R wrms_norm(N_Vector x, N_Vector w) noexcept {
    return std::sqrt(wsqr_sum(x, w) / static_cast<R>(NV_LENGTH_S(x)));
  }
  static R min(N_Vector x) noexcept { return vec<N>(x).minCoeff(); }

  // z = sum_k c[k] X[k]; z may be X[0] (SUNDIALS allows that one alias).
  static int linear_combination(int nv, R* c, N_Vector* X, N_Vector z) noexcept {
    auto zv = vec<N>(z);
    if (X[0] == z) {
      if (c[0] != R(1)) zv *= c[0];
    } else {
      zv = c[0] * vec<N>(X[0]);
    }
    for (int k = 1; k < nv; ++k) zv += c[k] * vec<N>(X[k]);
    return 0;
  }
  // Z[k] = a[k] x + Y[k]
  static int scale_add_multi(int nv, R* a, N_Vector x, N_Vector* Y, N_Vector* Z) noexcept {
    const auto xv = vec<N>(x);
    for (int k = 0; k < nv; ++k) vec<N>(Z[k]) = a[k] * xv + vec<N>(Y[k]);
    return 0;
  }
  // Z[k] = a X[k] + b Y[k]
  static int linear_sum_array(int nv, R a, N_Vector* X, R b, N_Vector* Y, N_Vector* Z) noexcept {
    for (int k = 0; k < nv; ++k) vec<N>(Z[k]) = a * vec<N>(X[k]) + b * vec<N>(Y[k]);
    return 0;
  }
  // Z[k] = c[k] X[k]
  static int scale_array(int nv, R* c, N_Vector* X, N_Vector* Z) noexcept {
    for (int k = 0; k < nv; ++k) vec<N>(Z[k]) = c[k] * vec<N>(X[k]);
    return 0;
  }
  static int const_array(int nv, R c, N_Vector* Z) noexcept {
    for (int k = 0; k < nv; ++k) vec<N>(Z[k]).setConstant(c);
    return 0;
  }

  static void install(N_Vector v) noexcept {
    N_Vector_Ops o = v->ops;
    o->nvlinearsum = linear_sum;
    o->nvconst = constant;
    o->nvprod = prod;
    o->nvdiv = div;
    o->nvscale = scale;
    o->nvabs = abs;
    o->nvinv = inv;
    o->nvaddconst = add_const;
    o->nvdotprod = dot;
    o->nvdotprodlocal = dot;
    o->nvmaxnorm = max_norm;
    o->nvmaxnormlocal = max_norm;
    o->nvwrmsnorm = wrms_norm;
    o->nvwsqrsumlocal = wsqr_sum;
    o->nvmin = min;
    o->nvminlocal = min;
    o->nvlinearcombination = linear_combination;
    o->nvscaleaddmulti = scale_add_multi;
    o->nvlinearsumvectorarray = linear_sum_array;
    o->nvscalevectorarray = scale_array;
    o->nvconstvectorarray = const_array;
  }
};

// ---- dense matrix (column-major, contiguous) ----

template <int N>
struct MatrixOps {
  static SUNMatrix clone(SUNMatrix A) noexcept {
    SUNMatrix B = SUNDenseMatrix(SM_ROWS_D(A), SM_COLUMNS_D(A), A->sunctx);
    if (B) install(B);
    return B;
  }
  static int zero(SUNMatrix A) noexcept {
    mat<N>(A).setZero();
    return kOk;
  }
  static int copy(SUNMatrix A, SUNMatrix B) noexcept {
    if (SUNMatGetID(B) != SUNMATRIX_DENSE || SM_ROWS_D(A) != SM_ROWS_D(B) || SM_COLUMNS_D(A) != SM_COLUMNS_D(B))
      return kMatBadArg;
    mat<N>(B) = mat<N>(A);
    return kOk;
  }
  // A = c A + I (CVODE forms the Newton matrix I - gamma J this way from the saved J).
  static int scale_add_identity(R c, SUNMatrix A) noexcept {
    auto a = mat<N>(A);
    a *= c;
    a.diagonal().array() += R(1);
    return kOk;
  }
  static void install(SUNMatrix A) noexcept {
    A->ops->clone = clone;
    A->ops->zero = zero;
    A->ops->copy = copy;
    A->ops->scaleaddi = scale_add_identity;
  }
};

// ---- dense LU linear solver ----

template <int N>
struct LuSolver {
  struct Content {
    explicit Content(int size) : lu(size), work(size), inv_diag(size), n(size) {}
    Eigen::PartialPivLU<Mat<N>> lu;
    Vec<N> work;      // P b, then the solution (in-place permutation would allocate a mask)
    Vec<N> inv_diag;  // 1 / U(k, k): one division per factorisation instead of n per solve
    sunindextype n;
    sunindextype last_flag = 0;
  };
  static Content& content(SUNLinearSolver S) noexcept { return *static_cast<Content*>(S->content); }

  static SUNLinearSolver_Type type(SUNLinearSolver) noexcept { return SUNLINEARSOLVER_DIRECT; }
  static SUNLinearSolver_ID id(SUNLinearSolver) noexcept { return SUNLINEARSOLVER_CUSTOM; }
  static int initialize(SUNLinearSolver S) noexcept {
    content(S).last_flag = kOk;
    return kOk;
  }
  // Nothing may unwind into CVODE's C frames: above the fixed sizes Eigen's blocked LU can take
  // heap scratch for very large n, so a failed allocation becomes SUNDIALS' memory-failure code.
  static int setup(SUNLinearSolver S, SUNMatrix A) noexcept {
    try {
      return factor(S, A);
    } catch (...) {
      content(S).last_flag = kLsMemFail;
      return kLsMemFail;
    }
  }
  static int factor(SUNLinearSolver S, SUNMatrix A) {
    Content& c = content(S);
    if (SUNMatGetID(A) != SUNMATRIX_DENSE || SM_ROWS_D(A) != c.n || SM_COLUMNS_D(A) != c.n) {
      c.last_flag = kLsBadArg;
      return kLsBadArg;
    }
    c.lu.compute(mat<N>(A));
    // Eigen factors a singular matrix without complaint; report the first zero pivot the way
    // SUNDIALS' dense solver does (1-based column, recoverable failure).
    const auto& lu = c.lu.matrixLU();
    for (Eigen::Index k = 0; k < c.n; ++k) {
      if (!(lu(k, k) != R(0) && std::isfinite(lu(k, k)))) {
        c.last_flag = k + 1;
        return SUNLS_LUFACT_FAIL;
      }
    }
    c.inv_diag = lu.diagonal().cwiseInverse();
    if (!c.inv_diag.allFinite()) {  // a subnormal pivot: its reciprocal overflows
      for (Eigen::Index k = 0; k < c.n; ++k)
        if (!std::isfinite(c.inv_diag(k))) c.last_flag = k + 1;
      return SUNLS_LUFACT_FAIL;
    }
    c.last_flag = kOk;
    return kOk;
  }
  static int solve(SUNLinearSolver S, SUNMatrix /*A*/, N_Vector x, N_Vector b, R /*tol*/) noexcept {
    Content& c = content(S);
    auto& w = c.work;
    w.noalias() = c.lu.permutationP() * vec<N>(b);  // b is read before x is written: x may be b
    // L y = P b, then U x = y, as column sweeps. Eigen's triangularView::solveInPlace is tuned for
    // large matrices (panels plus a matrix-vector kernel) and unrolls only up to 8 x 8; at the
    // sizes here these sweeps take about 0.65 of its time (10 x 10, with the reciprocal pivots).
    const auto& LU = c.lu.matrixLU();
    const Eigen::Index n = c.n;
    for (Eigen::Index k = 0; k + 1 < n; ++k) w.tail(n - k - 1) -= w(k) * LU.col(k).tail(n - k - 1);
    for (Eigen::Index k = n - 1; k >= 0; --k) {
      w(k) *= c.inv_diag(k);
      w.head(k) -= w(k) * LU.col(k).head(k);
    }
    vec<N>(x) = w;
    c.last_flag = kOk;
    return kOk;
  }
  static sunindextype last_flag(SUNLinearSolver S) noexcept { return content(S).last_flag; }
  static int space(SUNLinearSolver S, long* lrw, long* liw) noexcept {
    const long n = static_cast<long>(content(S).n);
    *lrw = n * n + 2 * n;  // LU factors, work vector, reciprocal pivots
    *liw = 2 * n;
    return kOk;
  }
  static int free(SUNLinearSolver S) noexcept {
    if (!S) return kOk;
    delete static_cast<Content*>(S->content);
    S->content = nullptr;
    SUNLinSolFreeEmpty(S);
    return kOk;
  }

  static SUNLinearSolver make(int n, SUNContext ctx) noexcept {
    Content* content = nullptr;
    try {
      content = new Content(n);
    } catch (...) {
      return nullptr;
    }
    SUNLinearSolver S = SUNLinSolNewEmpty(ctx);
    if (!S) {
      delete content;
      return nullptr;
    }
    S->content = content;
    S->ops->gettype = type;
    S->ops->getid = id;
    S->ops->initialize = initialize;
    S->ops->setup = setup;
    S->ops->solve = solve;
    S->ops->lastflag = last_flag;
    S->ops->space = space;
    S->ops->free = free;
    return S;
  }
};

// f(std::integral_constant<int, N>{}) with N = n for 1 <= n <= max_fixed_size, else N = 0 (dynamic).
template <typename F, int... Ns>
auto dispatch(int n, F&& f, std::integer_sequence<int, Ns...>) {
  decltype(f(std::integral_constant<int, 0>{})) out{};
  const bool hit = ((n == Ns + 1 ? (out = f(std::integral_constant<int, Ns + 1>{}), true) : false) || ...);
  if (!hit) out = f(std::integral_constant<int, 0>{});
  return out;
}
template <typename F>
auto dispatch(int n, F&& f) {
  return dispatch(n, std::forward<F>(f), std::make_integer_sequence<int, max_fixed_size>{});
}

}  // namespace

void install_vector_ops(N_Vector v) noexcept {
  dispatch(static_cast<int>(NV_LENGTH_S(v)), [v](auto N) {
    VectorOps<decltype(N)::value>::install(v);
    return true;
  });
}

void install_matrix_ops(SUNMatrix A) noexcept {
  // Only square matrices are ever handed in; a rectangular one keeps SUNDIALS' operations.
  if (SM_ROWS_D(A) != SM_COLUMNS_D(A)) return;
  dispatch(static_cast<int>(SM_COLUMNS_D(A)), [A](auto N) {
    MatrixOps<decltype(N)::value>::install(A);
    return true;
  });
}

SUNLinearSolver make_dense_lu_solver(int n, SUNContext ctx) {
  if (n < 1) return nullptr;
  return dispatch(n, [n, ctx](auto N) { return LuSolver<decltype(N)::value>::make(n, ctx); });
}

}  // namespace frictionctl::cvode_kernels
