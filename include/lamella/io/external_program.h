#pragma once

#include <string>
#include <vector>

namespace lamella
{
  /// The full path of @p program as a shell would find it on PATH, or ""
  /// when there is none (lamella then says so in one line and goes on:
  /// plots and movies are extras of a run, not its result).
  std::string find_program(const std::string &program);

  /// How an external program ended.
  struct ProgramResult
  {
    bool        ok = false; ///< started and exited with status 0
    std::string problem;    ///< else one line: the status and its first line of output
  };

  /// Runs @p arguments (the first: the program's path) without a shell, so
  /// file names need no quoting, with stdin from /dev/null and stdout and
  /// stderr into @p log_file, which is removed afterwards.
  ProgramResult run_program(const std::vector<std::string> &arguments, const std::string &log_file);
} // namespace lamella
