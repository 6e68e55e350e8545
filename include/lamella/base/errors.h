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

  /// deal.II exceptions print several indented lines; users get one.
  std::string one_line(const dealii::ExceptionBase &exc);

  /// Collapses runs of white space (newlines included) into single blanks.
  std::string collapse_whitespace(const std::string &text);
} // namespace lamella
