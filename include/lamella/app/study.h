#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace lamella
{
  /// One `--study 'Section/Entry=v1;v2;...'` flag: an entry and the value it
  /// takes in each run of a convergence study.
  struct StudyEntry
  {
    std::string              flag;   ///< the argument as given, for messages
    std::string              entry;  ///< "Section/Entry"
    std::vector<std::string> values; ///< one per run
  };

  /// Splits a --study argument; throws InputError naming it when it has no
  /// '=', fewer than two values, or a value that is not a number (or a
  /// comma-separated list of numbers, as "16, 16" for Subdivisions).
  StudyEntry parse_study_flag(const std::string &flag);

  /// A convergence study: runs @p scene (with the -s @p overrides) once per
  /// value set, the entries of @p entries varying together, each run into
  /// Output/Directory/study/run-K. Prints a progress line per run and then
  /// deal.II's ConvergenceTable of the final RMS error against the scene's
  /// analytic solution, with observed orders and the wall time per run, to
  /// @p out; writes it as study/convergence.csv, with study/convergence.gp,
  /// a gnuplot script of the error against wall time.
  ///
  /// Everything that can be checked before the first run is (unknown
  /// entries, values against their patterns, counts that differ, a scene
  /// without an analytic solution): InputError. A run that fails rethrows
  /// its error (InputError, NumericalBreakdown, ...) prefixed with the run
  /// and its values.
  void run_study(const std::string &scene, const std::vector<std::string> &overrides,
                 const std::vector<StudyEntry> &entries, std::ostream &out);
} // namespace lamella
