#pragma once

// Shared by the verification programs: named checks that print PASS/FAIL
// with the measured value, a results folder for the CSV tables that doc/
// plots, and case selection from the command line.

// GCC 12 warns (-Wmaybe-uninitialized) inside deal.II's TableHandler, in
// std::variant's move constructor once inlined (a false positive, seen in
// some translation units only): silenced for this header alone.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <deal.II/base/convergence_table.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace lamella::testing
{
#ifdef LAMELLA_SOURCE_DIR
  /// The authors' benchmark meshes: $LAMELLA_SHARED_MESHES, else ../shared/meshes
  /// beside the checkout (as the benchmarks find them). "" if absent: the
  /// project's tests must not depend on them (/work/shared/meshes/README.md).
  inline std::string shared_mesh(const std::string &name)
  {
    const char       *env  = std::getenv("LAMELLA_SHARED_MESHES");
    const std::string file = (env ? std::string(env) : std::string(LAMELLA_SOURCE_DIR) + "/../shared/meshes") + "/" + name;
    if (std::filesystem::exists(file))
      return file;
    if (!env && std::filesystem::exists("/work/shared/meshes/" + name))
      return "/work/shared/meshes/" + name; // this machine type's copy
    std::cout << "SKIP " << name << ": " << file << " not found (set LAMELLA_SHARED_MESHES)\n";
    return "";
  }
#endif

  inline int &failures()
  {
    static int n = 0;
    return n;
  }

  inline void check(const std::string &name, bool ok, double value, const std::string &expected)
  {
    std::printf("%s %s: %.6g (expected %s)\n", ok ? "PASS" : "FAIL", name.c_str(), value,
                expected.c_str());
    if (!ok)
      ++failures();
  }

  inline std::string text(double x)
  {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.6g", x);
    return buffer;
  }

  /// A check whose measured value is best said in words.
  inline void check(const std::string &name, bool ok, const std::string &value)
  {
    std::printf("%s %s: %s\n", ok ? "PASS" : "FAIL", name.c_str(), value.c_str());
    std::fflush(stdout);
    if (!ok)
      ++failures();
  }

  /// A double as a parameter value, without loss.
  inline std::string number(double x)
  {
    std::ostringstream s;
    s.precision(17);
    s << x;
    return s.str();
  }

  /// Scene overrides plus those of a quiet run: no files, diagnostics only
  /// at the end, no progress line.
  inline std::vector<std::string> quiet(std::vector<std::string> overrides)
  {
    overrides.insert(overrides.end(), {"Output/Directory=", "Output/Diagnostics interval=0",
                                       "Output/Progress=false"});
    return overrides;
  }

  /// Where CSV results go: $LAMELLA_RESULTS_DIR, else ./results.
  inline std::string results_file(const std::string &name)
  {
    const char *env = std::getenv("LAMELLA_RESULTS_DIR");
    const std::string dir = env ? env : "results";
    std::filesystem::create_directories(dir);
    return dir + "/" + name;
  }

  /// Order between consecutive rows: log(e_k-1/e_k) / log(r_k/r_k-1) for a
  /// resolution r (cells per side, 1/h, steps per period).
  inline std::vector<double> orders(const std::vector<double> &r, const std::vector<double> &e)
  {
    std::vector<double> p(r.size(), NAN);
    for (unsigned int k = 1; k < r.size(); ++k)
      p[k] = std::log(e[k - 1] / e[k]) / std::log(r[k] / r[k - 1]);
    return p;
  }

  /// Prints a deal.II ConvergenceTable of (resolution, error) with the
  /// order against the resolution column, and writes the same as CSV.
  inline std::vector<double> convergence_table(const std::string &title, const std::string &csv,
                                               const std::string &h_name,
                                               const std::vector<double> &h,
                                               const std::vector<double> &error,
                                               const std::map<std::string, std::vector<double>> &extra = {},
                                               const std::string &value_name = "error")
  {
    dealii::ConvergenceTable table;
    for (unsigned int k = 0; k < h.size(); ++k)
      {
        table.add_value(h_name, h[k]);
        table.add_value(value_name, error[k]);
        for (const auto &[name, values] : extra)
          table.add_value(name, values[k]);
      }
    table.set_scientific(value_name, true);
    // Against a reference column this is log(e_old/e_new)/log(r_new/r_old).
    table.evaluate_convergence_rates(value_name, h_name, dealii::ConvergenceTable::reduction_rate_log2, 1);
    std::cout << "\n" << title << "\n";
    table.write_text(std::cout);
    const auto p = orders(h, error);
    std::ofstream out(results_file(csv));
    out << h_name << "," << value_name << ",order";
    for (const auto &[name, values] : extra)
      out << "," << name;
    out << "\n";
    for (unsigned int k = 0; k < h.size(); ++k)
      {
        out << h[k] << "," << error[k] << ",";
        if (k)
          out << p[k];
        for (const auto &[name, values] : extra)
          out << "," << values[k];
        out << "\n";
      }
    return p;
  }

  /// A run's film mass: the final relative drift (worst component) and,
  /// over every step, the largest mass correction a scheme made
  /// (StepReport::mass_fixup, relative, measured before it was applied).
  struct MassRecord
  {
    double       drift = 0, fixup = 0;
    unsigned int steps = 0;
  };

  /// Runs @p sim (a lamella::Simulation) to its end, watching every step.
  /// A scheme that conserves mass by its form puts back only round-off:
  /// the fixup is what shows it, the drift after the put-back does not.
  template <class Simulation>
  MassRecord run_watching_mass(Simulation &sim)
  {
    MassRecord record;
    sim.observe_steps([&record](const auto &state) {
      record.fixup = std::max(record.fixup, state.report.mass_fixup);
      ++record.steps;
    });
    record.drift = sim.run().final.mass_drift;
    return record;
  }

  /// Runs the cases named on the command line (all when none is named). A
  /// case that throws fails with the exception's message. --help lists the
  /// cases; anything that is no case (a misspelt CTest entry, an option)
  /// is refused with one line before any case runs, so it cannot pass by
  /// running nothing or run what was not asked for.
  inline int run_cases(int argc, char **argv,
                       const std::vector<std::pair<std::string, std::function<void()>>> &cases)
  {
    const std::string program = std::filesystem::path(argv[0]).filename().string();
    std::string       names;
    for (const auto &entry : cases)
      names += " " + entry.first;
    for (int k = 1; k < argc; ++k)
      if (std::string(argv[k]) == "--help" || std::string(argv[k]) == "-h")
        {
          std::cout << "usage: " << program << " [CASE ...]\n"
                    << "Runs the named cases, all when none is named; prints PASS or FAIL per "
                       "check and exits 1 if any fails.\ncases:"
                    << names << "\n";
          return 0;
        }
    for (int k = 1; k < argc; ++k)
      {
        bool known = false;
        for (const auto &entry : cases)
          known = known || entry.first == argv[k];
        if (!known)
          {
            const std::string arg = argv[k];
            std::cerr << program << ": error: "
                      << (arg.rfind("-", 0) == 0 ? "unknown option '" : "unknown case '") << arg
                      << "' (cases:" << names << "; see --help)" << std::endl;
            return 1;
          }
      }
    for (const auto &[name, body] : cases)
      {
        bool wanted = argc < 2;
        for (int k = 1; k < argc; ++k)
          wanted = wanted || name == argv[k];
        if (!wanted)
          continue;
        std::cout << "== " << name << std::endl;
        try
          {
            body();
          }
        catch (const std::exception &e)
          {
            std::cout << "FAIL " << name << ": unexpected exception: " << e.what() << "\n";
            ++failures();
          }
      }
    std::cout << (failures() ? "FAILED: " : "OK: ") << failures() << " failed check(s)\n";
    return failures() ? 1 : 0;
  }
} // namespace lamella::testing
#pragma GCC diagnostic pop
