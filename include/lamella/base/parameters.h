#pragma once

#include <deal.II/base/function_parser.h>
#include <deal.II/base/parameter_handler.h>

#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace lamella
{
  /// The scene's parameter file: a deal.II ParameterHandler plus what is
  /// needed to blame a value on the place it came from (file and line, or a
  /// command-line override), so every input error is one precise line.
  class Parameters
  {
  public:
    explicit Parameters(dealii::ParameterHandler &handler);

    /// Reads @p file (strictly: unknown entries are errors), then applies
    /// overrides of the form "Section/Sub/Entry=value".
    void parse(const std::string &file, const std::vector<std::string> &overrides);

    /// The same from the text of a parameter file that was called
    /// @p file_name (a checkpoint's copy: the file itself may have changed).
    void parse_text(const std::string &file_name, const std::string &text,
                    const std::vector<std::string> &overrides);

    void enter(const std::string &subsection);
    void leave();

    std::string  get(const std::string &entry) const;
    double       get_double(const std::string &entry) const;
    long         get_integer(const std::string &entry) const;
    bool         get_bool(const std::string &entry) const;
    /// A double that must be > 0.
    double       get_positive(const std::string &entry) const;
    std::vector<std::string> get_list(const std::string &entry) const;

    /// Throws InputError "FILE:LINE: Section/Entry = 'value': PROBLEM".
    [[noreturn]] void fail(const std::string &entry, const std::string &problem) const;

    /// "FILE:LINE: Section/Entry = 'value'", the start of fail()'s message,
    /// for a problem found later (when a field is first evaluated).
    std::string describe(const std::string &entry) const;

    /// Where the current value of @p entry in the current section was set.
    std::string origin(const std::string &entry) const;

    /// A path relative to the working directory, else to the .prm's folder.
    std::string resolve_path(const std::string &path) const;

    const std::string &file_name() const { return file; }
    /// The parameter file as it was read, and the overrides applied after.
    const std::string              &file_text() const { return text; }
    const std::vector<std::string> &override_list() const { return overrides; }
    dealii::ParameterHandler &handler() { return prm; }

    /// An expression entry as parse_expression() read it, kept so that the
    /// field can be checked for finite values once the mesh exists.
    struct Expression
    {
      std::string                   origin; ///< describe(entry)
      std::string                   text;
      std::map<std::string, double> constants;
      unsigned int                  n_components = 1;
    };
    void record_expression(Expression expression);
    const std::vector<Expression> &expressions() const { return parsed_expressions; }

  private:
    std::string path_of(const std::string &entry) const;
    void        apply_overrides();

    dealii::ParameterHandler &prm;
    std::string               file, text;
    std::vector<std::string>  overrides;
    std::vector<std::string>  section;
    std::set<std::string>     overridden;
    std::vector<Expression>   parsed_expressions;
  };

  /// Enters a subsection for the lifetime of the guard.
  class Subsection
  {
  public:
    Subsection(Parameters &p, const std::string &name) : p(p) { p.enter(name); }
    ~Subsection() { p.leave(); }
    Subsection(const Subsection &) = delete;
    Subsection &operator=(const Subsection &) = delete;

  private:
    Parameters &p;
  };

  /// Sets one "Section/Sub/Entry=value" in @p prm, as -s does, and returns
  /// the entry's path "Section/Sub/Entry". A malformed text, an unknown
  /// entry or a value against the entry's pattern throws InputError
  /// "@p source: PROBLEM" (@p source names the flag that gave @p text).
  std::string set_entry(dealii::ParameterHandler &prm, const std::string &text,
                        const std::string &source);

  /// Parses "a=1, b=2.5" into named constants for muParser expressions.
  std::map<std::string, double> parse_constants(Parameters &p, const std::string &entry);

  /// A muParser expression of x, y, z (m) and t (s) from entry @p entry of
  /// the current section (components separated by ';'); errors name the
  /// entry. It is recorded in @p p for the finiteness check of every
  /// expression (app/input_checks.h).
  std::unique_ptr<dealii::FunctionParser<3>>
  parse_expression(Parameters &p, const std::string &entry,
                   const std::map<std::string, double> &constants,
                   unsigned int n_components = 1);

  /// True if every ';'-separated component of the entry is the literal 0
  /// (lets a stage skip evaluating a field that is identically zero).
  bool is_zero_expression(const std::string &text);
} // namespace lamella
