// SPDX-License-Identifier: GPL-2.0-or-later
#include "report/plot.h"

#include <cstdlib>
#include <iomanip>

#include "geometry/error.h"

namespace asv::app::report {

std::ofstream openOut(const std::string& file) {
  std::ofstream f(file);
  if (!f) throw InputError(file + ": cannot write");
  f << std::setprecision(17);
  return f;
}

bool runGnuplot(const std::string& script_file, const std::string& script, std::string& reason) {
  {
    std::ofstream f(script_file);
    if (!f || !(f << script)) {
      reason = "cannot write " + script_file;
      return false;
    }
  }
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    reason = "gnuplot not found (install gnuplot-nox); the CSV files hold the data";
    return false;
  }
  const std::string cmd = "gnuplot '" + script_file + "' 2>'" + script_file + ".log'";
  if (std::system(cmd.c_str()) != 0) {
    reason = "gnuplot failed, see " + script_file + ".log";
    return false;
  }
  return true;
}

std::string Plotter::plot(const std::string& name, const std::string& body) {
  std::string reason;
  const std::string script = "set terminal pngcairo size 1000,620 font ',11'\nset output '" + dir_ + "/" + name +
                             ".png'\nset datafile separator ','\nset key autotitle columnhead\nset grid\n" + body;
  if (runGnuplot(dir_ + "/" + name + ".gp", script, reason)) return "![" + name + "](" + name + ".png)";
  failures_ += name + ": " + reason + "\n";
  return "(plot not written: " + reason + ")";
}

std::string Plotter::failuresMarkdown() const {
  return failures_.empty() ? "" : "\nPlots not written:\n\n```\n" + failures_ + "```\n";
}

}  // namespace asv::app::report
