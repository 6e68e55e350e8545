#include <deal.II/base/convergence_table.h>
#include <deal.II/base/utilities.h>

#include <lamella/app/simulation.h>
#include <lamella/app/study.h>
#include <lamella/base/errors.h>
#include <lamella/base/parameters.h>
#include <lamella/io/atomic_file.h>
#include <lamella/io/diagnostics_plot.h>
#include <lamella/io/external_program.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <ostream>

namespace lamella
{
  namespace
  {
    const std::string error_key = "RMS error [nm]";
    const std::string wall_key  = "wall [s]";

    bool is_number(const std::string &text)
    {
      std::size_t used = 0;
      try
        {
          const double v = std::stod(text, &used);
          return used == text.size() && std::isfinite(v);
        }
      catch (const std::exception &)
        {
          return false;
        }
    }

    /// The table as deal.II prints it, plus the same columns as CSV (the
    /// columns are protected in TableHandler).
    class StudyTable : public dealii::ConvergenceTable
    {
    public:
      void write_csv(std::ostream &csv) const
      {
        std::vector<std::string> keys;
        get_selected_columns(keys);
        for (unsigned int c = 0; c < keys.size(); ++c)
          csv << (c ? "," : "") << csv_name(keys[c]);
        csv << '\n';
        for (unsigned int r = 0; r < n_rows(); ++r)
          {
            for (unsigned int c = 0; c < keys.size(); ++c)
              {
                const auto &entry = columns.at(keys[c]).entries[r];
                entry.cache_string(true, 8);
                // The first row's order is "-"; CSV readers want it empty.
                const std::string cell = entry.get_cached_string();
                csv << (c ? "," : "") << (cell == "-" ? "" : quoted(cell));
              }
            csv << '\n';
          }
      }

    private:
      /// deal.II names a rate column "KEY...red.rate.log2"; the CSV says "order".
      static std::string csv_name(const std::string &key)
      {
        return key.find(error_key) == 0 && key != error_key ? "order" : quoted(key);
      }

      /// A list value such as "16, 16" stays one CSV cell.
      static std::string quoted(const std::string &cell)
      {
        return cell.find(',') == std::string::npos ? cell : '"' + cell + '"';
      }
    };

    /// What decides the observed order: the mesh (error ~ h^p with
    /// h ~ vertices^(-1/2) on a surface) when any mesh entry varies, else
    /// the time step (error ~ dt^p, dt ~ 1/steps).
    struct OrderReference
    {
      std::string column;      ///< empty: no order is meaningful
      unsigned int dimension = 0;
      std::string  meaning;
    };

    OrderReference order_reference(const std::vector<std::string> &paths)
    {
      for (const auto &path : paths)
        if (path.rfind("Mesh/", 0) == 0)
          return {"vertices", 2, "order p of error ~ h^p, h ~ vertices^(-1/2) (a mesh entry varies)"};
      for (const auto &path : paths)
        if (path == "Simulation/Time step")
          return {"steps", 1, "order p of error ~ dt^p (the time step varies, the mesh does not)"};
      return {"", 0, "none: the varied entries change neither the mesh nor the time step"};
    }

    /// Writes the chart script beside the CSV: log-log error against wall
    /// time, one labelled point per run. It finds the CSV through its own
    /// path (ARG0), so `gnuplot DIR/convergence.gp` works from anywhere.
    void write_chart(const std::string &file, std::string title, unsigned int error_column,
                     unsigned int wall_column, unsigned int run_column)
    {
      // gnuplot's single-quoted strings escape ' as ''.
      for (std::size_t q = title.find('\''); q != std::string::npos; q = title.find('\'', q + 2))
        title.insert(q, 1, '\'');
      AtomicFile gp(file);
      gp.stream()
        << "# Error against cost of a lamella convergence study (lamella --study).\n"
        << "# Render: gnuplot " << std::filesystem::path(file).filename().string()
        << "  -> convergence.png beside it.\n"
        << "here = ARG0[1:strlen(ARG0) - strlen('convergence.gp')]\n"
        << "set datafile separator ','\n"
        << "set terminal pngcairo size 800,600\n"
        << "if (!exists('out')) out = here.'convergence.png'\n"
        << "set output out\n"
        << "set logscale xy\n"
        << "set xlabel 'wall time per run [s]'\n"
        << "set ylabel 'final RMS error against the analytic solution [nm]'\n"
        << "set title '" << title << "' noenhanced\n"
        << "set grid\n"
        << "# Room for the run labels.\n"
        << "set offsets graph 0.05, graph 0.25, graph 0.1, graph 0.1\n"
        << "set key off\n"
        << "plot here.'convergence.csv' skip 1 using " << wall_column << ':' << error_column
        << " with linespoints pointtype 7, \\\n"
        << "     '' skip 1 using " << wall_column << ':' << error_column << ":(sprintf('run %d', int($"
        << run_column << "))) with labels offset 1,1 left\n";
      gp.commit();
    }
  } // namespace

  StudyEntry parse_study_flag(const std::string &flag)
  {
    const std::string where = "--study '" + flag + "'";
    const auto        eq    = flag.find('=');
    if (eq == std::string::npos)
      throw InputError(where + ": expected 'Section/Entry=value1;value2;...'");
    StudyEntry study{flag, dealii::Utilities::trim(flag.substr(0, eq)),
                     dealii::Utilities::split_string_list(flag.substr(eq + 1), ';')};
    if (study.values.size() < 2)
      throw InputError(where + ": a study needs at least two values separated by ';'");
    for (const auto &value : study.values)
      for (const auto &part : dealii::Utilities::split_string_list(value, ','))
        if (!is_number(part))
          throw InputError(where + ": the value '" + value + "' is not a number");
    return study;
  }

  void run_study(const std::string &scene, const std::vector<std::string> &overrides,
                 const std::vector<StudyEntry> &entries, std::ostream &out)
  {
    namespace fs = std::filesystem;
    const unsigned int n_runs = entries.front().values.size();

    // Everything checkable without running: the scene, each value against
    // its entry, and the analytic solution the error is measured against.
    dealii::ParameterHandler handler;
    Simulation::declare_parameters(handler);
    Parameters prm(handler);
    prm.parse(scene, overrides);
    std::vector<std::string> paths;
    for (const auto &study : entries)
      {
        if (study.values.size() != n_runs)
          throw InputError("--study '" + study.flag + "' has " +
                           std::to_string(study.values.size()) + " values but --study '" +
                           entries.front().flag + "' has " + std::to_string(n_runs) +
                           "; the entries vary together, one value of each per run");
        std::string path;
        for (const auto &value : study.values)
          path = set_entry(handler, study.entry + "=" + value, "--study '" + study.flag + "'");
        if (std::find(paths.begin(), paths.end(), path) != paths.end())
          throw InputError("--study '" + study.flag + "': " + path +
                           " is varied by another --study already");
        paths.push_back(path);
      }
    {
      Subsection s(prm, "Analytic solution");
      if (prm.get("Thickness").empty())
        prm.fail("Thickness", "a convergence study (--study) measures the error against "
                              "the scene's analytic solution, and this scene has none");
    }
    std::string directory;
    {
      Subsection s(prm, "Output");
      if (prm.get("Directory").empty())
        prm.fail("Directory", "a convergence study (--study) writes its runs into it");
      directory = (fs::path(prm.get("Directory")) / "study").string();
    }

    StudyTable                table;
    std::vector<unsigned int> vertex_counts, step_counts;
    for (unsigned int run = 0; run < n_runs; ++run)
      {
        std::vector<std::string> run_overrides = overrides;
        std::string              values;
        for (unsigned int e = 0; e < entries.size(); ++e)
          {
            const std::string &value = entries[e].values[run];
            run_overrides.push_back(paths[e] + "=" + value);
            values += (e ? ", " : "") + paths[e] + "=" + value;
          }
        const std::string run_directory =
          (fs::path(directory) / ("run-" + std::to_string(run + 1))).string();
        run_overrides.push_back("Output/Directory=" + run_directory);
        const std::string which = "study run " + std::to_string(run + 1) + "/" +
                                  std::to_string(n_runs) + " (" + values + "): ";

        // The cost of a run is all of it: meshing and factorisations too.
        const auto   start = std::chrono::steady_clock::now();
        unsigned int vertices = 0, steps = 0;
        RunSummary   summary;
        try
          {
            Simulation simulation(scene, run_overrides);
            vertices = simulation.state().mesh.n_vertices();
            steps    = simulation.n_steps();
            summary  = simulation.run();
          }
        catch (const InputError &e)
          {
            throw InputError(which + e.what());
          }
        catch (const OutputError &e)
          {
            throw OutputError(which + e.what());
          }
        catch (const NumericalBreakdown &e)
          {
            throw NumericalBreakdown(which + e.what());
          }
        catch (const FilmEvaporated &e)
          {
            throw FilmEvaporated(which + e.what());
          }
        catch (const RunInterrupted &e)
          {
            throw RunInterrupted(which + e.what(), e.signal);
          }
        const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const double error = summary.final.l2_error_nm;

        out << "lamella: " << which << vertices << " vertices, " << steps
            << " steps: RMS error " << std::setprecision(4) << error << " nm in "
            << std::setprecision(3) << wall << " s" << std::endl;

        vertex_counts.push_back(vertices);
        step_counts.push_back(steps);
        table.add_value("run", run + 1);
        for (unsigned int e = 0; e < entries.size(); ++e)
          table.add_value(paths[e], entries[e].values[run]);
        table.add_value("vertices", vertices);
        table.add_value("steps", steps);
        table.add_value(error_key, error);
        table.add_value(wall_key, wall);
      }
    table.set_scientific(error_key, true);
    table.set_precision(error_key, 3);
    table.set_precision(wall_key, 2);

    OrderReference reference = order_reference(paths);
    // Two runs of the same size would put log(1) = 0 below the ratio.
    const auto &sizes = reference.column == "vertices" ? vertex_counts : step_counts;
    for (unsigned int run = 1; run < n_runs && !reference.column.empty(); ++run)
      if (sizes[run] == sizes[run - 1])
        reference = {"", 0, "none: runs " + std::to_string(run) + " and " +
                              std::to_string(run + 1) + " have the same number of " +
                              reference.column};
    if (!reference.column.empty())
      table.evaluate_convergence_rates(error_key, reference.column,
                                       dealii::ConvergenceTable::reduction_rate_log2,
                                       reference.dimension);
    out << '\n';
    table.write_text(out);
    out << "orders: " << reference.meaning << '\n';

    const std::string csv_file = (fs::path(directory) / "convergence.csv").string();
    const std::string gp_file  = (fs::path(directory) / "convergence.gp").string();
    {
      AtomicFile csv(csv_file);
      table.write_csv(csv.stream());
      csv.commit();
    }
    // Columns: run, the entries, vertices, steps, error[, order], wall.
    const unsigned int error_column = 2 + entries.size() + 2;
    std::string title = scene + ":";
    for (const auto &path : paths)
      title += " " + path;
    write_chart(gp_file, title, error_column, error_column + (reference.column.empty() ? 1 : 2), 1);
    // Drawn when gnuplot is there; else the script says how.
    const std::string png   = (fs::path(directory) / "convergence.png").string();
    std::string       chart = "gnuplot " + gp_file + " (writes convergence.png)";
    if (!find_program("gnuplot").empty())
      {
        if (const std::string problem = draw_chart(gp_file, png); problem.empty())
          chart = png + " (gnuplot " + gp_file + " redraws it)";
        else
          std::cerr << "lamella: warning: " << problem << std::endl;
      }
    out << "table: " << csv_file << "; chart: " << chart << std::endl;
  }
} // namespace lamella
