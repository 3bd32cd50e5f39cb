// SPDX-License-Identifier: GPL-2.0-or-later
#include "calibration/peers.h"

#include <opencv2/calib3d.hpp>
#include <visp3/vision/vpHandEyeCalibration.h>

#include "geometry/visp_bridge.h"
#include "io/quiet_stdout.h"

namespace asv::peers {
namespace {
cv::Mat rotationMat(const Pose& p) {
  const Eigen::Matrix3d R = p.rotation();
  cv::Mat m(3, 3, CV_64F);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m.at<double>(i, j) = R(i, j);
  return m;
}
cv::Mat translationMat(const Pose& p) { return (cv::Mat_<double>(3, 1) << p.t.x(), p.t.y(), p.t.z()); }

bool fromCv(const cv::Mat& R, const cv::Mat& t, Pose& out) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) M(i, j) = R.at<double>(i, j);
    M(i, 3) = t.at<double>(i, 0);
  }
  if (!M.allFinite()) return false;
  // OpenCV returns nearly orthonormal matrices: project before converting.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(M.topLeftCorner<3, 3>(), Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d Rn = svd.matrixU() * svd.matrixV().transpose();
  if (Rn.determinant() < 0) return false;
  M.topLeftCorner<3, 3>() = Rn;
  out = Pose::fromMatrix(M);
  return true;
}
}  // namespace

const std::vector<Peer>& allPeers() {
  static const std::vector<Peer> all{Peer::Visp, Peer::CvTsai, Peer::CvPark, Peer::CvHoraud,
                                     Peer::CvAndreff, Peer::CvDaniilidis, Peer::CvShah, Peer::CvLi};
  return all;
}

const char* toString(Peer p) {
  switch (p) {
    case Peer::Visp: return "ViSP calibrate";
    case Peer::CvTsai: return "OpenCV TSAI";
    case Peer::CvPark: return "OpenCV PARK";
    case Peer::CvHoraud: return "OpenCV HORAUD";
    case Peer::CvAndreff: return "OpenCV ANDREFF";
    case Peer::CvDaniilidis: return "OpenCV DANIILIDIS";
    case Peer::CvShah: return "OpenCV RWHE SHAH";
    case Peer::CvLi: return "OpenCV RWHE LI";
  }
  return "?";
}

PeerResult solve(Peer p, const std::vector<Pose>& rMe_in, const std::vector<Pose>& cMo, HandEyeSetup setup) {
  std::vector<Pose> rMe = rMe_in;
  if (setup == HandEyeSetup::EyeToHand) {
    for (Pose& x : rMe) x = x.inverse();
  }
  PeerResult out;
  try {
    if (p == Peer::Visp) {
      std::vector<vpHomogeneousMatrix> vc, vr;
      for (std::size_t i = 0; i < rMe.size(); ++i) {
        vc.push_back(visp::toVisp(cMo[i]));
        vr.push_back(visp::toVisp(rMe[i]));
      }
      vpHomogeneousMatrix eMc;
      int status = 0;
      {
        const io::QuietStdout quiet;  // ViSP prints on every call
        status = vpHandEyeCalibration::calibrate(vc, vr, eMc);
      }
      if (status != 0) out.note = status < 0 ? "rank deficient" : "did not converge";
      out.X = visp::fromVisp(eMc);
      out.ok = status == 0;
      return out;
    }
    std::vector<cv::Mat> R1, t1, R2, t2;
    if (p == Peer::CvShah || p == Peer::CvLi) {
      for (std::size_t i = 0; i < rMe.size(); ++i) {
        R1.push_back(rotationMat(cMo[i]));  // world (target) -> cam
        t1.push_back(translationMat(cMo[i]));
        const Pose eMr = rMe[i].inverse();   // base -> gripper
        R2.push_back(rotationMat(eMr));
        t2.push_back(translationMat(eMr));
      }
      cv::Mat R_base2world, t_base2world, R_gripper2cam, t_gripper2cam;
      cv::calibrateRobotWorldHandEye(R1, t1, R2, t2, R_base2world, t_base2world, R_gripper2cam, t_gripper2cam,
                                     p == Peer::CvShah ? cv::CALIB_ROBOT_WORLD_HAND_EYE_SHAH : cv::CALIB_ROBOT_WORLD_HAND_EYE_LI);
      Pose cMe, oMr;
      out.ok = fromCv(R_gripper2cam, t_gripper2cam, cMe) && fromCv(R_base2world, t_base2world, oMr);
      if (out.ok) {
        out.X = cMe.inverse();
        out.F = oMr.inverse();
      } else {
        out.note = "non-finite result";
      }
      return out;
    }
    for (std::size_t i = 0; i < rMe.size(); ++i) {
      R1.push_back(rotationMat(rMe[i]));  // gripper -> base
      t1.push_back(translationMat(rMe[i]));
      R2.push_back(rotationMat(cMo[i]));  // target -> cam
      t2.push_back(translationMat(cMo[i]));
    }
    const cv::HandEyeCalibrationMethod m = p == Peer::CvTsai     ? cv::CALIB_HAND_EYE_TSAI
                                           : p == Peer::CvPark   ? cv::CALIB_HAND_EYE_PARK
                                           : p == Peer::CvHoraud ? cv::CALIB_HAND_EYE_HORAUD
                                           : p == Peer::CvAndreff ? cv::CALIB_HAND_EYE_ANDREFF
                                                                  : cv::CALIB_HAND_EYE_DANIILIDIS;
    cv::Mat R, t;
    cv::calibrateHandEye(R1, t1, R2, t2, R, t, m);
    out.ok = fromCv(R, t, out.X);
    if (!out.ok) out.note = "non-finite result";
  } catch (const std::exception& e) {
    out.ok = false;
    out.note = e.what();
  }
  return out;
}

}  // namespace asv::peers
