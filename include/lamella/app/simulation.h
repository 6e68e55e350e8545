#pragma once

#include <deal.II/base/function_parser.h>
#include <deal.II/base/parameter_handler.h>

#include <lamella/base/parameters.h>
#include <lamella/io/diagnostics.h>
#include <lamella/io/run_identity.h>
#include <lamella/physics/film_state.h>
#include <lamella/physics/stage.h>
#include <lamella/render/film_renderer.h>
#include <lamella/render/movie.h>

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace lamella
{
  /// What a finished (or stopped) run reports; also written as summary.json
  /// (with status "running" at every checkpoint and field output, so a
  /// killed run leaves one too).
  struct RunSummary
  {
    /// "completed", "numerical breakdown", "film evaporated", "interrupted",
    /// "output failed"
    std::string                   status = "completed";
    std::string                   diagnosis;
    unsigned int                  steps = 0;
    unsigned int                  first_step = 0; ///< > 0: resumed from a checkpoint there
    double                        wall_time = 0;  ///< of all sessions of the run
    std::map<std::string, double> ms_per_step; ///< per TimerOutput section, this session
    /// "final" is the last valid state: the last diagnostics row, or the
    /// state before the step that broke down (measured after undoing it).
    DiagnosticsRow                initial, final;
    std::string                   state_digest; ///< of the final state (checkpoint.h)
  };

  struct Checkpoint;
  struct RunRecord;

  /// A scene: parameters -> mesh, fields and stages -> time loop -> output.
  class Simulation
  {
  public:
    /// Every parameter of every module, with defaults and documentation.
    static void declare_parameters(dealii::ParameterHandler &prm);

    /// Parses and sets up everything; throws InputError on bad input before
    /// any file is written.
    Simulation(const std::string &parameter_file, const std::vector<std::string> &overrides);

    /// Continues the run whose checkpoint is in output directory @p where
    /// (or is the file @p where), writing on into that directory. The
    /// scene, mesh and fields come from the checkpoint; @p overrides may
    /// change only Simulation/End time and entries of Output (not its
    /// Directory) and Images. Throws InputError for a missing, corrupted or
    /// foreign checkpoint.
    static std::unique_ptr<Simulation> resume(const std::string &where,
                                              const std::vector<std::string> &overrides);
    ~Simulation();

    /// Runs to the end time. A numerical blow-up ends the run with status
    /// "numerical breakdown" (summary.json says where) and NumericalBreakdown
    /// is thrown after the summary is written; a film evaporated to zero
    /// thickness somewhere ends it so too, with status "film evaporated"
    /// and FilmEvaporated (the state before that step is the final one);
    /// SIGINT/SIGTERM end it after
    /// the current step with a checkpoint (if configured) and RunInterrupted;
    /// a file that cannot be written ends it with OutputError.
    RunSummary run();
    /// What the last run() ended with, also when it threw (a benchmark that
    /// reports how far a run got and its cost per step until then).
    const RunSummary &summary() const { return last_summary; }

    /// Called after every completed step (outputs and checkpoint done), for
    /// programs that sample a run as it goes (benchmarks/long_run.cc).
    void observe_steps(std::function<void(const FilmState &)> observer)
    {
      step_observer = std::move(observer);
    }

    /// Lines for the user before a resumed run starts (app/run_folder.h):
    /// a moved folder, a scene file edited since the run started.
    const std::vector<std::string> &notes() const { return resume_notes; }
    /// Which run this is; kept across resumes (summary.json "run_id").
    const RunIdentity &identity() const { return run_identity; }

    const FilmState &state() const { return film; }
    /// The images' renderer as the scene set it up (lamella-render-benchmark).
    render::FilmRenderer &film_renderer() { return renderer; }
    double           time_step() const { return dt; }
    unsigned int     n_steps() const { return steps; }

  private:
    Simulation(Checkpoint &&checkpoint, const std::vector<std::string> &overrides);
    /// Everything after parsing; from @p checkpoint (mesh, fields, record)
    /// when resuming, else from the scene.
    void set_up(Checkpoint *checkpoint);
    void restore(Checkpoint &checkpoint);
    /// After stage @p changed_by changed the mesh: every other stage anew.
    void rebuild_stages(unsigned int changed_by);
    /// Parses the initial and analytic fields; evaluates the initial ones
    /// on the mesh when @p evaluate (not when resuming).
    void setup_initial_fields(Parameters &prm, bool evaluate);
    /// Why the state after @p stage is no valid film (non-finite, negative
    /// or runaway thickness, non-finite velocity); empty if it is one.
    std::string blow_up(const std::string &stage) const;
    /// "step N (t = a -> b s), stage 'S': " for a message about this step.
    std::string where(const std::string &stage) const;
    void write_summary(const RunSummary &summary) const;
    /// After a run that wrote its files: diagnostics.png and the movie of
    /// @p images, each a one-line warning on stderr when it cannot be made.
    void finish_pictures(const std::vector<std::string> &images) const;
    /// The images of earlier sessions of a resumed run, up to its step.
    std::vector<std::string> earlier_images() const;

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
    render::Movie        movie;

    std::string  output_directory;
    bool         write_vtu = true, write_hdf5 = false, progress = true;
    bool         write_ply = false, ply_binary = true, plots = true;
    unsigned int output_interval = 0, diagnostics_interval = 1;
    unsigned int checkpoint_interval = 0;

    std::function<void(const FilmState &)> step_observer;

    RunIdentity                run_identity;
    std::vector<std::string>   resume_notes;
    std::string                resumed_from; ///< the checkpoint file, when resuming
    std::unique_ptr<RunRecord> resumed;      ///< its record of the run so far
    RunSummary                 last_summary;
  };
} // namespace lamella
