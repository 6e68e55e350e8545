#pragma once

#include <deal.II/base/function_parser.h>
#include <deal.II/base/parameter_handler.h>

#include <lamella/base/parameters.h>
#include <lamella/io/diagnostics.h>
#include <lamella/physics/film_state.h>
#include <lamella/physics/stage.h>
#include <lamella/render/film_renderer.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace lamella
{
  /// What a finished (or stopped) run reports; also written as summary.json.
  struct RunSummary
  {
    std::string                   status = "completed"; ///< or "numerical breakdown"
    std::string                   diagnosis;
    unsigned int                  steps = 0;
    double                        wall_time = 0;
    std::map<std::string, double> ms_per_step; ///< per TimerOutput section
    DiagnosticsRow                initial, final;
  };

  /// A scene: parameters -> mesh, fields and stages -> time loop -> output.
  class Simulation
  {
  public:
    /// Every parameter of every module, with defaults and documentation.
    static void declare_parameters(dealii::ParameterHandler &prm);

    /// Parses and sets up everything; throws InputError on bad input before
    /// any file is written.
    Simulation(const std::string &parameter_file, const std::vector<std::string> &overrides);

    /// Runs to the end time. A numerical blow-up ends the run with status
    /// "numerical breakdown" (summary.json says where) and NumericalBreakdown
    /// is thrown after the summary is written.
    RunSummary run();

    const FilmState &state() const { return film; }
    double           time_step() const { return dt; }
    unsigned int     n_steps() const { return steps; }

  private:
    void setup_initial_fields(Parameters &prm);
    void check_finite(const std::string &stage) const;
    /// "step N (t = a -> b s), stage 'S': " for a message about this step.
    std::string where(const std::string &stage) const;
    void write_summary(const RunSummary &summary) const;

    dealii::ParameterHandler handler;
    Parameters               prm;
    std::string              name;
    FilmState                film;
    std::vector<std::string> stage_names;
    std::vector<std::unique_ptr<Stage>> stages;
    double                   dt = 0, end_time = 0;
    unsigned int             steps = 0;
    double                   initial_max_thickness = 0;

    std::unique_ptr<dealii::Function<3>> exact_thickness; ///< [m], or null

    render::FilmRenderer renderer;

    std::string  output_directory;
    bool         write_vtu = true, write_hdf5 = false, progress = true;
    unsigned int output_interval = 0, diagnostics_interval = 1;
  };
} // namespace lamella
