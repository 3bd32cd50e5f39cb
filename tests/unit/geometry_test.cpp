// SPDX-License-Identifier: GPL-2.0-or-later
#include <gtest/gtest.h>

#include <visp3/core/vpRzyxVector.h>

#include "geometry/error.h"
#include "geometry/pose.h"
#include "geometry/quaternion.h"
#include "geometry/visp_bridge.h"
#include "support/test_util.h"

using namespace asv;
using asv::test::maxAbsDiff;

namespace {
constexpr int kSamples = 500;
double qdiff(const Quaternion& a, const Quaternion& b) {
  return std::min((a.wxyz() - b.wxyz()).cwiseAbs().maxCoeff(), (a.wxyz() + b.wxyz()).cwiseAbs().maxCoeff());
}
const double kCriticalAngles[] = {0.0, 1e-9, M_PI - 1e-9, M_PI};
}  // namespace

TEST(Quaternion, GroupAxiomsOnRandomSamples) {
  std::mt19937_64 rng(1);
  for (int i = 0; i < kSamples; ++i) {
    const Quaternion a = test::randomQuaternion(rng), b = test::randomQuaternion(rng), c = test::randomQuaternion(rng);
    EXPECT_LT(qdiff((a * b) * c, a * (b * c)), 1e-15);
    EXPECT_LT(qdiff(a * Quaternion::identity(), a), 1e-16);
    EXPECT_LT(qdiff(a * a.inverse(), Quaternion::identity()), 1e-15);
    EXPECT_LT(qdiff((a * b).conjugate(), b.conjugate() * a.conjugate()), 1e-16);
    EXPECT_NEAR((a * b).norm(), 1.0, 1e-15);
    // The product of rotations is the rotation of the product (A1 against matrices).
    EXPECT_LT(maxAbsDiff((a * b).toRotationMatrix(), a.toRotationMatrix() * b.toRotationMatrix()), 1e-15);
    const Eigen::Vector3d v = test::randomUnitVector(rng);
    EXPECT_LT(maxAbsDiff(a.rotate(v), a.toRotationMatrix() * v), 1e-15);
    const Quaternion sandwich = a * Quaternion(0.0, v) * a.conjugate();  // Q o [0,v] o Q*
    EXPECT_LT(maxAbsDiff(sandwich.vec(), a.rotate(v)), 1e-15);
    EXPECT_NEAR(sandwich.w, 0.0, 1e-15);
  }
}

TEST(Quaternion, NonUnitInverseAndDegenerateInputs) {
  const Quaternion q(2.0, -1.0, 0.5, 3.0);
  EXPECT_LT(qdiff(q * q.inverse(), Quaternion::identity()), 1e-15);
  EXPECT_THROW(Quaternion(0, 0, 0, 0).inverse(), DegenerateError);
  EXPECT_THROW(Quaternion(0, 0, 0, 0).normalized(), DegenerateError);
  EXPECT_THROW(Quaternion::fromAxisAngle(Eigen::Vector3d::Zero(), 0.3), InputError);
  EXPECT_THROW(Quaternion::fromAxisAngle(Eigen::Vector3d(NAN, 0, 1), 0.3), InputError);
  EXPECT_NO_THROW(Quaternion::fromAxisAngle(Eigen::Vector3d::Zero(), 0.0));
}

TEST(Quaternion, RoundTripsAtCriticalAngles) {
  std::mt19937_64 rng(2);
  for (double angle : kCriticalAngles) {
    for (int i = 0; i < 50; ++i) {
      const Eigen::Vector3d axis = test::randomUnitVector(rng);
      const Quaternion q = Quaternion::fromAxisAngle(axis, angle);
      SCOPED_TRACE("angle " + std::to_string(angle));
      // Rotation matrix both ways (Shepperd).
      const Quaternion from_matrix = Quaternion::fromRotationMatrix(q.toRotationMatrix());
      EXPECT_LT(qdiff(from_matrix, q), 1e-15);
      EXPECT_GE(from_matrix.w, 0.0);
      // Screw axis + angle both ways.
      const AxisAngle aa = q.toAxisAngle();
      EXPECT_NEAR(aa.angle, angle, 1e-15);
      if (angle > 0.0) {
        // At pi the axis sign is arbitrary (same rotation); elsewhere it must match.
        const double axis_err = angle == M_PI ? std::min((aa.axis - axis).norm(), (aa.axis + axis).norm()) : (aa.axis - axis).norm();
        EXPECT_LT(axis_err, angle < 1e-6 ? 1e-7 : 1e-14);
      }
      // Rotation vector both ways.
      const Eigen::Vector3d r = q.toRotationVector();
      EXPECT_NEAR(r.norm(), angle, 1e-15);
      EXPECT_LT(qdiff(Quaternion::fromRotationVector(r), q), 1e-15);
      EXPECT_LT(angularDistance(Quaternion::fromRotationVector(r), q), 2e-15 + (angle == 0 ? 0 : 0));
    }
  }
}

TEST(Quaternion, TinyRotationsKeepRelativeAccuracy) {
  // Sophus-style: w = 1 - 1e-24-ish rotations must not lose the axis.
  const Eigen::Vector3d r(3e-12, -4e-12, 12e-12);
  const Quaternion q = Quaternion::fromRotationVector(r);
  EXPECT_LT((q.toRotationVector() - r).norm() / r.norm(), 1e-15);
  EXPECT_LT((q.toAxisAngle().axis - r.normalized()).norm(), 1e-12);
}

TEST(Quaternion, RotationMatrixRejectsNonRotations) {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  R(0, 0) = -1.0;  // det -1
  EXPECT_THROW(Quaternion::fromRotationMatrix(R), InputError);
  R = Eigen::Matrix3d::Identity() * 1.01;
  EXPECT_THROW(Quaternion::fromRotationMatrix(R), InputError);
  R = Eigen::Matrix3d::Identity();
  R(1, 2) = NAN;
  EXPECT_THROW(Quaternion::fromRotationMatrix(R), InputError);
}

TEST(Quaternion, FixedAxisEulerXYZ) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-M_PI, M_PI), ub(-M_PI / 2 + 1e-3, M_PI / 2 - 1e-3);
  for (int i = 0; i < kSamples; ++i) {
    const EulerXYZ e{u(rng), ub(rng), u(rng)};
    const Quaternion q = Quaternion::fromEulerXYZ(e);
    // R = Rz(gamma) Ry(beta) Rx(alpha), built independently from axis-angle matrices.
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(e.gamma, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(e.beta, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(e.alpha, Eigen::Vector3d::UnitX())).toRotationMatrix();
    EXPECT_LT(maxAbsDiff(q.toRotationMatrix(), R), 1e-15);
    const EulerXYZ back = q.toEulerXYZ();
    EXPECT_NEAR(back.alpha, e.alpha, 1e-12);
    EXPECT_NEAR(back.beta, e.beta, 1e-9);
    EXPECT_NEAR(back.gamma, e.gamma, 1e-12);
    // ViSP's vpRzyxVector(phi, theta, psi) is R = Rz(phi) Ry(theta) Rx(psi): the same convention.
    const vpRotationMatrix Rv(vpRzyxVector(e.gamma, e.beta, e.alpha));
    EXPECT_LT(maxAbsDiff(visp::toEigen(Rv), R), 1e-12);
  }
  // Gimbal lock: the rotation is still reproduced.
  for (double beta : {M_PI / 2, -M_PI / 2}) {
    const Quaternion q = Quaternion::fromEulerXYZ({0.3, beta, -0.7});
    EXPECT_LT(angularDistance(Quaternion::fromEulerXYZ(q.toEulerXYZ()), q), 1e-7);
  }
}

TEST(Pose, CompositionInverseAndAction) {
  std::mt19937_64 rng(4);
  for (int i = 0; i < kSamples; ++i) {
    const Pose aMb = test::randomPose(rng), bMc = test::randomPose(rng), cMd = test::randomPose(rng);
    const Eigen::Vector3d p = test::randomUnitVector(rng);
    EXPECT_LT(maxAbsDiff((aMb * bMc).matrix(), aMb.matrix() * bMc.matrix()), 4e-15);
    EXPECT_LT(maxAbsDiff(((aMb * bMc) * cMd).matrix(), (aMb * (bMc * cMd)).matrix()), 4e-15);
    EXPECT_LT(maxAbsDiff((aMb * aMb.inverse()).matrix(), Eigen::Matrix4d::Identity()), 4e-15);
    EXPECT_LT(maxAbsDiff(aMb.act(p), (aMb.matrix() * p.homogeneous()).head<3>()), 4e-15);
    EXPECT_LT(maxAbsDiff(aMb.inverse().act(aMb.act(p)), p), 4e-15);
  }
}

TEST(Pose, ScrewDisplacementFixesItsAxis) {
  const Eigen::Vector3d axis(0, 1, 0), point(0.3, -2.0, 0.625);
  const Pose D = Pose::screwDisplacement(axis, point, 1.234);
  EXPECT_LT(maxAbsDiff(D.act(point + 0.7 * axis), point + 0.7 * axis), 1e-15);
  EXPECT_NEAR(D.q.toAxisAngle().angle, 1.234, 1e-15);
}

TEST(Pose, RejectsBadInput) {
  EXPECT_THROW(Pose(Quaternion(1, 1, 0, 0), Eigen::Vector3d::Zero()), InputError);
  EXPECT_THROW(Pose(Quaternion::identity(), Eigen::Vector3d(0, INFINITY, 0)), InputError);
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  M(3, 0) = 0.1;
  EXPECT_THROW(Pose::fromMatrix(M), InputError);
}

TEST(VispBridge, AgreesWithVispConversions) {
  std::mt19937_64 rng(5);
  for (int i = 0; i < kSamples; ++i) {
    const Pose p = test::randomPose(rng);
    // Quaternion storage order: ViSP (x, y, z, w).
    const vpQuaternionVector qv = visp::toVisp(p.q);
    EXPECT_EQ(qv.x(), p.q.x);
    EXPECT_EQ(qv.w(), p.q.w);
    // Our matrix against ViSP's from the same quaternion.
    EXPECT_LT(maxAbsDiff(p.rotation(), visp::toEigen(vpRotationMatrix(qv))), 1e-12);
    // ViSP's quaternion from a matrix against our Shepperd.
    const vpRotationMatrix R = visp::toVispRotation(p.q);
    EXPECT_LT(qdiff(visp::fromVisp(vpQuaternionVector(R)), p.q), 1e-12);
    // Theta-u both ways.
    const vpThetaUVector tu(R);
    const Eigen::Vector3d r = p.q.toRotationVector();
    if (r.norm() < M_PI - 1e-3) {  // ViSP's theta-u extraction from a matrix degrades near pi
      EXPECT_LT(maxAbsDiff(Eigen::Vector3d(tu[0], tu[1], tu[2]), r), 1e-12);
    }
    EXPECT_LT(qdiff(visp::fromVisp(visp::toVispThetaU(p.q)), p.q), 1e-15);
    // Homogeneous matrices: product, inverse, point transfer.
    const Pose p2 = test::randomPose(rng);
    const vpHomogeneousMatrix M = visp::toVisp(p), M2 = visp::toVisp(p2);
    EXPECT_LT(maxAbsDiff(visp::toEigen(M * M2), (p * p2).matrix()), 1e-12);
    EXPECT_LT(maxAbsDiff(visp::toEigen(M.inverse()), p.inverse().matrix()), 1e-12);
    EXPECT_LT(distance(visp::fromVisp(M), p).rotation_rad, 1e-12);
    // Pose vectors (ViSP's YAML format).
    const vpPoseVector pv = visp::toVispPoseVector(p);
    const Pose back = visp::fromVisp(pv);
    EXPECT_LT(distance(back, p).rotation_rad, 1e-12);
    EXPECT_LT(distance(back, p).translation_m, 1e-15);
    EXPECT_LT(maxAbsDiff(visp::toEigen(vpHomogeneousMatrix(pv)), p.matrix()), 1e-12);
  }
}

TEST(VispBridge, CriticalAnglesAgreeWithVisp) {
  std::mt19937_64 rng(6);
  for (double angle : kCriticalAngles) {
    const Quaternion q = Quaternion::fromAxisAngle(test::randomUnitVector(rng), angle);
    const vpRotationMatrix Rv(visp::toVispThetaU(q));
    EXPECT_LT(maxAbsDiff(visp::toEigen(Rv), q.toRotationMatrix()), 1e-12) << "angle " << angle;
  }
}

TEST(VispBridge, RejectsNonRigidVispInput) {
  vpHomogeneousMatrix M;
  M[0][0] = 2.0;
  EXPECT_THROW(visp::fromVisp(M), InputError);
  EXPECT_THROW(visp::fromVisp(vpPoseVector(0, 0, NAN, 0, 0, 0)), InputError);
}
