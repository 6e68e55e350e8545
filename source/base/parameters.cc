#include <deal.II/base/utilities.h>
#include <deal.II/lac/vector.h>

#include <lamella/base/errors.h>
#include <lamella/base/parameters.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>

namespace lamella
{
  namespace
  {
    std::string trim(const std::string &s)
    {
      return dealii::Utilities::trim(s);
    }

    std::string join(const std::vector<std::string> &parts)
    {
      std::string out;
      for (const auto &p : parts)
        out += (out.empty() ? "" : "/") + p;
      return out;
    }

    /// Entries an older lamella had elsewhere: old path -> where it is now.
    /// deal.II only says "No entry with name <Gravity>"; a scene written
    /// for an earlier version is told where the entry went.
    const std::map<std::string, std::string> moved_entries = {
      {"Film flow/Gravity", "Physics/Gravity"}, // when normal motion came (it reads gravity too)
    };

    /// "Film flow/Gravity is now Physics/Gravity: ..." or "" if @p path
    /// did not move.
    std::string moved(const std::string &path)
    {
      const auto it = moved_entries.find(path);
      if (it == moved_entries.end())
        return "";
      return "this entry is now " + it->second + " (it moved in an earlier version of lamella): set it there";
    }

    /// The subsections open before line @p line of a parameter file's text,
    /// as ParameterHandler reads them.
    std::vector<std::string> sections_before(const std::string &text, unsigned int line)
    {
      std::istringstream       in(text);
      std::vector<std::string> open;
      std::string              row;
      for (unsigned int number = 1; number < line && std::getline(in, row); ++number)
        {
          row = trim(row.substr(0, row.find('#')));
          if (row.rfind("subsection ", 0) == 0)
            open.push_back(collapse_whitespace(row.substr(11)));
          else if (row == "end" && !open.empty())
            open.pop_back();
        }
      return open;
    }

    /// Line @p line of @p text, without its comment.
    std::string line_of(const std::string &text, unsigned int line)
    {
      std::istringstream in(text);
      std::string        row;
      for (unsigned int number = 1; number <= line && std::getline(in, row); ++number)
        ;
      return trim(row.substr(0, row.find('#')));
    }
  } // namespace

  Parameters::Parameters(dealii::ParameterHandler &handler) : prm(handler) {}

  void Parameters::parse(const std::string &file_name,
                         const std::vector<std::string> &overrides)
  {
    std::ifstream in(file_name);
    if (!in.good())
      throw InputError(file_name + ": cannot open the parameter file");
    std::ostringstream contents;
    contents << in.rdbuf();
    parse_text(file_name, contents.str(), overrides);
  }

  void Parameters::parse_text(const std::string &file_name, const std::string &file_text,
                              const std::vector<std::string> &override_list)
  {
    file      = file_name;
    text      = file_text;
    overrides = override_list;
    try
      {
        std::istringstream in(text);
        prm.parse_input(in, file, "", /*skip_undefined=*/false);
      }
    catch (const dealii::ExceptionBase &exc)
      {
        // deal.II says "Line <9> of file <a.prm>: ..."; say "a.prm:9: ...".
        static const std::regex where("^Line <([0-9]+)> of file <[^>]*>: ");
        static const std::regex undeclared("^Line <([0-9]+)> of file <[^>]*>: No entry with name <([^>]*)>");
        const std::string       message = one_line(exc);
        std::smatch             m;
        if (std::regex_search(message, m, undeclared))
          {
            const unsigned int line = std::stoul(m[1]);
            const std::string  path = join(sections_before(text, line)) + "/" + std::string(m[2]);
            if (const std::string note = moved(path); !note.empty())
              {
                const std::string row   = line_of(text, line);
                const auto        eq    = row.find('=');
                const std::string value = eq == std::string::npos ? "" : trim(row.substr(eq + 1));
                throw InputError(file + ":" + std::to_string(line) + ": " + path + " = '" + value + "': " + note);
              }
          }
        throw InputError(std::regex_replace(message, where, file + ":$1: "));
      }
    apply_overrides();
  }

  void Parameters::apply_overrides()
  {
    for (const auto &text : overrides)
      overridden.insert(set_entry(prm, text, "override -s '" + text + "'"));
  }

  std::string set_entry(dealii::ParameterHandler &prm, const std::string &text,
                        const std::string &source)
  {
    const auto eq = text.find('=');
    if (eq == std::string::npos)
      throw InputError(source + ": expected 'Section/Entry=value'");
    const std::string value = trim(text.substr(eq + 1));
    std::vector<std::string> path =
      dealii::Utilities::split_string_list(text.substr(0, eq), '/');
    if (path.empty() || path.back().empty())
      throw InputError(source + ": no entry name");
    const std::string entry = path.back();
    path.pop_back();
    unsigned entered = 0;
    try
      {
        for (const auto &s : path)
          {
            prm.enter_subsection(s);
            ++entered;
          }
        prm.set(entry, value);
      }
    catch (const dealii::ExceptionBase &exc)
      {
        for (; entered > 0; --entered)
          prm.leave_subsection();
        const std::string where = join(path) + "/" + entry;
        if (const std::string note = moved(where); !note.empty())
          throw InputError(source + ": " + where + ": " + note);
        throw InputError(source + ": " + one_line(exc));
      }
    for (; entered > 0; --entered)
      prm.leave_subsection();
    return join(path) + "/" + entry;
  }

  void Parameters::enter(const std::string &subsection)
  {
    prm.enter_subsection(subsection);
    section.push_back(subsection);
  }

  void Parameters::leave()
  {
    prm.leave_subsection();
    section.pop_back();
  }

  std::string Parameters::path_of(const std::string &entry) const
  {
    return join(section) + (section.empty() ? "" : "/") + entry;
  }

  std::string Parameters::origin(const std::string &entry) const
  {
    const std::string path = path_of(entry);
    if (overridden.count(path))
      return "command line (-s '" + path + "=...')";

    // Walk the file as ParameterHandler does: subsection/end/set; the last
    // assignment wins.
    std::istringstream       in(text);
    std::vector<std::string> open;
    std::string              line;
    unsigned                 number = 0, found = 0;
    while (std::getline(in, line))
      {
        ++number;
        line = trim(line.substr(0, line.find('#')));
        if (line.rfind("subsection ", 0) == 0)
          open.push_back(collapse_whitespace(line.substr(11)));
        else if (line == "end" && !open.empty())
          open.pop_back();
        else if (line.rfind("set ", 0) == 0 && open == section)
          {
            const auto eq = line.find('=');
            if (eq != std::string::npos &&
                collapse_whitespace(line.substr(4, eq - 4)) == entry)
              found = number;
          }
      }
    return found ? file + ":" + std::to_string(found)
                 : file + " (default value)";
  }

  std::string Parameters::describe(const std::string &entry) const
  {
    return origin(entry) + ": " + path_of(entry) + " = '" + prm.get(entry) + "'";
  }

  void Parameters::fail(const std::string &entry, const std::string &problem) const
  {
    throw InputError(describe(entry) + ": " + problem);
  }

  void Parameters::record_expression(Expression expression)
  {
    parsed_expressions.push_back(std::move(expression));
  }

  std::string Parameters::get(const std::string &entry) const
  {
    return prm.get(entry);
  }

  double Parameters::get_double(const std::string &entry) const
  {
    return prm.get_double(entry);
  }

  long Parameters::get_integer(const std::string &entry) const
  {
    return prm.get_integer(entry);
  }

  bool Parameters::get_bool(const std::string &entry) const
  {
    return prm.get_bool(entry);
  }

  double Parameters::get_positive(const std::string &entry) const
  {
    const double v = prm.get_double(entry);
    if (!(v > 0))
      fail(entry, "must be positive");
    return v;
  }

  std::vector<std::string> Parameters::get_list(const std::string &entry) const
  {
    return dealii::Utilities::split_string_list(prm.get(entry), ',');
  }

  std::string Parameters::resolve_path(const std::string &path) const
  {
    namespace fs = std::filesystem;
    if (path.empty() || fs::path(path).is_absolute() || fs::exists(path))
      return path;
    const fs::path beside = fs::path(file).parent_path() / path;
    return fs::exists(beside) ? beside.string() : path;
  }

  std::map<std::string, double> parse_constants(Parameters &p, const std::string &entry)
  {
    std::map<std::string, double> constants;
    for (const auto &item : p.get_list(entry))
      {
        const auto eq = item.find('=');
        if (eq == std::string::npos)
          p.fail(entry, "expected 'name=value' pairs, got '" + item + "'");
        const std::string name = trim(item.substr(0, eq));
        // muParser throws its own exception type (no std::exception) for a
        // name it cannot define: checked here, as it would define it.
        const bool identifier =
          !name.empty() && (std::isalpha(static_cast<unsigned char>(name[0])) || name[0] == '_') &&
          std::all_of(name.begin(), name.end(),
                      [](unsigned char c) { return std::isalnum(c) || c == '_'; });
        if (!identifier)
          p.fail(entry, "'" + name + "' is no name for a constant (letters, digits and '_', "
                        "starting with a letter)");
        try
          {
            constants[name] = std::stod(item.substr(eq + 1));
          }
        catch (const std::exception &)
          {
            p.fail(entry, "the value of '" + name + "' is not a number");
          }
        if (!std::isfinite(constants[name]))
          p.fail(entry, "the value of '" + name + "' is not finite");
      }
    return constants;
  }

  bool is_zero_expression(const std::string &text)
  {
    for (const auto &part : dealii::Utilities::split_string_list(text, ';'))
      if (part != "0")
        return false;
    return true;
  }

  std::unique_ptr<dealii::FunctionParser<3>>
  parse_expression(Parameters &p, const std::string &entry,
                   const std::map<std::string, double> &constants,
                   unsigned int n_components)
  {
    if (dealii::Utilities::split_string_list(p.get(entry), ';').size() != n_components)
      p.fail(entry, "expected " + std::to_string(n_components) +
                      " expression(s) separated by ';'");
    auto f = std::make_unique<dealii::FunctionParser<3>>(n_components);
    std::map<std::string, double> all = constants;
    all.emplace("pi", dealii::numbers::PI);
    // deal.II echoes muParser's complaint to std::cerr over several lines;
    // the error below says it once.
    std::ostringstream muted;
    struct Restore
    {
      std::streambuf *old;
      ~Restore() { std::cerr.rdbuf(old); }
    } restore{std::cerr.rdbuf(muted.rdbuf())};
    try
      {
        f->initialize("x,y,z,t", p.get(entry), all, /*time_dependent=*/true);
        // muParser reports unknown names only on first evaluation.
        dealii::Vector<double> probe(n_components);
        f->vector_value(dealii::Point<3>(), probe);
      }
    catch (const dealii::ExceptionBase &exc)
      {
        p.fail(entry, "cannot evaluate the expression: " + one_line(exc));
      }
    catch (const std::exception &exc)
      {
        p.fail(entry, std::string("cannot evaluate the expression: ") + exc.what());
      }
    catch (...)
      {
        // muParser's own exceptions (mu::ParserError) are no std::exception.
        p.fail(entry, "cannot evaluate the expression");
      }
    p.record_expression({p.describe(entry), p.get(entry), all, n_components});
    return f;
  }
} // namespace lamella
