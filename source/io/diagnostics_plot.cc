#include <lamella/base/errors.h>
#include <lamella/io/atomic_file.h>
#include <lamella/io/diagnostics_plot.h>
#include <lamella/io/external_program.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <vector>

namespace lamella
{
  namespace
  {
    /// How a panel's y axis is scaled.
    enum class Scale
    {
      linear,
      log,  ///< relative drifts and errors: round-off up to order one
      auto_ ///< log when every value is positive and they span 100x
    };

    struct Panel
    {
      const char              *title;
      std::vector<const char *> columns;
      Scale                    scale;
      bool                     keep_zeros = false; ///< else a column zero throughout is left out
    };

    // What diagnostics.csv measures (io/diagnostics.cc), grouped by what
    // a reader compares.
    const std::vector<Panel> panels = {
      {"film mass drift (relative, worst component)", {"relative_mass_drift"}, Scale::log},
      {"thickness [nm]", {"min_thickness_nm", "max_thickness_nm"}, Scale::linear, true},
      {"wave energy", {"wave_energy"}, Scale::auto_},
      {"speed [m/s]", {"max_speed", "max_normal_speed"}, Scale::auto_},
      {"air-volume drift (relative)", {"air_volume_drift"}, Scale::log},
      {"RMS error against the analytic solution [nm]", {"l2_error_nm"}, Scale::log},
      {"remeshing (totals)", {"remesh_edits_total", "t1_events_total"}, Scale::linear},
      {"off Plateau's laws (border edges, junction points)", {"borders_not_three", "junctions_not_four"},
       Scale::linear},
      {"vertices held (per step): clearance, slivers", {"clearance_limited", "slivers_held"}, Scale::linear}};

    /// The finite values' range of one column, zeros apart.
    struct Range
    {
      double lowest = std::numeric_limits<double>::infinity(), highest = -lowest;
      bool   nonzero = false, finite = false;
    };

    std::vector<std::string> split(const std::string &line)
    {
      std::vector<std::string> cells;
      std::istringstream       in(line);
      std::string              cell;
      while (std::getline(in, cell, ','))
        cells.push_back(cell);
      return cells;
    }

    std::string quoted(const std::string &text) // gnuplot's '...': ' doubled
    {
      std::string out = "'";
      for (const char c : text)
        out += c == '\'' ? std::string("''") : std::string(1, c);
      return out + "'";
    }
  } // namespace

  void write_diagnostics_script(const std::string &csv_file, const std::string &script)
  {
    std::ifstream            csv(csv_file);
    std::string              line;
    std::getline(csv, line);
    const std::vector<std::string> header = split(line);
    std::vector<Range>       range(header.size());
    unsigned int             rows = 0;
    while (std::getline(csv, line))
      {
        const auto cells = split(line);
        ++rows;
        for (unsigned int k = 0; k < cells.size() && k < range.size(); ++k)
          {
            char        *end = nullptr;
            const double v   = std::strtod(cells[k].c_str(), &end);
            if (cells[k].empty() || *end != '\0' || !std::isfinite(v))
              continue;
            range[k].finite = true;
            range[k].nonzero |= v != 0;
            range[k].lowest  = std::min(range[k].lowest, v);
            range[k].highest = std::max(range[k].highest, v);
          }
      }
    const auto column = [&](const char *name) {
      return std::find(header.begin(), header.end(), name) - header.begin();
    };
    const long time = column("time");

    // Which panels have something to show, and with which columns.
    std::vector<std::pair<const Panel *, std::vector<long>>> shown;
    for (const auto &panel : panels)
      {
        std::vector<long> columns;
        for (const char *name : panel.columns)
          if (const long k = column(name); k < long(header.size()) &&
              (range[k].nonzero || (panel.keep_zeros && range[k].finite)))
            columns.push_back(k);
        if (!columns.empty())
          shown.emplace_back(&panel, columns);
      }

    const std::string name = std::filesystem::path(script).filename().string();
    const std::string data = std::filesystem::path(csv_file).filename().string();
    const unsigned int n_rows = std::max<std::size_t>(1, (shown.size() + 1) / 2);
    AtomicFile gp(script);
    auto      &out = gp.stream();
    out << "# The diagnostics of a lamella run against time, drawn at its end.\n"
        << "# Redraw: gnuplot " << name << "  -> " << data.substr(0, data.rfind('.')) << ".png beside it\n"
        << "# (another file: gnuplot -e \"out='FILE.png'\" " << name << ").\n"
        << "here = ARG0[1:strlen(ARG0) - strlen(" << quoted(name) << ")]\n"
        << "if (!exists('out')) out = here." << quoted(data.substr(0, data.rfind('.')) + ".png") << "\n"
        << "set datafile separator ','\n"
        << "set terminal pngcairo size 1100," << 40 + 280 * n_rows << " noenhanced\n"
        << "set output out\n"
        << "set multiplot layout " << n_rows << ",2 title " << quoted(csv_file) << "\n"
        << "set grid\nset key top right\nset xlabel 'time [s]'\nset format y '%g'\n";
    if (shown.empty())
      out << "set title 'no diagnostics'\nplot NaN notitle\n";
    const char *style = rows < 60 ? "linespoints pointtype 7 pointsize 0.5" : "lines";
    for (const auto &[panel, columns] : shown)
      {
        bool logarithmic = panel->scale == Scale::log;
        if (panel->scale == Scale::auto_)
          {
            double lowest = std::numeric_limits<double>::infinity(), highest = 0;
            for (const long k : columns)
              {
                lowest  = std::min(lowest, range[k].lowest);
                highest = std::max(highest, range[k].highest);
              }
            logarithmic = lowest > 0 && highest >= 100 * lowest;
          }
        out << "set title " << quoted(panel->title) << "\n"
            << (logarithmic ? "set logscale y\n" : "unset logscale y\n") << "plot ";
        for (unsigned int c = 0; c < columns.size(); ++c)
          {
            const long k = columns[c] + 1; // gnuplot counts from 1
            out << (c ? ", \\\n     " : "") << "here." << quoted(data) << " skip 1 using "
                << time + 1 << ":";
            // Zeros (the first row's drift) have no logarithm.
            if (logarithmic)
              out << "(($" << k << ") > 0 ? $" << k << " : NaN)";
            else
              out << k;
            out << " with " << style << " title " << quoted(header[columns[c]]);
          }
        out << "\n";
      }
    out << "unset multiplot\n";
    gp.commit();
  }

  std::string draw_chart(const std::string &script, const std::string &png)
  {
    const std::string gnuplot = find_program("gnuplot");
    if (gnuplot.empty())
      return "no gnuplot on PATH: " + png + " not drawn";
    const std::string tmp    = png + ".tmp";
    const auto        result = run_program({gnuplot, "-e", "out=" + quoted(tmp), script}, tmp + ".log");
    if (!result.ok || !std::filesystem::exists(tmp))
      {
        std::remove(tmp.c_str());
        return png + " not drawn: " + (result.ok ? gnuplot + " wrote nothing" : result.problem);
      }
    try
      {
        rename_into_place(tmp, png);
      }
    catch (const OutputError &e)
      {
        return e.what();
      }
    return "";
  }

  std::string plot_diagnostics(const std::string &csv_file)
  {
    const auto        folder = std::filesystem::path(csv_file).parent_path();
    const std::string script = (folder / "diagnostics.gp").string();
    try
      {
        write_diagnostics_script(csv_file, script);
      }
    catch (const OutputError &e)
      {
        return e.what();
      }
    return draw_chart(script, (folder / "diagnostics.png").string());
  }
} // namespace lamella
