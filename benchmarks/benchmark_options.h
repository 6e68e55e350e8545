// The command line of the benchmark programs. Each declares its options;
// --help prints them, and anything else the program would not act on (an
// unknown option, one without its value or with a bad one, a stray
// argument) is refused with one line before any work is done. CSV tables
// go only where the command line says: nothing is written into the
// tracked doc/data unless it is named (tools/run bench and long-run do).
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <set>
#include <string>
#include <vector>

namespace lamella::benchmarks
{
  class CommandLine
  {
  public:
    /// @p purpose: what the program measures, for --help.
    CommandLine(std::string program, std::string purpose)
      : program(std::move(program)), purpose(std::move(purpose))
    {}

    /// --name VALUE into @p target (its value before parse() is the default).
    void text(const std::string &name, const std::string &value, const std::string &help,
              std::string &target)
    {
      add(name, value, help, target.empty() ? "none" : target, [&target](const std::string &v) {
        target = v;
        return std::string();
      });
    }

    /// --csv-dir DIR, where the CSV @p tables go; without it none is written.
    void csv_dir(std::string &target, const std::string &tables)
    {
      text("--csv-dir", "DIR", "write " + tables + " into DIR (doc/data for the figures of doc/); "
           "without it they are printed only", target);
    }

    /// --csv FILE, where the CSV table of @p what goes; without it none is written.
    void csv(std::string &target, const std::string &what)
    {
      text("--csv", "FILE", "write " + what + " as CSV to FILE; without it it is printed only", target);
    }

    /// --source-dir DIR: lamella's source folder (its prm/ is read).
    void source_dir(std::string &target)
    {
      add("--source-dir", "DIR", "lamella's source folder, for its scenes and meshes", target,
          [&target](const std::string &v) {
            target = v;
            return std::filesystem::is_directory(v + "/prm") ? std::string()
                                                             : "'" + v + "' has no prm/ folder";
          });
    }

    /// --name N, a whole number >= @p minimum.
    void count(const std::string &name, const std::string &help, unsigned int &target,
               unsigned int minimum = 0)
    {
      add(name, "N", help, std::to_string(target), [&target, minimum](const std::string &v) {
        if (v.empty() || v.size() > 9 || v.find_first_not_of("0123456789") != std::string::npos ||
            std::stoul(v) < minimum)
          return "'" + v + "' is no whole number >= " + std::to_string(minimum);
        target = std::stoul(v);
        return std::string();
      });
    }

    /// --name WORD, repeatable, each one of @p allowed.
    void choices(const std::string &name, const std::string &help, const std::set<std::string> &allowed,
                 std::set<std::string> &target)
    {
      std::string list;
      for (const auto &a : allowed)
        list += (list.empty() ? "" : "|") + a;
      add(name, list, help + " (repeatable)", "none", [&target, allowed, list](const std::string &v) {
        if (!allowed.count(v))
          return "'" + v + "' is not one of " + list;
        target.insert(v);
        return std::string();
      });
    }

    /// Reads the arguments, before the program starts anything (MPI
    /// included); ends the program after --help (usage on stdout, exit 0)
    /// and after a refused argument (one line on stderr, exit 1).
    void parse(int argc, char **argv) const
    {
      if (const int exit_code = read(argc, argv); exit_code >= 0)
        std::exit(exit_code);
    }

  private:
    /// -1 to go on, else the exit code.
    int read(int argc, char **argv) const
    {
      for (int k = 1; k < argc; ++k)
        if (std::string(argv[k]) == "--help" || std::string(argv[k]) == "-h")
          {
            std::cout << "usage: " << program << " [OPTION VALUE ...]\n" << purpose << "\n";
            for (const auto &o : options)
              std::cout << "  " << o.name << " " << o.value << "\n      " << o.help << " (default: "
                        << o.shown_default << ")\n";
            std::cout << "  --help\n      this text\n";
            return 0;
          }
      for (int k = 1; k < argc; ++k)
        {
          const std::string arg = argv[k];
          const Option     *option = nullptr;
          for (const auto &o : options)
            if (o.name == arg)
              option = &o;
          if (!option)
            return refuse(arg.rfind("-", 0) == 0 ? "unknown option '" + arg + "'"
                                                 : "unexpected argument '" + arg + "'");
          // A missing value must not swallow the next option.
          if (k + 1 >= argc || argv[k + 1][0] == '-')
            return refuse(arg + " needs a value " + option->value);
          if (const std::string problem = option->set(argv[++k]); !problem.empty())
            return refuse(arg + ": " + problem);
        }
      return -1;
    }

    struct Option
    {
      std::string                                         name, value, help, shown_default;
      std::function<std::string(const std::string &)> set; ///< the problem, or empty
    };

    void add(const std::string &name, const std::string &value, const std::string &help,
             const std::string &shown_default, std::function<std::string(const std::string &)> set)
    {
      options.push_back({name, value, help, shown_default, std::move(set)});
    }

    int refuse(const std::string &problem) const
    {
      std::cerr << program << ": error: " << problem << " (see --help)\n";
      return 1;
    }

    std::string         program, purpose;
    std::vector<Option> options;
  };

  /// FOLDER/NAME opened for a CSV table, or, without a folder (no
  /// --csv-dir given), a closed stream: the table is printed only.
  inline std::ofstream csv_file(const std::string &folder, const std::string &name)
  {
    if (folder.empty())
      return std::ofstream();
    std::filesystem::create_directories(folder);
    return std::ofstream(folder + "/" + name);
  }
} // namespace lamella::benchmarks
