// Command line of the benchmark programs that take a source folder, a CSV
// folder and a step count.
#pragma once

#include <iostream>
#include <string>

namespace lamella::benchmarks
{
  struct Options
  {
    std::string  source_dir = ".", csv_dir = "doc/data";
    unsigned int steps      = 0;
  };

  /// Reads --source-dir, --csv-dir and --steps over @p options' defaults;
  /// false (after a usage line naming @p program) on anything else.
  inline bool parse_options(int argc, char **argv, const std::string &program, Options &options)
  {
    bool ok = argc % 2 == 1; // every option has its value
    for (int k = 1; ok && k + 1 < argc; k += 2)
      {
        const std::string arg = argv[k], value = argv[k + 1];
        if (arg == "--source-dir")
          options.source_dir = value;
        else if (arg == "--csv-dir")
          options.csv_dir = value;
        else if (arg == "--steps" && !value.empty() && value.find_first_not_of("0123456789") == std::string::npos)
          options.steps = std::stoul(value);
        else
          ok = false;
      }
    if (!ok)
      std::cerr << "usage: " << program << " [--source-dir DIR] [--csv-dir DIR] [--steps N]\n";
    return ok;
  }
} // namespace lamella::benchmarks
