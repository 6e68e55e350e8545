#pragma once

#include <string>

namespace lamella
{
  /// Writes @p script, a gnuplot script that draws @p csv_file (a run's
  /// diagnostics.csv, found beside the script) against time: one panel per
  /// quantity the run measured (columns that are empty or zero throughout
  /// are left out), drifts and errors on log scales, and the others on one
  /// when they are positive and span two decades. `gnuplot diagnostics.gp`
  /// writes diagnostics.png beside it (another name with -e "out='FILE'").
  void write_diagnostics_script(const std::string &csv_file, const std::string &script);

  /// Runs gnuplot on @p script (which writes to the variable 'out') into
  /// @p png atomically (a temporary name, renamed when gnuplot succeeded).
  /// Returns "" on success, else one line saying why there is no chart
  /// (no gnuplot on PATH, gnuplot's own first complaint).
  std::string draw_chart(const std::string &script, const std::string &png);

  /// diagnostics.gp and diagnostics.png beside @p csv_file; "" or one line
  /// saying why there is no chart.
  std::string plot_diagnostics(const std::string &csv_file);
} // namespace lamella
