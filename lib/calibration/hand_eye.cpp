// SPDX-License-Identifier: GPL-2.0-or-later
#include "calibration/hand_eye.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

#include "calibration/noise_model_choice.h"
#include "geometry/error.h"
#include "geometry/visp_bridge.h"
#include "geometry/units.h"

namespace asv {
namespace {

struct Motion {
  Pose G, H;  // G X = X H
};

/// a o b = L(a) b
Eigen::Matrix4d leftMatrix(const Quaternion& a) {
  Eigen::Matrix4d L;
  L << a.w, -a.x, -a.y, -a.z, a.x, a.w, -a.z, a.y, a.y, a.z, a.w, -a.x, a.z, -a.y, a.x, a.w;
  return L;
}
/// a o b = R(b) a
Eigen::Matrix4d rightMatrix(const Quaternion& b) {
  Eigen::Matrix4d R;
  R << b.w, -b.x, -b.y, -b.z, b.x, b.w, b.z, -b.y, b.y, -b.z, b.w, b.x, b.z, b.y, -b.x, b.w;
  return R;
}

/// The motion pairs (i, i + s) for the strides of pairStrides, made one at a time and never
/// stored: `visit(const Motion&)` sees each informative one (canonical quaternions). Counts the
/// used and the rejected ones.
class MotionPairs {
 public:
  MotionPairs(const std::vector<Pose>& A, const std::vector<Pose>& B, const HandEyeOptions& o)
      : A_(A), B_(B), A_inv_(A.size()), B_inv_(B.size()), strides_(pairStrides(A.size(), o)),
        // theta < min  <=>  |w| > cos(min/2);  theta > max  <=>  |w| < cos(max/2)
        w_small_(std::cos(0.5 * o.min_rotation_deg * kRadPerDeg)), w_large_(std::cos(0.5 * o.max_rotation_deg * kRadPerDeg)) {
    for (std::size_t i = 0; i < A.size(); ++i) {
      A_inv_[i] = A[i].inverse();
      B_inv_[i] = B[i].inverse();
    }
  }
  template <class Visit>
  void forEach(Visit&& visit) {
    used_ = rejected_ = 0;
    const std::size_t n = A_.size();
    for (std::size_t i = 0; i < n; ++i) {
      for (const std::size_t s : strides_) {
        const std::size_t j = i + s;
        if (j >= n) break;  // the strides ascend
        Motion m{A_inv_[j] * A_[i], B_[j] * B_inv_[i]};
        const double w = std::abs(m.G.q.w);
        if (w > w_small_ || w < w_large_) {
          ++rejected_;
          continue;
        }
        m.G.q = m.G.q.canonical();
        m.H.q = m.H.q.canonical();
        ++used_;
        visit(static_cast<const Motion&>(m));
      }
    }
  }
  long long used() const { return used_; }
  long long rejected() const { return rejected_; }

 private:
  const std::vector<Pose>&A_, &B_;
  std::vector<Pose> A_inv_, B_inv_;
  std::vector<std::size_t> strides_;
  double w_small_, w_large_;
  long long used_ = 0, rejected_ = 0;
};

/// Largest angle between the first motion's rotation axis and any other, accumulated one motion
/// at a time: all axes are parallel (within twice this angle of each other) when it is small. The
/// angle is monotonic in |a x b| / |a . b|, so one atan2 at the end.
class AxisSpread {
 public:
  void add(const Motion& m) {
    const Eigen::Vector3d b = m.G.q.vec();  // |b| scales sin and cos alike
    if (!first_) {
      a_ = b.normalized();
      first_ = true;
      return;
    }
    const double s = a_.cross(b).norm(), c = std::abs(a_.dot(b));
    if (s * best_cos_ > best_sin_ * c) {
      best_sin_ = s;
      best_cos_ = c;
    }
  }
  double angle() const { return std::atan2(best_sin_, best_cos_); }

 private:
  bool first_ = false;
  Eigen::Vector3d a_ = Eigen::Vector3d::Zero();
  double best_sin_ = 0.0, best_cos_ = 1.0;  // of the widest angle so far
};

/// eq 15 with the vector parts G, H (equivalent to S_G, S_H, better conditioned):
///   [G + H]x Z = H - G,  Z = tan(omega/2) S_X,
/// by normal equations: [v]x^T [v]x = |v|^2 I - v v^T, [v]x^T b = b x v.
struct PaperRotationSystem {
  Eigen::Matrix3d N = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  void add(const Motion& m) {
    const Eigen::Vector3d g = m.G.q.vec(), h = m.H.q.vec();
    const Eigen::Vector3d v = g + h, b = h - g;
    N += v.squaredNorm() * Eigen::Matrix3d::Identity() - v * v.transpose();
    rhs += b.cross(v);
  }
};

/// (L(Q_G) - R(Q_H)) q_X = 0 stacked, as its normal matrix.
struct RobustRotationSystem {
  Eigen::Matrix4d N = Eigen::Matrix4d::Zero();
  void add(const Motion& m) {
    const Eigen::Matrix4d D = leftMatrix(m.G.q) - rightMatrix(m.H.q);
    N.noalias() += D.transpose() * D;
  }
};

/// eq 17: [R_G - I] T_X = R_X T_H - T_G by normal equations, (R - I)^T (R - I) = 2I - R - R^T
/// and (R - I)^T v = R^T v - v.
struct TranslationSystem {
  Quaternion qX;
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  double count = 0.0;
  void add(const Motion& m) {
    S += m.G.rotation();
    const Eigen::Vector3d v = qX.rotate(m.H.t) - m.G.t;
    rhs += m.G.q.conjugate().rotate(v) - v;
    count += 1.0;
  }
};

Quaternion rotationPaper(const PaperRotationSystem& sys, double& condition) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(sys.N);
  const Eigen::Vector3d& ev = es.eigenvalues();
  condition = ev[0] > 0 ? std::sqrt(ev[2] / ev[0]) : INFINITY;
  const Eigen::Vector3d Z = es.eigenvectors() * ((es.eigenvectors().transpose() * sys.rhs).cwiseQuotient(ev));
  if (!Z.allFinite()) throw DegenerateError("hand-eye (paper): eq 15 has no finite solution (hand-eye rotation of 180 deg?)");
  return Quaternion(1.0, Z).normalized();  // eq 16
}

Quaternion rotationRobust(const RobustRotationSystem& sys, double& condition) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(sys.N);
  const Eigen::Vector4d ev = es.eigenvalues().cwiseMax(0.0);  // ascending
  condition = ev[1] > 0 ? std::sqrt(ev[3] / ev[1]) : INFINITY;
  const Eigen::Vector4d q = es.eigenvectors().col(0);
  return Quaternion(q[0], q[1], q[2], q[3]).normalized().canonical();
}

Eigen::Vector3d translationLinear(const TranslationSystem& sys, double& condition) {
  const Eigen::Matrix3d N = 2.0 * sys.count * Eigen::Matrix3d::Identity() - sys.S - sys.S.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(N);
  const Eigen::Vector3d& ev = es.eigenvalues();
  condition = ev[0] > 0 ? std::sqrt(ev[2] / ev[0]) : INFINITY;
  return es.eigenvectors() * ((es.eigenvectors().transpose() * sys.rhs).cwiseQuotient(ev));
}

/// The fixed pose F: rotation by the quaternion mean (principal eigenvector), translation mean.
Pose meanChain(const std::vector<Pose>& A, const Pose& X, const std::vector<Pose>& B) {
  std::vector<Quaternion> qs;
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < A.size(); ++i) {
    const Pose Fi = A[i] * X * B[i];
    qs.push_back(Fi.q);
    t += Fi.t;
  }
  return {meanRotation(qs), t / static_cast<double>(A.size())};
}

/// (translation, rotation) adjoint of T = [R, p] acting on twists (rho, phi).
Eigen::Matrix<double, 6, 6> adjoint(const Pose& T) {
  const Eigen::Matrix3d R = T.rotation();
  Eigen::Matrix<double, 6, 6> Ad = Eigen::Matrix<double, 6, 6>::Zero();
  Ad.topLeftCorner<3, 3>() = R;
  Ad.topRightCorner<3, 3>() = skew(T.t) * R;
  Ad.bottomRightCorner<3, 3>() = R;
  return Ad;
}

Pose retract(const Pose& T, const Eigen::Matrix<double, 6, 1>& xi) {
  return T * Pose(Quaternion::fromRotationVector(xi.tail<3>()), xi.head<3>());
}

/// Gauss-Newton on r_i = W (t(E_i), theta-u(E_i)), E_i = F^-1 A_i X B_i, with X <- X exp(dx),
/// F <- F exp(df); first-order Jacobian [W Ad(B_i^-1), -W] (exact at E_i = I).
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Vector6 = Eigen::Matrix<double, 6, 1>;

Vector6 chainResidual(const Pose& Finv, const Pose& A, const Pose& X, const Pose& B) {
  const Pose E = Finv * A * X * B;
  Vector6 r;
  r << E.t, E.q.toRotationVector();
  return r;
}

/// First-order covariance of r_i = Ad(oMe_i) alpha_i + beta_i: alpha = rotation noise of the hand
/// (variance s_h per axis, lever arm p = the hand's position in the target frame), beta = isotropic
/// translation (s_t) and rotation (s_r) noise at the target:
///   C = [[s_t I + s_h [p]x [p]x^T, s_h [p]x], [s_h [p]x^T, (s_r + s_h) I]].
Matrix6 residualCovariance(const Eigen::Vector3d& p, double s_t, double s_r, double s_h) {
  const Eigen::Matrix3d P = skew(p);
  Matrix6 C;
  C.topLeftCorner<3, 3>() = s_t * Eigen::Matrix3d::Identity() + s_h * P * P.transpose();
  C.topRightCorner<3, 3>() = s_h * P;
  C.bottomLeftCorner<3, 3>() = s_h * P.transpose();
  C.bottomRightCorner<3, 3>() = (s_r + s_h) * Eigen::Matrix3d::Identity();
  return C;
}

struct NoiseLevels {
  double s_t, s_r, s_h;  // variances as in residualCovariance
};

/// Maximum-likelihood noise levels of the residuals r_i ~ N(0, C_i(s_t, s_r, s_h)). Per view the
/// covariance splits exactly along u = p / |p| and across it: with a = r_trans, b = r_rot,
///   a.u ~ N(0, s_t),  b.u ~ N(0, s_r + s_h),
///   and the two perpendicular components of (a x u, b) ~ N(0, [[L^2 s_h + s_t, L s_h], [L s_h, s_h + s_r]]),
/// L = |p| (the lever arm rotates a rotation alpha into p x alpha). So the likelihood costs a few
/// flops per view. The overall scale is profiled out in closed form; the two ratios
/// f = s_h / (s_r + s_h) and rho = s_t / (s_r + s_h) are searched on a grid (or start from the
/// previous pass's levels), then refined by a compass search. The scale is corrected for the 12
/// fitted parameters (6n - 12 degrees of freedom), which does not change the weights.
NoiseLevels estimateNoiseLevels(const std::vector<Vector6>& r, const std::vector<Eigen::Vector3d>& p, bool isotropic,
                                const std::optional<NoiseLevels>& start) {
  struct ViewStats {
    double scc, sbb, scb, L;  // the perpendicular plane's sums and the lever arm
  };
  const std::size_t n_views = r.size();
  const double n = static_cast<double>(n_views);
  std::vector<ViewStats> v(n_views);
  double along_t = 0.0, along_r = 0.0, total_t = 0.0, total_r = 0.0;
  for (std::size_t i = 0; i < n_views; ++i) {
    const double L = p[i].norm();
    const Eigen::Vector3d u = L > 0.0 ? Eigen::Vector3d(p[i] / L) : Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d a = r[i].head<3>(), b = r[i].tail<3>(), c = a.cross(u);
    const double au = a.dot(u), bu = b.dot(u);
    along_t += au * au;
    along_r += bu * bu;
    total_t += a.squaredNorm();
    total_r += b.squaredNorm();
    v[i] = {c.squaredNorm(), b.squaredNorm() - bu * bu, c.dot(b), L};
  }
  if (!(total_t > 1e-300 && total_r > 1e-300)) {  // exact data: any weights; keep them finite
    return {std::max(total_t / (3.0 * n), 1e-30), std::max(total_r / (3.0 * n), 1e-30), 0.0};
  }
  // -2 log L with the scale profiled out (up to a constant), and the sum of squares at scale 1.
  const auto nll = [&](double f, double rho, double& q) {
    q = along_t / rho + along_r;
    double log_det = 0.0;
    for (const ViewStats& s : v) {
      const double det = s.L * s.L * f * (1.0 - f) + rho;
      q += (s.scc - 2.0 * s.L * f * s.scb + (s.L * s.L * f + rho) * s.sbb) / det;
      log_det += std::log(det);
    }
    return 6.0 * n * std::log(q) + n * std::log(rho) + 2.0 * log_det;
  };
  const double rho0 = total_t / total_r;  // the isotropic model's maximum (closed form)
  double best_f = 0.0, best_lr = 0.0, best_q = 0.0;  // lr = log10(rho / rho0)
  double best = nll(0.0, rho0, best_q);
  if (!isotropic) {
    const auto consider = [&](double f, double lr) {
      f = std::clamp(f, 0.0, 1.0 - 1e-9);
      double q = 0.0;
      const double c = nll(f, rho0 * std::pow(10.0, lr), q);
      if (c < best) {
        best = c;
        best_f = f;
        best_lr = lr;
        best_q = q;
      }
    };
    if (start && start->s_r + start->s_h > 0.0 && start->s_t > 0.0) {  // the previous pass's levels
      consider(start->s_h / (start->s_r + start->s_h), std::log10(start->s_t / (start->s_r + start->s_h) / rho0));
    } else {  // rho <= rho0 up to noise: the lever-armed rotation adds to the translation residuals only
      for (double f : {0.0, 0.02, 0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875, 0.98, 1.0}) {
        for (int j = -16; j <= 2; ++j) consider(f, 0.25 * j);
      }
    }
    // Compass search: move to the best of the 8 neighbours while one improves, else halve the steps
    // (f and rho are coupled: the valley runs diagonally near f = 1).
    double df = 1.0 / 16.0, dl = 0.125;
    for (int moves = 0; df > 1.0 / 512.0 && moves < 200; ++moves) {  // ratios to about 1%
      const double f0 = best_f, l0 = best_lr;
      for (int i = -1; i <= 1; ++i) {
        for (int j = -1; j <= 1; ++j) {
          if (i != 0 || j != 0) consider(f0 + i * df, l0 + j * dl);
        }
      }
      if (best_f == f0 && best_lr == l0) {
        df *= 0.5;
        dl *= 0.5;
      }
    }
  }
  const double rho = rho0 * std::pow(10.0, best_lr);
  const double dof_scale = n / std::max(1.0, n - 2.0);  // 12 parameters over 6 residuals per view
  const double scale = std::max(best_q / (6.0 * n) * dof_scale, 1e-30);
  return {rho * scale, (1.0 - best_f) * scale, best_f * scale};
}

using Matrix12 = Eigen::Matrix<double, 12, 12>;
using Vector12 = Eigen::Matrix<double, 12, 1>;

/// The Gauss-Newton normal equations N dx = -g of the weighted chain residuals at (X, F), in the
/// coordinates (v_X, w_X, v_F, w_F) of X <- X exp(dx_X), F <- F exp(dx_F). N is the information
/// matrix of the estimate when W2 are the inverse covariances of the residuals.
void normalEquations(const std::vector<Pose>& A, const std::vector<Pose>& B, const std::vector<Matrix6>& adB, const Pose& X,
                     const Pose& F, const std::vector<Matrix6>& W2, Matrix12& N, Vector12& g) {
  N.setZero();
  g.setZero();
  const Pose Finv = F.inverse();
  for (std::size_t i = 0; i < A.size(); ++i) {
    const Vector6 r = chainResidual(Finv, A[i], X, B[i]);
    const Matrix6& Jx = adB[i];  // unweighted; weights via W2
    const Matrix6 JtW = Jx.transpose() * W2[i];
    N.topLeftCorner<6, 6>().noalias() += JtW * Jx;
    N.topRightCorner<6, 6>() -= JtW;
    N.bottomRightCorner<6, 6>() += W2[i];
    g.head<6>().noalias() += JtW * r;
    g.tail<6>().noalias() -= W2[i] * r;
  }
  N.bottomLeftCorner<6, 6>() = N.topRightCorner<6, 6>().transpose();
}

std::vector<Matrix6> adjointsOfInverses(const std::vector<Pose>& B) {
  std::vector<Matrix6> adB(B.size());
  for (std::size_t i = 0; i < B.size(); ++i) adB[i] = adjoint(B[i].inverse());
  return adB;
}

/// The uncertainty of (X, F) at the solution: the inverse of the information matrix with the
/// residuals' inverse covariances W2, mapped to the reported axes; warnings name the directions of
/// X the data barely determine. `x_name` / `parent` name X and its parent frame in the messages.
HandEyeUncertainty uncertaintyOf(const std::vector<Pose>& A, const std::vector<Pose>& B, const Pose& X, const Pose& F,
                                 const std::vector<Matrix6>& W2, const std::string& x_name, const std::string& parent) {
  Matrix12 N;
  Vector12 g;
  normalEquations(A, B, adjointsOfInverses(B), X, F, W2, N, g);
  HandEyeUncertainty u;
  const Eigen::SelfAdjointEigenSolver<Matrix12> eig(N);
  if (eig.info() != Eigen::Success || !(eig.eigenvalues().minCoeff() > 0.0)) {
    throw DegenerateError("hand-eye: the information matrix of the refined solution is singular: " + x_name + " is not determined");
  }
  u.covariance = eig.eigenvectors() * eig.eigenvalues().cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  // Translations into the parent frames: t = t_0 + R v.
  Matrix12 T = Matrix12::Identity();
  T.block<3, 3>(0, 0) = X.rotation();
  T.block<3, 3>(6, 6) = F.rotation();
  const Matrix12 C = T * u.covariance * T.transpose();
  const Vector12 sigma = C.diagonal().cwiseSqrt();
  u.X_translation_mm = sigma.segment<3>(0) * 1e3;
  u.X_rotation_deg = sigma.segment<3>(3) * kDegPerRad;
  u.F_translation_mm = sigma.segment<3>(6) * 1e3;
  u.F_rotation_deg = sigma.segment<3>(9) * kDegPerRad;
  u.correlation_XF = C.block<6, 6>(0, 6).cwiseQuotient(sigma.head<6>() * sigma.tail<6>().transpose());
  const auto check = [&](const Eigen::Matrix3d& block, double unit, const char* what, const char* unit_name, const std::string& axes) {
    // what: "translation along" or "rotation about"
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> e(block);
    const double worst = std::sqrt(std::max(e.eigenvalues()[2], 0.0)), best = std::sqrt(std::max(e.eigenvalues()[0], 0.0));
    if (!(worst > 5.0 * best)) return;
    Eigen::Vector3d d = e.eigenvectors().col(2);
    if (d.cwiseAbs().maxCoeff() == -d.minCoeff()) d = -d;
    std::ostringstream msg;
    msg.precision(3);
    msg << x_name << " " << what << " (" << d.x() << ", " << d.y() << ", " << d.z() << ") of " << axes
        << " is barely determined: 1 sigma " << worst * unit << " " << unit_name << ", against " << best * unit
        << " in the best direction. The motions rotate mostly about that axis; add views rotating about axes across it";
    u.warnings.push_back(msg.str());
  };
  check(C.block<3, 3>(0, 0), 1e3, "translation along", "mm", parent);
  check(C.block<3, 3>(3, 3), kDegPerRad, "rotation about", "deg", "its own frame");
  return u;
}

int refineChain(const std::vector<Pose>& A, const std::vector<Pose>& B, Pose& X, Pose& F,
                const std::vector<Matrix6>& W2, int max_iterations) {
  const std::vector<Matrix6> adB = adjointsOfInverses(B);
  const auto cost = [&](const Pose& x, const Pose& f) {
    const Pose fi = f.inverse();
    double c = 0;
    for (std::size_t i = 0; i < A.size(); ++i) {
      const Vector6 r = chainResidual(fi, A[i], x, B[i]);
      c += r.dot(W2[i] * r);
    }
    return c;
  };
  double c = cost(X, F);
  int it = 0;
  for (; it < max_iterations; ++it) {
    Matrix12 N;
    Vector12 g;
    normalEquations(A, B, adB, X, F, W2, N, g);
    const Vector12 dx = N.ldlt().solve(-g);
    if (!dx.allFinite()) throw DegenerateError("hand-eye refinement: singular normal equations");
    const Pose X_new = retract(X, dx.head<6>()), F_new = retract(F, dx.tail<6>());
    const double c_new = cost(X_new, F_new);
    if (!(c_new <= c)) break;  // the linearisation stopped helping: at the minimum to working precision
    X = X_new;
    F = F_new;
    const double decrease = (c - c_new) / std::max(c, 1e-300);
    c = c_new;
    if (decrease < 1e-10 || dx.norm() < 1e-14) {
      ++it;
      break;
    }
  }
  return it;
}

void checkInputs(const std::vector<Pose>& rMe, const std::vector<Pose>& cMo) {
  if (rMe.size() != cMo.size()) {
    throw InputError("hand-eye: " + std::to_string(rMe.size()) + " robot poses but " + std::to_string(cMo.size()) +
                     " camera poses (they are paired by index)");
  }
  if (rMe.empty()) throw InputError("hand-eye: no views");
  for (std::size_t i = 0; i < rMe.size(); ++i) {
    if (!rMe[i].q.allFinite() || !rMe[i].t.allFinite() || !cMo[i].q.allFinite() || !cMo[i].t.allFinite()) {
      throw InputError("hand-eye: view " + std::to_string(i) + " has a non-finite pose");
    }
  }
  // Well-formed but undetermined: one motion leaves the rotation about its axis free.
  if (rMe.size() < 3) {
    throw DegenerateError("hand-eye: at least 3 views (2 motions) are needed, got " + std::to_string(rMe.size()));
  }
}
/// The refinement of the linear solution in `out` under `model` (not Auto): X, F, iterations,
/// the noise levels and the uncertainty.
void refine(const std::vector<Pose>& A, const std::vector<Pose>& B, HandEyeSetup setup, const HandEyeOptions& options,
            HandEyeNoiseModel model, HandEyeResult& out) {
  double s_t = 1e-6, s_r = 1e-6, s_h = 0.0;  // variances (m^2, rad^2, rad^2), see residualCovariance
  const bool user = options.rotation_noise_rad > 0.0 && options.translation_noise_m > 0.0;
  const bool rotation_first = model == HandEyeNoiseModel::RotationFirst;
  const bool linear = model == HandEyeNoiseModel::Linear;
  if (user && (rotation_first || linear)) {
    throw InputError(std::string("hand-eye: the ") + toString(model) + " noise model fixes its own weights; give no noise levels with it");
  }
  const bool fixed = user || rotation_first;  // no re-estimation
  if (rotation_first) {
    s_t = 1.0;   // m^2
    s_r = 1e-8;  // rad^2: the rotations outweigh the translations by 1e8
  } else if (user) {
    s_t = options.translation_noise_m * options.translation_noise_m;
    s_r = options.rotation_noise_rad * options.rotation_noise_rad;
    s_h = options.hand_rotation_noise_rad * options.hand_rotation_noise_rad;
  }
  const std::size_t n_views = A.size();
  std::vector<Matrix6> W2(n_views);
  std::vector<Vector6> r(n_views);
  std::vector<Eigen::Vector3d> p(n_views);  // the hand in the target frame: lever arm of hand noise
  const int passes = linear ? 0 : fixed ? 2 : 3;
  std::optional<NoiseLevels> levels;  // estimated by the previous pass
  const auto leverArms = [&] {
    for (std::size_t i = 0; i < n_views; ++i) p[i] = (B[i].inverse() * out.X.inverse()).t;
  };
  leverArms();
  for (int pass = 0; pass < passes; ++pass) {
    for (std::size_t i = 0; i < n_views; ++i) {
      W2[i] = Eigen::LDLT<Matrix6>(residualCovariance(p[i], s_t, s_r, s_h)).solve(Matrix6::Identity());
    }
    out.iterations += refineChain(A, B, out.X, out.F, W2, options.max_iterations);
    leverArms();  // at the new X: for the noise estimate and the next pass's weights
    if (fixed) continue;
    const Pose Finv = out.F.inverse();
    for (std::size_t i = 0; i < n_views; ++i) r[i] = chainResidual(Finv, A[i], out.X, B[i]);
    levels = estimateNoiseLevels(r, p, model == HandEyeNoiseModel::Isotropic, levels);
    s_t = levels->s_t;
    s_r = levels->s_r;
    s_h = levels->s_h;
  }
  if (rotation_first || linear) {
    // Weights, not noise levels: the sigmas are the lever-arm model's, its levels fitted to the
    // residuals at this solution (first order; see docs/calibration.md).
    const Pose Finv = out.F.inverse();
    for (std::size_t i = 0; i < n_views; ++i) r[i] = chainResidual(Finv, A[i], out.X, B[i]);
    const NoiseLevels l = estimateNoiseLevels(r, p, false, std::nullopt);
    s_t = l.s_t;
    s_r = l.s_r;
    s_h = l.s_h;
  }
  out.rotation_noise_rad = std::sqrt(s_r);
  out.translation_noise_m = std::sqrt(s_t);
  out.hand_rotation_noise_rad = std::sqrt(s_h);
  for (std::size_t i = 0; i < n_views; ++i) {  // the final levels at the final lever arms
    W2[i] = Eigen::LDLT<Matrix6>(residualCovariance(p[i], s_t, s_r, s_h)).solve(Matrix6::Identity());
  }
  const bool eth = setup == HandEyeSetup::EyeToHand;
  out.uncertainty = uncertaintyOf(A, B, out.X, out.F, W2, eth ? "rMc" : "eMc", eth ? "{R}" : "{E}");
}

}  // namespace

const char* toString(HandEyeMethod m) {
  switch (m) {
    case HandEyeMethod::Paper: return "paper";
    case HandEyeMethod::Robust: return "robust";
    case HandEyeMethod::Refined: return "refined";
  }
  return "?";
}

const char* toString(HandEyeNoiseModel m) {
  switch (m) {
    case HandEyeNoiseModel::Auto: return "auto";
    case HandEyeNoiseModel::LeverArm: return "lever-arm";
    case HandEyeNoiseModel::Isotropic: return "isotropic";
    case HandEyeNoiseModel::RotationFirst: return "rotation-first";
    case HandEyeNoiseModel::Linear: return "linear";
  }
  return "?";
}

HandEyeNoiseModel parseHandEyeNoiseModel(const std::string& name) {
  for (HandEyeNoiseModel m : {HandEyeNoiseModel::Auto, HandEyeNoiseModel::LeverArm, HandEyeNoiseModel::Isotropic,
                              HandEyeNoiseModel::RotationFirst, HandEyeNoiseModel::Linear}) {
    if (name == toString(m)) return m;
  }
  throw InputError("unknown hand-eye noise model '" + name + "' (expected auto, lever-arm, isotropic, rotation-first or linear)");
}

HandEyeMethod parseHandEyeMethod(const std::string& name) {
  for (HandEyeMethod m : {HandEyeMethod::Paper, HandEyeMethod::Robust, HandEyeMethod::Refined}) {
    if (name == toString(m)) return m;
  }
  throw InputError("unknown hand-eye method '" + name + "' (expected paper, robust or refined)");
}

Quaternion chordalMeanRotation(const std::vector<Pose>& poses) {
  // vpRotationMatrix::mean: the rotation nearest (Frobenius) to the arithmetic mean of the
  // matrices, R = U diag(1, 1, det(U V^T)) V^T from its SVD.
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  for (const Pose& p : poses) M += p.rotation();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d V = svd.matrixV();
  if ((svd.matrixU() * V.transpose()).determinant() < 0) V.col(2) = -V.col(2);
  return Quaternion::fromRotationMatrix(svd.matrixU() * V.transpose());
}

Spread spreadAbout(const Pose& mean, const std::vector<Pose>& poses) {
  if (poses.empty()) throw InputError("spread about a mean: no poses");
  Spread out;
  out.per_view.reserve(poses.size());
  double sr = 0, st = 0;
  for (const Pose& p : poses) {
    const PoseDistance d = distance(mean, p);
    const ViewResidual v{d.rotation_rad * kDegPerRad, d.translation_m * 1e3};
    sr += v.rotation_deg * v.rotation_deg;
    st += v.translation_mm * v.translation_mm;
    out.per_view.push_back(v);
  }
  out.rotation_rms_deg = std::sqrt(sr / static_cast<double>(poses.size()));
  out.translation_rms_mm = std::sqrt(st / static_cast<double>(poses.size()));
  return out;
}

void computeChainResidual(const std::vector<Pose>& A, const Pose& X, const std::vector<Pose>& B, HandEyeResult& result) {
  // Exactly ViSP's check: rMo_i = rMe_i eMc cMo_i, rotation mean as vpRotationMatrix::mean,
  // arithmetic translation mean, RMS over the views of the angle and of the distance.
  std::vector<Pose> poses;
  poses.reserve(A.size());
  Eigen::Vector3d t_mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < A.size(); ++i) {
    poses.push_back(A[i] * X * B[i]);
    t_mean += poses.back().t;
  }
  t_mean /= static_cast<double>(poses.size());
  const Spread spread = spreadAbout(Pose(chordalMeanRotation(poses), t_mean), poses);
  result.per_view = spread.per_view;
  result.residual_rotation_deg = spread.rotation_rms_deg;
  result.residual_translation_mm = spread.translation_rms_mm;
}

void computeVispResidual(const std::vector<Pose>& rMe, const std::vector<Pose>& cMo, HandEyeSetup setup, const Pose& X,
                         HandEyeResult& result) {
  if (setup == HandEyeSetup::EyeInHand) {
    computeChainResidual(rMe, X, cMo, result);
    return;
  }
  std::vector<Pose> eMr, oMc;
  for (std::size_t i = 0; i < rMe.size(); ++i) {
    eMr.push_back(rMe[i].inverse());
    oMc.push_back(cMo[i].inverse());
  }
  const Pose eMo = meanChain(eMr, X, cMo);
  computeChainResidual(rMe, eMo, oMc, result);  // rMc_i = rMe_i eMo oMc_i
}

std::vector<std::size_t> pairStrides(std::size_t n, const HandEyeOptions& options) {
  if (options.max_partners < 1) {
    throw InputError("hand-eye: max_partners must be >= 1, got " + std::to_string(options.max_partners));
  }
  std::vector<std::size_t> strides;
  if (n < 2) return strides;
  if (!options.all_pairs) return {1};
  const auto k_max = static_cast<std::size_t>(options.max_partners);
  if (n <= 2 * k_max + 1) {  // every pair: at most k_max partners per view on average
    for (std::size_t s = 1; s < n; ++s) strides.push_back(s);
    return strides;
  }
  // s_k = max(s_{k-1} + 1, round((n - 1)^(k / (K - 1)))): 1, 2, 3, ... until the geometric series
  // overtakes, then geometric up to n - 1. Short strides pair views close in time (small motions,
  // rejected below min_rotation_deg when the capture is continuous), long ones pair distant views.
  const double top = static_cast<double>(n - 1);
  for (std::size_t k = 0; k < k_max; ++k) {
    const double e = k_max > 1 ? static_cast<double>(k) / static_cast<double>(k_max - 1) : 1.0;
    auto s = static_cast<std::size_t>(std::llround(std::pow(top, e)));
    if (!strides.empty()) s = std::max(s, strides.back() + 1);
    if (s > n - 1) break;
    strides.push_back(s);
  }
  return strides;
}

HandEyeResult calibrateHandEye(const std::vector<Pose>& rMe, const std::vector<Pose>& cMo, HandEyeSetup setup,
                               const HandEyeOptions& options) {
  checkInputs(rMe, cMo);
  std::vector<Pose> A = rMe;
  if (setup == HandEyeSetup::EyeToHand) {
    for (Pose& p : A) p = p.inverse();
  }
  const std::vector<Pose>& B = cMo;

  HandEyeResult out;
  // Two passes over the pairs (the translation needs the rotation), nothing stored: O(n) memory.
  MotionPairs pairs(A, B, options);
  AxisSpread axes;
  PaperRotationSystem paper;
  RobustRotationSystem robust;
  const bool use_paper = options.method == HandEyeMethod::Paper;
  pairs.forEach([&](const Motion& m) {
    axes.add(m);
    if (use_paper) {
      paper.add(m);
    } else {
      robust.add(m);
    }
  });
  out.pairs_used = pairs.used();
  out.pairs_rejected = pairs.rejected();
  if (out.pairs_used < 2) {
    std::ostringstream msg;
    msg << "hand-eye: " << out.pairs_used << " informative motion pair(s) after rejecting " << out.pairs_rejected
        << " with a rotation below " << options.min_rotation_deg << " deg or above " << options.max_rotation_deg
        << " deg; at least 2 motions with non-parallel rotation axes are needed";
    throw DegenerateError(msg.str());
  }
  const double spread = axes.angle();
  if (spread < 1.0 * kRadPerDeg) {
    std::ostringstream msg;
    msg << "hand-eye: all motion rotation axes are parallel (largest angle between them " << spread * kDegPerRad
        << " deg); the rotation about that axis and the translation along it are unobservable. Rotate the hand about "
           "at least two different axes";
    throw DegenerateError(msg.str());
  }

  const Quaternion qX = use_paper ? rotationPaper(paper, out.condition_rotation) : rotationRobust(robust, out.condition_rotation);
  TranslationSystem translation{qX};
  pairs.forEach([&](const Motion& m) { translation.add(m); });
  const Eigen::Vector3d tX = translationLinear(translation, out.condition_translation);
  if (!qX.allFinite() || !tX.allFinite()) throw DegenerateError("hand-eye: the linear solution is not finite");
  out.X = Pose(qX, tX);
  out.F = meanChain(A, out.X, B);

  if (options.method == HandEyeMethod::Refined) {
    const bool user = options.rotation_noise_rad > 0.0 && options.translation_noise_m > 0.0;
    if (options.noise_model == HandEyeNoiseModel::Auto && !user) {
      detail::chooseNoiseModel(rMe, cMo, setup, options, out);
    } else {
      out.noise_model_used = options.noise_model == HandEyeNoiseModel::Auto ? HandEyeNoiseModel::LeverArm : options.noise_model;
      if (options.noise_model == HandEyeNoiseModel::Auto) out.noise_model_reason = "the noise levels were given: the lever-arm model with them";
    }
    refine(A, B, setup, options, out.noise_model_used, out);
  }
  computeVispResidual(rMe, cMo, setup, out.X, out);
  return out;
}

}  // namespace asv
