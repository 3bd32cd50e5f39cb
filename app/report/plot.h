// SPDX-License-Identifier: GPL-2.0-or-later
// Output files of the reports: checked file opening and one gnuplot helper for every plot.
#pragma once

#include <fstream>
#include <string>

namespace asv::app::report {

/// `file` opened for writing with 17 significant digits; throws asv::InputError naming it.
std::ofstream openOut(const std::string& file);

/// Runs gnuplot on `script` (written to `script_file`); returns false, with a reason, if gnuplot is
/// missing or fails. Plots are a convenience: the CSV/JSON beside them hold the figures.
bool runGnuplot(const std::string& script_file, const std::string& script, std::string& reason);

/// PNG plots of one report directory. A plot that cannot be drawn is noted, never fatal.
class Plotter {
 public:
  explicit Plotter(std::string dir) : dir_(std::move(dir)) {}
  /// Draws DIR/NAME.png from the gnuplot commands `body` (CSV input, column headers as titles);
  /// returns the markdown that shows it, or a note saying why it is missing.
  std::string plot(const std::string& name, const std::string& body);
  /// "Plots not written" and the reasons, for the end of a markdown report; "" when all were.
  std::string failuresMarkdown() const;

 private:
  std::string dir_;
  std::string failures_;
};

}  // namespace asv::app::report
