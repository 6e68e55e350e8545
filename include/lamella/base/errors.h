#pragma once

#include <deal.II/base/exceptions.h>

#include <stdexcept>
#include <string>

namespace lamella
{
  /// Bad input: a parameter file, an entry, a mesh. The message is one line
  /// that names the file, entry and problem; the executable exits with 1.
  class InputError : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /// A run that went numerically wrong: the message names the stage, the
  /// step and what went non-finite or grew without bound; exit code 3.
  class NumericalBreakdown : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /// Evaporation thinned the film to zero somewhere: the model has no
  /// holes or rupture, so the run stops there (not a numerical failure);
  /// exit code 4.
  class FilmEvaporated : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /// A file of the run's output could not be written (full disk, no
  /// permission, a folder removed): one line naming the file and the
  /// system's reason; exit code 1. What was complete before stays intact.
  class OutputError : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /// SIGINT or SIGTERM stopped the run after a step; exit code 128 + signal.
  class RunInterrupted : public std::runtime_error
  {
  public:
    RunInterrupted(const std::string &what, int signal_number)
      : std::runtime_error(what), signal(signal_number)
    {}
    int signal;
  };

  /// deal.II exceptions print several indented lines; users get one.
  std::string one_line(const dealii::ExceptionBase &exc);

  /// Collapses runs of white space (newlines included) into single blanks.
  std::string collapse_whitespace(const std::string &text);
} // namespace lamella
