// SPDX-License-Identifier: GPL-2.0-or-later
#include "numerics/least_squares.h"

#include <Eigen/Dense>
#include <cmath>

#include "geometry/error.h"

namespace asv {
namespace {
void evaluate(const ResidualFunction& f, const Eigen::VectorXd& x, bool has_jacobian, double h, Eigen::VectorXd& r,
              Eigen::MatrixXd& J) {
  if (has_jacobian) {
    f(x, r, &J);
    return;
  }
  f(x, r, nullptr);
  J.resize(r.size(), x.size());
  Eigen::VectorXd xp = x, rp, rm;
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    const double step = h * std::max(1.0, std::abs(x[j]));
    xp[j] = x[j] + step;
    f(xp, rp, nullptr);
    xp[j] = x[j] - step;
    f(xp, rm, nullptr);
    xp[j] = x[j];
    J.col(j) = (rp - rm) / (2.0 * step);
  }
}
}  // namespace

LmResult levenbergMarquardt(const ResidualFunction& residuals, const Eigen::VectorXd& x0, bool has_jacobian,
                            const LmOptions& options) {
  LmResult out;
  out.x = x0;
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  evaluate(residuals, out.x, has_jacobian, options.finite_difference_step, r, J);
  if (!r.allFinite() || !J.allFinite()) throw DegenerateError("least squares: residuals are not finite at the start point");
  double cost = 0.5 * r.squaredNorm();
  out.initial_cost = cost;
  double lambda = 1e-3;
  for (int it = 0; it < options.max_iterations; ++it) {
    out.iterations = it + 1;
    const Eigen::MatrixXd JtJ = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * r;
    bool improved = false;
    for (int attempt = 0; attempt < 20 && !improved; ++attempt) {
      Eigen::MatrixXd A = JtJ;
      A.diagonal() += lambda * JtJ.diagonal().cwiseMax(1e-12);
      const Eigen::VectorXd dx = A.ldlt().solve(-g);
      if (!dx.allFinite()) {
        lambda *= 10;
        continue;
      }
      const Eigen::VectorXd x_new = out.x + dx;
      Eigen::VectorXd r_new;
      residuals(x_new, r_new, nullptr);
      const double cost_new = r_new.allFinite() ? 0.5 * r_new.squaredNorm() : INFINITY;
      if (cost_new < cost) {
        const double decrease = (cost - cost_new) / std::max(cost, 1e-300);
        const bool small_step = dx.norm() <= options.step_tolerance * (out.x.norm() + options.step_tolerance);
        out.x = x_new;
        cost = cost_new;
        lambda = std::max(lambda / 10, 1e-12);
        improved = true;
        if (decrease < options.relative_tolerance || small_step) {
          out.converged = true;
          out.final_cost = cost;
          return out;
        }
        evaluate(residuals, out.x, has_jacobian, options.finite_difference_step, r, J);
      } else {
        lambda *= 10;
      }
    }
    if (!improved) {  // no decrease in any direction we tried: at a minimum to working precision
      out.converged = true;
      break;
    }
  }
  out.final_cost = cost;
  return out;
}

}  // namespace asv
