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

}  // namespace frictionctl
