// SPDX-License-Identifier: GPL-2.0-or-later
// The realistic scene's inputs (vision/scene.h): its options checked field by field, and its
// background photographs loaded. Apart from the renderer (scene.cpp), which is the loop's hot path
// and built with its own optimisation flags.
#include <cmath>
#include <exception>
#include <sstream>
#include <string>
#include <visp3/io/vpImageIo.h>

#include "geometry/error.h"
#include "vision/scene.h"

namespace asv {

void checkSceneOptions(const SceneOptions& o) {
  const auto bad = [](const std::string& field, const std::string& expected, double got) {
    // 600, -1, 1.0000001, 1e-09, nan: to 15 significant digits, not to_string's six decimals
    // (1.0000001 would read "1" at the stream's default six digits).
    std::ostringstream value;
    value.precision(15);
    value << got;
    throw InputError("scene: " + field + " must be " + expected + ", got " + value.str());
  };
  if (!(o.texel_m > 0) || !std::isfinite(o.texel_m)) bad("texel size", "a length > 0 (m)", o.texel_m);
  if (o.mosaic_cols < 1) bad("mosaic_cols", ">= 1", o.mosaic_cols);
  if (!o.mosaic_offset_m.allFinite()) throw InputError("scene: the mosaic offset must be finite");
  if (!std::isfinite(o.gradient_per_m) || std::abs(o.gradient_per_m) > 100) bad("gradient_per_m", "finite, |value| <= 100 per m", o.gradient_per_m);
  if (!std::isfinite(o.gradient_direction_rad)) bad("gradient direction", "finite", o.gradient_direction_rad);
  if (!(o.vignetting >= 0 && o.vignetting <= 1)) bad("vignetting", "in [0, 1]", o.vignetting);
  if (!(o.exposure_amplitude >= 0 && o.exposure_amplitude < 1)) bad("exposure_amplitude", "in [0, 1)", o.exposure_amplitude);
  if (!(o.exposure_period_s > 0) || !std::isfinite(o.exposure_period_s)) bad("exposure_period_s", "a time > 0 (s)", o.exposure_period_s);
  for (std::size_t k = 0; k < o.photos.size(); ++k) {
    if (o.photos[k].getSize() == 0) throw InputError("scene: background photo " + std::to_string(k + 1) + " is empty");
    if (o.photos[k].getWidth() != o.photos[0].getWidth() || o.photos[k].getHeight() != o.photos[0].getHeight()) {
      throw InputError("scene: background photo " + std::to_string(k + 1) + " is " + std::to_string(o.photos[k].getWidth()) + "x" +
                       std::to_string(o.photos[k].getHeight()) + ", the first is " + std::to_string(o.photos[0].getWidth()) + "x" +
                       std::to_string(o.photos[0].getHeight()) + ": the mosaic needs photos of one size");
    }
  }
  for (std::size_t k = 0; k < o.distractors.size(); ++k) {
    const SceneTag& t = o.distractors[k];
    const std::string name = "distractor " + std::to_string(k + 1);
    if (t.id < 0 || t.id > 586) bad(name + " id", "a tag36h11 id 0..586", t.id);
    if (!(t.size_m > 0) || !std::isfinite(t.size_m)) bad(name + " size_m", "a length > 0 (m)", t.size_m);
    if (!t.centre_m.allFinite() || !std::isfinite(t.yaw_rad)) throw InputError("scene: " + name + ": centre and yaw must be finite");
  }
}

std::vector<vpImage<unsigned char>> loadScenePhotos(const std::vector<std::string>& files) {
  std::vector<vpImage<unsigned char>> photos;
  for (const std::string& f : files) {
    vpImage<unsigned char> I;
    try {
      vpImageIo::read(I, f);
    } catch (const std::exception& e) {
      throw InputError("scene: background photo '" + f + "' cannot be read (" + e.what() + ")");
    }
    if (I.getSize() == 0) throw InputError("scene: background photo '" + f + "' is missing or empty");
    photos.push_back(I);
  }
  return photos;
}

}  // namespace asv
