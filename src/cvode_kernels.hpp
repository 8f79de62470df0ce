// Eigen-backed kernels for the SUNDIALS objects the CVODE wrapper owns (internal to frictionctl::sim).
//
// Why: the Debian build of libsundials is compiled without optimisation, and on the small systems
// frictionctl integrates (4 to 16 states) its serial vector operations and dense LU took three
// quarters of CVODE's run time (docs/benchmarks.md, "Integrator overhead"). SUNDIALS is designed to
// take user-supplied vector and solver implementations; these are written with Eigen
// expressions and Eigen's PartialPivLU, with the size fixed at compile time for 1..16 states.
//
// - install_vector_ops(v): replaces the arithmetic, reduction and fused operations in the ops table
//   of a serial N_Vector. The content (length, data) stays SUNDIALS' serial layout, so clone,
//   destroy and N_VGetArrayPointer keep SUNDIALS' code, and clones inherit the new ops.
// - install_matrix_ops(A): the same for a SUNDIALS dense matrix (zero, copy, A = cA + I, clone).
// - make_dense_lu_solver(n, ctx): a direct SUNLinearSolver: Eigen::PartialPivLU factorisation in
//   setup, forward/back substitution in solve. Storage is allocated once here; for up to
//   max_fixed_size states setup and solve do not allocate (beyond that, Eigen's blocked LU may
//   take scratch memory for very large n; a failure there is returned as a memory error, never
//   thrown). A zero, subnormal or non-finite pivot makes setup return SUNLS_LUFACT_FAIL
//   (recoverable: CVODE retries with a smaller step), as SUNDIALS' own dense solver does for zero.
#pragma once

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sunmatrix/sunmatrix_dense.h>

namespace frictionctl::cvode_kernels {

/// Largest system size with kernels specialised at compile time; larger ones use dynamic sizes.
inline constexpr int max_fixed_size = 16;

void install_vector_ops(N_Vector v) noexcept;
void install_matrix_ops(SUNMatrix A) noexcept;
/// nullptr if out of memory.
SUNLinearSolver make_dense_lu_solver(int n, SUNContext ctx);

}  // namespace frictionctl::cvode_kernels
