// SPDX-License-Identifier: GPL-2.0-or-later
// A small Levenberg-Marquardt solver for the calibration refinements (dense, a few dozen
// parameters). The problem supplies residuals and, optionally, their Jacobian; otherwise central
// differences are used.
#pragma once

#include <Eigen/Core>
#include <functional>

namespace asv {

struct LmOptions {
  int max_iterations = 100;
  double relative_tolerance = 1e-14;  ///< stop when the cost decreases by less than this (relative)
  double step_tolerance = 1e-15;      ///< stop when |dx| <= tol * (|x| + tol)
  double finite_difference_step = 1e-7;
};

struct LmResult {
  Eigen::VectorXd x;
  double initial_cost = 0.0;  ///< 0.5 |r(x0)|^2
  double final_cost = 0.0;    ///< 0.5 |r(x)|^2
  int iterations = 0;
  bool converged = false;
};

/// residuals(x, r, J): fills r (size m) and, when J != nullptr, the m x n Jacobian.
/// `has_jacobian = false` makes the solver ignore J and differentiate numerically.
using ResidualFunction = std::function<void(const Eigen::VectorXd& x, Eigen::VectorXd& r, Eigen::MatrixXd* J)>;

/// Minimises 0.5 |r(x)|^2 from x0. Throws asv::DegenerateError if the residuals are not finite at x0.
LmResult levenbergMarquardt(const ResidualFunction& residuals, const Eigen::VectorXd& x0, bool has_jacobian,
                            const LmOptions& options = {});

}  // namespace asv
