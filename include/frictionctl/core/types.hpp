// Scalar and fixed-size vector aliases shared by every layer.
#pragma once

#include <Eigen/Core>

namespace frictionctl {

/// Column vector of compile-time size N (N may be 0 for models without internal state).
template <typename Scalar, int N>
using Vec = Eigen::Matrix<Scalar, N, 1>;

/// Square matrix of compile-time size N.
template <typename Scalar, int N>
using Mat = Eigen::Matrix<Scalar, N, N>;

/// Column vector of run-time size up to Max, stored inline (never on the heap): the per-element
/// parameters of the multi-element friction models (Maxwell-slip, GMS).
template <typename Scalar, int Max>
using BoundedVec = Eigen::Matrix<Scalar, Eigen::Dynamic, 1, 0, Max, 1>;

}  // namespace frictionctl
