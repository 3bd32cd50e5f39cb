// SPDX-License-Identifier: GPL-2.0-or-later
#include "calibration/verdict.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "geometry/error.h"
#include "geometry/units.h"

namespace asv {
namespace {
std::string vec(const Eigen::Vector3d& v, int precision = 2) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(precision);
  s << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return s.str();
}

/// The unit eigenvector of the largest eigenvalue of a 3x3 covariance, its largest component > 0.
Eigen::Vector3d principal(const Eigen::Matrix3d& C, double& sigma) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> e(C);
  sigma = std::sqrt(std::max(e.eigenvalues()[2], 0.0));
  Eigen::Vector3d d = e.eigenvectors().col(2);
  Eigen::Index k = 0;
  d.cwiseAbs().maxCoeff(&k);
  return d[k] < 0 ? Eigen::Vector3d(-d) : d;
}

/// The held-out prediction error and the worst view, added to `lines`; true when a view is flagged.
template <typename Index>
bool crossValidationLines(const CrossValidation& cv, const Index& index, std::vector<std::string>& lines) {
  const CrossValidationRow& ref = cv.rows.front();
  std::ostringstream s;
  s.precision(3);
  s << "It predicts a view it has not seen to " << ref.median_rotation_deg << " deg and " << ref.median_translation_mm
    << " mm (median of the leave-one-out target poses; the noise of one view sets the floor).";
  lines.push_back(s.str());
  std::size_t worst = 0;
  for (std::size_t k = 1; k < cv.outlier_score.size(); ++k) {
    if (cv.outlier_score[k] > cv.outlier_score[worst]) worst = k;
  }
  if (worst >= ref.per_view.size() || !ref.per_view[worst].ok) return false;
  s.str("");
  s << "The worst view is " << index(worst) << ": " << ref.per_view[worst].rotation_deg << " deg, " << ref.per_view[worst].translation_mm
    << " mm held out, " << cv.outlier_score[worst] << "x the median";
  if (cv.outliers.empty()) {
    s << ": no view is out of line.";
    lines.push_back(s.str());
    return false;
  }
  s << ". Probable outlier" << (cv.outliers.size() > 1 ? "s" : "") << ":";
  for (std::size_t k : cv.outliers) s << " " << index(k);
  s << " (above " << cv.outlier_ratio << "x): check those images and robot poses, or re-run with --drop-outliers.";
  lines.push_back(s.str());
  return true;
}
}  // namespace

HandEyeVerdict handEyeVerdict(const HandEyeResult& r, HandEyeSetup setup, std::size_t views, const CrossValidation* cv,
                              const std::vector<int>& indices, const HandEyeVerdictOptions& options) {
  if (!r.uncertainty) throw InputError("hand-eye verdict: the result has no uncertainty (use the refined method with noise levels)");
  const HandEyeUncertainty& u = *r.uncertainty;
  const bool eth = setup == HandEyeSetup::EyeToHand;
  const std::string x = eth ? "rMc" : "eMc", parent = eth ? "{R}" : "{E}";
  const auto index = [&](std::size_t k) { return k < indices.size() ? indices[k] : static_cast<int>(k); };
  HandEyeVerdict v;

  // The covariance in the reported axes: translation in the parent frame, rotation about axes
  // of X's child frame, turned into the parent frame so that both name hand directions.
  const Eigen::Matrix3d R = r.X.rotation();
  const Eigen::Matrix3d Ct = R * u.covariance.block<3, 3>(0, 0) * R.transpose();
  const Eigen::Matrix3d Cr = R * u.covariance.block<3, 3>(3, 3) * R.transpose();
  double st = 0.0, sr = 0.0;
  const Eigen::Vector3d dt = principal(Ct, st), dr = principal(Cr, sr);
  const double st_mm = st * 1e3, sr_deg = sr * kDegPerRad;
  v.precise = st_mm <= options.translation_sigma_mm && sr_deg <= options.rotation_sigma_deg && u.warnings.empty();
  // The direction furthest over its limit decides the advice.
  const bool translation_worse = st_mm / options.translation_sigma_mm >= sr_deg / options.rotation_sigma_deg;
  v.weakest = translation_worse ? dt : dr;
  {
    Eigen::Index k = 0;
    v.weakest.cwiseAbs().minCoeff(&k);  // the coordinate axis furthest from it
    const Eigen::Vector3d e1 = v.weakest.cross(Eigen::Vector3d::Unit(k)).normalized();
    v.excite = {e1, v.weakest.cross(e1).normalized()};
  }

  std::ostringstream s;
  s.precision(3);
  s << x << " is known to 1 sigma " << sr_deg << " deg (rotation) and " << st_mm << " mm (translation) in its worst directions, from "
    << views << " views: " << (v.precise ? "precise" : "imprecise") << " (limits " << options.rotation_sigma_deg << " deg, "
    << options.translation_sigma_mm << " mm).";
  v.lines.push_back(s.str());

  const bool outlier = cv && !cv->rows.empty() && crossValidationLines(*cv, index, v.lines);

  v.add_views = !v.precise || outlier;
  s.str("");
  if (v.precise && !outlier) {
    s << "No need for more views. The sigmas shrink as 1/sqrt(views): " << 4 * views << " views would halve them.";
  } else if (!v.precise) {
    s << "Add views. The weakest direction is the " << (translation_worse ? "translation along " : "rotation about ") << vec(v.weakest)
      << " of " << parent << ": the next views should rotate the hand about axes across it, e.g. " << vec(v.excite[0]) << " and "
      << vec(v.excite[1]) << " of " << parent << ", by 20-40 deg each";
    const double over = translation_worse ? st_mm / options.translation_sigma_mm : sr_deg / options.rotation_sigma_deg;
    if (u.warnings.empty() && over > 1.0) {
      s << "; with motions like the present ones, about " << static_cast<long long>(std::ceil(static_cast<double>(views) * over * over))
        << " views would reach the limit";
    }
    s << ".";
  } else {
    s << "Replace or drop the outlier view(s) before trusting the result.";
  }
  v.lines.push_back(s.str());
  for (const std::string& w : u.warnings) v.lines.push_back("Warning: " + w + ".");
  return v;
}

}  // namespace asv
