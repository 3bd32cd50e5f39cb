// SPDX-License-Identifier: GPL-2.0-or-later
// Target detection in gray images. Pixel convention: ViSP's, the centre of the top-left pixel at
// (0, 0); OpenCV's chessboard corners use the same convention. AprilTag corners from the detector
// sit about (+0.5, +0.5) px off the true projection in that convention (docs/conventions.md, Units); with
// `shift_half_pixel` they are moved back by (-0.5, -0.5).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>
#include <visp3/core/vpImage.h>

#include "vision/pixel_mask.h"
#include "vision/target.h"

namespace asv {

struct TagDetection {
  int id = -1;
  std::vector<Eigen::Vector2d> corners;  ///< 4 corners in the order of getTagsPoints3D
  std::vector<Eigen::Vector3d> object;   ///< the same corners in the tag frame (m)
};

/// OpenCV findChessboardCorners + cornerSubPix (11x11 window, 30 iterations or 0.1 px), as ViSP's
/// tutorials do. Returns false if the board is not found (all inner corners).
/// Which OpenCV chessboard detector: findChessboardCorners + cornerSubPix (half-size 11, OpenCV's
/// sample), or the sector-based findChessboardCornersSB (CALIB_CB_ACCURACY; the classic detector
/// where it finds nothing) refined by cornerSubPix with a window scaled to the board's squares in
/// the image (a third of the shortest side). The second's order on a symmetric board may come out
/// turned by 180 deg: callers that pair images must check it (servo/stereo_images.h).
enum class ChessboardCorners { Classic, SectorBased };
/// "classic" | "sb"; throws asv::InputError otherwise.
ChessboardCorners parseChessboardCorners(const std::string& name);

bool detectChessboard(const vpImage<unsigned char>& image, const TargetSpec& spec, std::vector<Eigen::Vector2d>& corners,
                      ChessboardCorners method = ChessboardCorners::Classic);

/// AprilTag 36h11 detection (vpDetectorAprilTag). Keep one detector per image stream: building the
/// family's decode tables costs far more than detecting. Tags with a corner within 3 px of the
/// image's (or the region's) edge are dropped: a tag cut by the edge can decode with a corner moved
/// onto the edge, several px off (measured up to 7 px).
class AprilTagDetector {
 public:
  /// quad_sigma: Gaussian blur (px) of the image the quads are segmented in (corners are still
  /// refined on the original). 0.8 makes noisy images several times faster (measured at sigma 2
  /// gray levels, 640x480, decimate 2: 8.9 -> 2.2 ms) and clean ones slower (0.55 -> 1.3 ms).
  AprilTagDetector(const TargetSpec& spec, bool shift_half_pixel = true, double decimate = 1.0, double quad_sigma = 0.0);
  ~AprilTagDetector();
  AprilTagDetector(const AprilTagDetector&) = delete;
  AprilTagDetector& operator=(const AprilTagDetector&) = delete;
  std::vector<TagDetection> detect(const vpImage<unsigned char>& image);
  /// The quad decimation of the following detections (>= 1; corners are still refined at full resolution).
  void setDecimate(double decimate);
  /// Detection in the region [x0, x1) x [y0, y1) only (clamped to the image; its origin moved down
  /// to a multiple of 8 px so the detector's grid matches the whole image's); corners in image pixels.
  std::vector<TagDetection> detect(const vpImage<unsigned char>& image, int x0, int y0, int x1, int y1);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Adds to `mask` the full-resolution pixels libapriltag (as vpDetectorAprilTag runs it) reads
/// about a tag36h11 quad whose refined corners (ViSP's pixel convention, cyclic order) lie within
/// `slack_px` of `corners`, at integer quad decimation `dec`: a band along each edge wide enough for
/// the edge refinement (2 dec + 4 px plus the slack: it reads dec + 3 px either side of the
/// unrefined edge, which lies within dec + 1 px of the refined one), and a block about each centre of the 10 x 10 cells the
/// decoder samples (the data bits, the black border and the white one). The quads themselves are
/// segmented on the decimated grid (PixelMask::addGrid from the region's origin). False for a
/// degenerate quad (an edge under 1 px, a corner at infinity).
bool addAprilTagReads(PixelMask& mask, const std::vector<Eigen::Vector2d>& corners, int dec, double slack_px);

/// The AprilGrid tags among `detections`: each one's four corners on the grid (`object`, see
/// aprilGridTagCorners) and in the image (`pixels`), appended in ViSP's corner order. Detections
/// outside the grid are skipped. Returns the number of grid tags found.
int aprilGridCorrespondences(const TargetSpec& grid, const std::vector<TagDetection>& detections, std::vector<Eigen::Vector3d>& object,
                             std::vector<Eigen::Vector2d>& pixels);

}  // namespace asv
