#include <deal.II/base/timer.h>

#include <lamella/app/input_checks.h>
#include <lamella/app/interruption.h>
#include <lamella/app/run_folder.h>
#include <lamella/app/simulation.h>
#include <lamella/base/errors.h>
#include <lamella/io/atomic_file.h>
#include <lamella/io/checkpoint.h>
#include <lamella/io/diagnostics_plot.h>
#include <lamella/io/output.h>
#include <lamella/io/ply_export.h>
#include <lamella/io/progress.h>
#include <lamella/mesh/mesh_source.h>
#include <lamella/advection/advection_settings.h>
#include <lamella/fem/linear_solver.h>
#include <lamella/physics/film_forces.h>
#include <lamella/physics/surface_motion.h>
#include <lamella/render/film_renderer.h>

#include <chrono>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <optional>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>

namespace lamella
{
  namespace
  {
    /// Users write thickness in nm; the model works in m.
    class Nanometres : public dealii::Function<3>
    {
    public:
      explicit Nanometres(std::unique_ptr<dealii::FunctionParser<3>> f)
        : nm(std::move(f))
      {}
      double value(const dealii::Point<3> &p, unsigned int = 0) const override
      {
        nm->set_time(this->get_time());
        return 1e-9 * nm->value(p);
      }

    private:
      std::unique_ptr<dealii::FunctionParser<3>> nm;
    };

    std::string json_number(double v)
    {
      if (!std::isfinite(v))
        return "null";
      std::ostringstream s;
      s << std::setprecision(10) << v;
      return s.str();
    }

    std::string json_row(const DiagnosticsRow &r)
    {
      std::ostringstream s;
      s << "{\"step\": " << r.step << ", \"time\": " << json_number(r.time)
        << ", \"mass_kg\": " << json_number(r.mass)
        << ", \"relative_mass_drift\": " << json_number(r.mass_drift)
        << ", \"min_thickness_nm\": " << json_number(r.min_thickness_nm)
        << ", \"max_thickness_nm\": " << json_number(r.max_thickness_nm)
        << ", \"wave_energy\": " << json_number(r.wave_energy)
        << ", \"max_speed\": " << json_number(r.max_speed) << ", \"l2_error_nm\": "
        << (r.l2_error_nm >= 0 ? json_number(r.l2_error_nm) : "null")
        << ", \"solver_iterations\": " << r.solver_iterations
        << ", \"solver_residual\": " << json_number(r.solver_residual)
        << ", \"mass_fixup\": " << json_number(r.mass_fixup)
        << ", \"air_volume_drift\": " << json_number(r.volume_drift)
        << ", \"max_normal_speed\": " << json_number(r.max_normal_speed) << "}";
      return s.str();
    }

    std::string json_string(const std::string &text)
    {
      std::string out = "\"";
      for (const char ch : text)
        out += (ch == '"' || ch == '\\') ? std::string("\\") + ch : std::string(1, ch);
      return out + "\"";
    }
  } // namespace

  void Simulation::declare_parameters(dealii::ParameterHandler &prm)
  {
    using namespace dealii;
    prm.enter_subsection("Simulation");
    prm.declare_entry("Name", "scene", Patterns::Anything(),
                      "Name of the scene; output files are called after it.");
    prm.declare_entry("Stages", "thickness waves",
                      Patterns::MultipleSelection(Registry<Stage>::names()),
                      "The stages of a time step, in order. Only listed stages are "
                      "built." + Registry<Stage>::documentation());
    prm.declare_entry("Time step", "1e-4", Patterns::Double(0), "dt [s].");
    prm.declare_entry("End time", "0.1", Patterns::Double(0),
                      "Simulated time [s]; the run takes ceil(End time / dt) steps.");
    prm.leave_subsection();

    prm.enter_subsection("Physics");
    prm.declare_entry("Density", "1000", Patterns::Double(0), "rho [kg/m^3].");
    prm.declare_entry("Surface tension", "0.025", Patterns::Double(0),
                      "sigma [N/m] of each air-liquid interface (normal motion).");
    prm.declare_entry("Flow tension", "0.025", Patterns::Double(0),
                      "sigma_f [N/m]: thickness waves travel at c = sqrt(sigma_f/rho) "
                      "and a draining film decays over c^2/g.");
    prm.declare_entry("Gravity", "0, 0, -9.81", Patterns::List(Patterns::Double(), 3, 3),
                      "Gravitational acceleration [m/s^2]: its tangential part drives the "
                      "film flow, its normal part the normal motion.");
    prm.leave_subsection();

    declare_mesh_parameters(prm);

    prm.enter_subsection("Initial conditions");
    prm.declare_entry("Function constants", "", Patterns::Anything(),
                      "Named constants for every expression of the scene, e.g. "
                      "'h0=500, eps=5, L=0.1'. Always defined: pi, rho, c (wave "
                      "speed [m/s]).");
    prm.declare_entry("Thickness", "500", Patterns::Anything(),
                      "Initial thickness [nm] as a muParser expression of x, y, z [m].");
    prm.declare_entry("Thickness rate", "0", Patterns::Anything(),
                      "Initial dh/dt [nm/s], expression of x, y, z.");
    prm.declare_entry("Velocity", "0; 0; 0", Patterns::Anything(),
                      "Initial tangential velocity [m/s]: three expressions of x, y, z "
                      "separated by ';', evaluated at triangle centroids and projected "
                      "onto each triangle's plane.");
    prm.leave_subsection();

    prm.enter_subsection("Analytic solution");
    prm.declare_entry("Thickness", "", Patterns::Anything(),
                      "Exact thickness [nm] as an expression of x, y, z, t, for "
                      "verification scenes; empty: none. The RMS error is reported "
                      "in diagnostics.csv and summary.json.");
    prm.leave_subsection();

    prm.enter_subsection("Output");
    prm.declare_entry("Directory", "output", Patterns::Anything(),
                      "Folder for VTU/PVD, HDF5/XDMF, diagnostics.csv and "
                      "summary.json, created if missing; empty: write nothing.");
    prm.declare_entry("Formats", "vtu", Patterns::MultipleSelection("vtu|hdf5|ply"),
                      "Field output: 'vtu' (+ .pvd time series for ParaView), "
                      "'hdf5' (+ .xdmf), 'ply' (meshes with thickness_nm and the "
                      "interference colour per vertex for Blender and other renderers, "
                      "NAME_ply/ + index.csv; tools/blender_load_films.py), any of "
                      "them, or empty for none.");
    prm.declare_entry("PLY encoding", "binary", Patterns::Selection("binary|ascii"),
                      "How 'ply' files are written: 'binary' (little-endian, compact) "
                      "or 'ascii' (readable).");
    prm.declare_entry("Plots", "true", Patterns::Bool(),
                      "At the end of the run draw diagnostics.png beside diagnostics.csv "
                      "with gnuplot (diagnostics.gp redraws it); without gnuplot on PATH "
                      "the run says so in one line and goes on.");
    prm.declare_entry("Interval", "0", Patterns::Integer(0),
                      "Write fields every this many steps (0: first and last only).");
    prm.declare_entry("Diagnostics interval", "1", Patterns::Integer(0),
                      "Append to diagnostics.csv every this many steps (0: first "
                      "and last only).");
    prm.declare_entry("Progress", "true", Patterns::Bool(),
                      "Show a progress line with ETA when run in a terminal.");
    prm.declare_entry("Checkpoint interval", "0", Patterns::Integer(0),
                      "Write Directory/checkpoint.lamella every this many steps, at "
                      "the last step and when stopped by SIGINT/SIGTERM (0: never). "
                      "'lamella --resume Directory' continues the run from it, "
                      "bit-identically.");
    prm.leave_subsection();

    LinearSolverSettings::declare_parameters(prm);
    AdvectionSettings::declare_parameters(prm);
    render::FilmRenderer::declare_parameters(prm);
    render::Movie::declare_parameters(prm);
    Registry<Stage>::declare_all(prm);
  }

  Simulation::Simulation(const std::string &parameter_file,
                         const std::vector<std::string> &overrides)
    : prm(handler)
  {
    declare_parameters(handler);
    prm.parse(parameter_file, overrides);
    set_up(nullptr);
  }

  Simulation::Simulation(Checkpoint &&checkpoint, const std::vector<std::string> &overrides)
    : prm(handler)
  {
    declare_parameters(handler);
    prm.parse_text(checkpoint.scene.file_name, checkpoint.scene.text, overrides);
    set_up(&checkpoint);
  }

  Simulation::~Simulation() = default;

  std::unique_ptr<Simulation> Simulation::resume(const std::string &where,
                                                 const std::vector<std::string> &overrides)
  {
    namespace fs = std::filesystem;
    const bool        folder    = fs::is_directory(where);
    const std::string file      = folder ? checkpoint_path(where) : where;
    std::string       directory = folder ? where : fs::path(where).parent_path().string();
    if (directory.empty())
      directory = ".";
    // Only what leaves the computed states alone may change.
    for (const auto &o : overrides)
      if (!(o.rfind("Simulation/End time=", 0) == 0 ||
            (o.rfind("Output/", 0) == 0 && o.rfind("Output/Directory", 0) != 0) ||
            o.rfind("Images/", 0) == 0))
        throw InputError("--resume: -s '" + o + "' would change the run; a resumed run "
                         "may change only Simulation/End time, Output/* (not its "
                         "Directory) and Images/*");
    Checkpoint checkpoint = read_checkpoint(file);
    // Before anything is written: the files in the folder must be this run's.
    auto notes = check_run_folder(file, directory, checkpoint);
    std::vector<std::string> all = checkpoint.scene.overrides;
    all.insert(all.end(), overrides.begin(), overrides.end());
    all.push_back("Output/Directory=" + directory);
    std::unique_ptr<Simulation> simulation(new Simulation(std::move(checkpoint), all));
    simulation->resumed_from = file;
    simulation->resume_notes = std::move(notes);
    return simulation;
  }

  void Simulation::set_up(Checkpoint *checkpoint)
  {
    // A run keeps its identity across resumes; one resumed from a
    // checkpoint older than identities gets a new one from its scene.
    if (checkpoint && !checkpoint->record.identity.run_id.empty())
      run_identity = checkpoint->record.identity;
    else if (checkpoint)
      run_identity = new_run_identity(checkpoint->scene.file_name, checkpoint->scene.text,
                                      checkpoint->scene.overrides);
    else
      run_identity = new_run_identity(prm.file_name(), prm.file_text(), prm.override_list());
    {
      Subsection s(prm, "Simulation");
      name     = prm.get("Name");
      dt       = prm.get_positive("Time step");
      end_time = prm.get_positive("End time");
      if (end_time / dt > 1e9)
        prm.fail("Time step", "End time / Time step asks for more than 1e9 steps");
      steps = static_cast<unsigned int>(std::ceil(end_time / dt - 1e-9));
      stage_names = prm.get_list("Stages");
      if (stage_names.empty())
        prm.fail("Stages", "a scene needs at least one stage");
    }
    require_consistent_scene(prm, stage_names, declare_parameters);
    {
      Subsection s(prm, "Physics");
      film.material.density         = prm.get_positive("Density");
      film.material.surface_tension = prm.get_double("Surface tension");
      film.material.flow_tension    = prm.get_positive("Flow tension");
      const auto g                  = prm.get_list("Gravity");
      for (unsigned int d = 0; d < 3; ++d)
        film.material.gravity[d] = dealii::Utilities::string_to_double(g[d]);
    }
    {
      Subsection s(prm, "Output");
      output_directory = prm.get("Directory");
      const auto formats = prm.get_list("Formats");
      write_vtu  = std::find(formats.begin(), formats.end(), "vtu") != formats.end();
      write_hdf5 = std::find(formats.begin(), formats.end(), "hdf5") != formats.end();
      write_ply  = std::find(formats.begin(), formats.end(), "ply") != formats.end();
      ply_binary = prm.get("PLY encoding") == "binary";
      plots      = prm.get_bool("Plots");
      output_interval      = prm.get_integer("Interval");
      diagnostics_interval = prm.get_integer("Diagnostics interval");
      progress             = prm.get_bool("Progress");
      checkpoint_interval  = prm.get_integer("Checkpoint interval");
      if (checkpoint_interval > 0 && output_directory.empty())
        prm.fail("Checkpoint interval", "a checkpoint needs an Output/Directory to go to");
    }

    renderer.parse_parameters(prm);
    movie.parse_parameters(prm);

    if (checkpoint && steps < checkpoint->film.step)
      {
        Subsection s(prm, "Simulation");
        prm.fail("End time", "the checkpoint is at step " + std::to_string(checkpoint->film.step) +
                               " (t = " + std::to_string(checkpoint->film.time) +
                               " s), after the end; give a later End time with -s");
      }

    // A resumed run continues on the mesh as it was, not as the scene makes it.
    film.mesh = checkpoint ? std::move(checkpoint->film.mesh) : create_mesh(prm);
    film.fem  = std::make_unique<SurfaceFEM>(film.mesh);
    setup_initial_fields(prm, !checkpoint);

    for (const auto &stage_name : stage_names)
      {
        stages.push_back(Registry<Stage>::create(stage_name));
        stages.back()->parse_parameters(prm);
      }
    if (!checkpoint)
      require_finite_expressions(prm, film.mesh, film.time);
    else
      {
        // The stages start from the checkpointed film (a stability limit of
        // the moving surface reads its thickness); restore() below puts it
        // back after whatever initialize() does to the fields.
        film.thickness       = checkpoint->film.thickness;
        film.thickness_rate  = checkpoint->film.thickness_rate;
        film.velocity        = checkpoint->film.velocity;
        film.normal_velocity = checkpoint->film.normal_velocity;
        film.time            = checkpoint->film.time;
        // A stage that acts before the first step only (remeshing the
        // input, refusing it) must see that this is not one.
        film.step = checkpoint->film.step;
      }
    {
      // A remesh before the first step must come before the stages that
      // move the surface: they restore the air volumes it changes.
      const auto at = [&](const char *name) {
        return std::find(stage_names.begin(), stage_names.end(), name) - stage_names.begin();
      };
      if (at("remesh") < long(stage_names.size()) && at("normal motion") < at("remesh"))
        {
          Subsection s(prm, "Simulation");
          prm.fail("Stages", "'remesh' must be listed before 'normal motion' (the air volumes a remesh "
                             "changes are restored by the motion in the same step)");
        }
    }
    for (unsigned int k = 0; k < stages.size(); ++k)
      try
        {
          const unsigned int topology = film.topology_version;
          stages[k]->initialize(film, dt);
          // A stage that improved the input mesh: the ones before it start again on it.
          if (film.topology_version != topology)
            for (unsigned int j = 0; j < k; ++j)
              stages[j]->initialize(film, dt);
          film.retired_fem.reset();
        }
      catch (const UnstableTimeStep &e)
        {
          Subsection s(prm, "Simulation");
          throw InputError(prm.origin("Time step") + ": " + e.what());
        }
    // After initialize(): what a stage did to the fields at the start is
    // in the checkpointed fields already.
    if (checkpoint)
      restore(*checkpoint);
  }

  void Simulation::rebuild_stages(unsigned int changed_by)
  {
    // As a resumed run starts: every other stage made anew from the scene
    // and initialised on the new mesh, its carried state and the fields put
    // back (a stage's own start-up does not touch a running film).
    const FilmSnapshot fields(film, false);
    for (unsigned int k = 0; k < stages.size(); ++k)
      {
        if (k == changed_by)
          continue;
        const auto carried = stages[k]->carried_state();
        stages[k]          = Registry<Stage>::create(stage_names[k]);
        stages[k]->parse_parameters(prm);
        stages[k]->initialize(film, dt);
        stages[k]->restore_carried_state(carried);
      }
    fields.restore(film);
  }

  void Simulation::restore(Checkpoint &c)
  {
    const SurfaceFEM &fem = *film.fem;
    if (c.film.thickness.size() != fem.n_dofs() || c.film.thickness_rate.size() != fem.n_dofs() ||
        c.film.velocity.size() != fem.n_cells() ||
        (c.film.pressure.size() != 0 && c.film.pressure.size() != fem.n_dofs()))
      throw InputError(resumed_from + ": corrupted (its fields do not fit its mesh)");
    film.thickness      = std::move(c.film.thickness);
    film.thickness_rate = std::move(c.film.thickness_rate);
    film.velocity       = std::move(c.film.velocity);
    film.pressure       = std::move(c.film.pressure);
    film.time           = c.film.time;
    film.step           = c.film.step;
    film.report         = c.film.report;
    if (c.film.normal_velocity.size() != 0 && c.film.normal_velocity.size() != film.mesh.n_vertices())
      throw InputError(resumed_from + ": corrupted (its fields do not fit its mesh)");
    if (!c.film.normal_velocity.empty() || !c.film.air_volume_target.empty())
      {
        film.normal_velocity   = std::move(c.film.normal_velocity);
        film.air_volume_target = std::move(c.film.air_volume_target);
      }
    film.geometry_version = c.film.geometry_version;
    if (!c.record.stage_states.empty())
      {
        if (c.record.stage_states.size() != stages.size())
          throw InputError(resumed_from + ": corrupted (state of " +
                           std::to_string(c.record.stage_states.size()) + " stages for " +
                           std::to_string(stages.size()) + ")");
        for (unsigned int k = 0; k < stages.size(); ++k)
          stages[k]->restore_carried_state(c.record.stage_states[k]);
      }
    initial_max_thickness = c.record.initial_max_thickness;
    resumed = std::make_unique<RunRecord>(std::move(c.record));
  }

  void Simulation::setup_initial_fields(Parameters &prm, bool evaluate)
  {
    std::map<std::string, double> constants;
    {
      Subsection s(prm, "Initial conditions");
      constants        = parse_constants(prm, "Function constants");
      constants["rho"] = film.material.density;
      constants["c"]   = std::sqrt(film.material.wave_speed_squared());

      Nanometres thickness(parse_expression(prm, "Thickness", constants));
      Nanometres rate(parse_expression(prm, "Thickness rate", constants));
      const bool moving = !is_zero_expression(prm.get("Velocity"));
      std::unique_ptr<dealii::FunctionParser<3>> velocity;
      if (moving)
        velocity = parse_expression(prm, "Velocity", constants, 3);
      if (evaluate)
        {
          film.fem->interpolate(thickness, film.thickness);
          film.fem->interpolate(rate, film.thickness_rate);
          for (unsigned int i = 0; i < film.thickness.size(); ++i)
            {
              const double h = film.thickness[i], r = film.thickness_rate[i];
              if (h > 0 && std::isfinite(h) && std::isfinite(r))
                continue;
              const auto        &x = film.mesh.vertices[i];
              std::ostringstream where;
              where << "at (" << x[0] << ", " << x[1] << ", " << x[2] << ") ";
              if (h > 0 && std::isfinite(h))
                prm.fail("Thickness rate", where.str() + "the rate is " + std::to_string(1e9 * r) +
                                             " nm/s: it must be finite");
              where << "the thickness is " << 1e9 * h << " nm: it must be positive and finite";
              prm.fail("Thickness", where.str());
            }
          initial_max_thickness = film.thickness.linfty_norm();
          film.velocity.assign(film.fem->n_cells(), Tangent());
          if (moving)
            interpolate_tangent_field(*film.fem, *velocity, film.velocity);
        }
    }
    {
      Subsection s(prm, "Analytic solution");
      if (!prm.get("Thickness").empty())
        exact_thickness =
          std::make_unique<Nanometres>(parse_expression(prm, "Thickness", constants));
    }
  }

  std::string Simulation::where(const std::string &stage) const
  {
    std::ostringstream msg;
    msg << "step " << film.step + 1 << " (t = " << film.time << " -> " << film.time + dt
        << " s), stage '" << stage << "': ";
    return msg.str();
  }

  std::string Simulation::blow_up(const std::string &stage) const
  {
    // Blow-up detector: non-finite values, or thickness 100x beyond where
    // it started (no film physics does that within a step).
    const double bound = 100 * initial_max_thickness;
    // Below zero beyond round-off: a film evaporated to nothing may sit at
    // -1e-25 m after a solve, which is no rupture.
    const double floor = -1e-12 * initial_max_thickness;
    for (unsigned int t = 0; t < film.velocity.size(); ++t)
      if (!std::isfinite(film.velocity[t].norm_square()))
        return where(stage) + "the velocity became non-finite in triangle " + std::to_string(t);
    for (unsigned int i = 0; i < film.thickness.size(); ++i)
      {
        const double h = film.thickness[i];
        if (std::isfinite(h) && h >= floor && h <= bound && std::isfinite(film.thickness_rate[i]))
          continue;
        std::ostringstream msg;
        const auto &x = film.mesh.vertices[i];
        msg << where(stage)
            << (!std::isfinite(h) ? "thickness became non-finite"
                : h < 0           ? "thickness became negative"
                                  : "thickness left its physical range")
            << " (h = " << 1e9 * h << " nm at vertex " << i << ", (" << x[0] << ", "
            << x[1] << ", " << x[2] << "); initial max " << 1e9 * initial_max_thickness
            << " nm)";
        if (!film.normal_velocity.empty())
          msg << "; " << describe_moving_vertex(film, i, dt);
        return msg.str();
      }
    return "";
  }

  namespace
  {
    /// What the stages change in a step, kept before it: a step that
    /// breaks down is undone, so the diagnosis and summary.json's "final"
    /// describe the last valid state, not the broken one.
    struct StepStart
    {
      /// @p keep_mesh: a stage may change the mesh (remeshing), so the
      /// whole mesh is kept to go back to.
      StepStart(const FilmState &film, bool keep_mesh)
        : fields(film, keep_mesh), geometry_version(film.geometry_version),
          topology_version(film.topology_version), report(film.report)
      {
        if (!film.normal_velocity.empty())
          vertices = film.mesh.vertices;
      }

      void restore(FilmState &film) const
      {
        // The mesh only if a stage changed it (remeshing): else the fields
        // go back onto the mesh as it is, and its vertices below.
        const bool remeshed = film.topology_version != topology_version;
        fields.restore(film, remeshed);
        if (remeshed)
          film.topology_version = topology_version;
        film.report = report;
        if (film.geometry_version != geometry_version && vertices.size() == film.mesh.n_vertices())
          {
            film.mesh.vertices = vertices;
            film.fem->move_vertices();
          }
        film.geometry_version = geometry_version;
      }

      FilmSnapshot                  fields;
      std::vector<dealii::Point<3>> vertices;
      unsigned int                  geometry_version, topology_version;
      StepReport                    report;
    };
  } // namespace

  RunSummary Simulation::run()
  {
    namespace fs = std::filesystem;
    const bool writes = !output_directory.empty();
    if (writes)
      {
        std::error_code ec;
        fs::create_directories(output_directory, ec);
        if (ec)
          {
            Subsection s(prm, "Output");
            prm.fail("Directory", "cannot create it: " + ec.message());
          }
        // Where this session writes: a resume elsewhere is then seen
        // (app/run_folder.h).
        run_identity.directory = fs::canonical(output_directory, ec).string();
      }

    std::ostringstream   timer_log;
    dealii::TimerOutput  timer(timer_log, dealii::TimerOutput::never,
                               dealii::TimerOutput::wall_times);
    // Drift stays relative to the original start when resuming.
    Diagnostics          diagnostics = resumed ? Diagnostics(film, resumed->initial_masses)
                                               : Diagnostics(film);
    FieldWriter          fields(output_directory, name, writes && write_vtu,
                                writes && write_hdf5);
    PlyWriter            meshes(output_directory, name, ply_binary);
    const bool           any_fields = write_vtu || write_hdf5 || write_ply;

    Vector     exact_values;
    const auto output_fields = [&]() {
      dealii::TimerOutput::Scope scope(timer, "output");
      if (write_ply)
        meshes.write(film);
      if (!write_vtu && !write_hdf5)
        return;
      if (!exact_thickness)
        return fields.write(film);
      exact_thickness->set_time(film.time);
      film.fem->interpolate(*exact_thickness, exact_values);
      exact_values *= 1e9;
      fields.write(film, {{"exact_thickness_nm", &exact_values}});
    };

    // Images: one PNG per interval into NAME_images/, numbered by step.
    const bool images = writes && renderer.interval() > 0;
    // The movie's frames: this session's images, after a resumed run's.
    std::vector<std::string> image_files;
    const auto write_image = [&]() {
      dealii::TimerOutput::Scope scope(timer, "images");
      std::ostringstream file;
      file << output_directory << "/" << name << "_images/" << name << "_" << std::setw(6)
           << std::setfill('0') << film.step << ".png";
      // Rendered to a temporary name: a PNG appears whole or not at all.
      try
        {
          renderer.render(film.mesh, std::vector<double>(film.thickness.begin(), film.thickness.end()),
                          file.str() + ".tmp");
        }
      catch (const std::runtime_error &e)
        {
          std::remove((file.str() + ".tmp").c_str());
          throw OutputError(e.what());
        }
      rename_into_place(file.str() + ".tmp", file.str());
      image_files.push_back(file.str());
    };

    RunSummary summary;
    summary.first_step       = film.step;
    const double wall_before = resumed ? resumed->wall_time : 0.;
    const auto   wall_start  = std::chrono::steady_clock::now();
    const auto   fill_timing = [&]() {
      const unsigned int session_steps = film.step - summary.first_step;
      summary.steps     = film.step;
      summary.wall_time = wall_before + std::chrono::duration<double>(
                                          std::chrono::steady_clock::now() - wall_start).count();
      for (const auto &[section, seconds] :
           timer.get_summary_data(dealii::TimerOutput::total_wall_time))
        summary.ms_per_step[section] = session_steps ? 1e3 * seconds / session_steps : 0;
      for (unsigned int k = 0; k < stages.size(); ++k)
        for (const auto &[part, seconds] : stages[k]->part_timings())
          summary.ms_per_step[stage_names[k] + ": " + part] =
            session_steps ? 1e3 * seconds / session_steps : 0;
    };
    const auto save_checkpoint = [&]() {
      dealii::TimerOutput::Scope scope(timer, "checkpoint");
      RunRecord record;
      record.initial_masses        = diagnostics.initial_masses();
      record.initial_max_thickness = initial_max_thickness;
      record.initial               = summary.initial;
      record.last                  = summary.final;
      record.fields                = fields.series();
      record.diagnostics_bytes     = diagnostics.csv_bytes();
      record.diagnostics_digest    = diagnostics.csv_digest();
      record.identity              = run_identity;
      for (const auto &stage : stages)
        record.stage_states.push_back(stage->carried_state());
      fill_timing();
      record.wall_time = summary.wall_time;
      write_checkpoint(checkpoint_path(output_directory),
                       {prm.file_name(), prm.file_text(), prm.override_list()}, film, record);
    };

    // A stage that may change the mesh: each step keeps it to go back to.
    const bool   remeshing = std::find(stage_names.begin(), stage_names.end(), "remesh") != stage_names.end();
    ProgressLine progress_line(steps, progress, film.step);
    Interruption interruption;
    try
      {
        if (images)
          fs::create_directories(output_directory + "/" + name + "_images");
        if (resumed)
          {
            // Continue the files where the checkpoint saw them: rows and
            // fields a killed run wrote after it are dropped or rewritten.
            summary.initial = resumed->initial;
            summary.final   = resumed->last;
            if (writes && !diagnostics.continue_csv(output_directory + "/diagnostics.csv",
                                                    resumed->diagnostics_bytes))
              std::cout << "lamella: " << output_directory
                        << "/diagnostics.csv was missing or shorter than at the checkpoint; "
                           "it restarts at step " << film.step << "\n";
            if (writes && (write_vtu || write_hdf5))
              fields.continue_series(resumed->fields);
            if (writes && write_ply)
              meshes.continue_index(film.step);
            if (images)
              image_files = earlier_images();
          }
        else
          {
            if (writes)
              diagnostics.open_csv(output_directory + "/diagnostics.csv");
            summary.initial = diagnostics.measure(film, exact_thickness.get());
            summary.final   = summary.initial;
            diagnostics.append(summary.initial);
            if (writes && any_fields)
              output_fields();
            if (images)
              write_image();
          }

        for (unsigned int n = film.step + 1; n <= steps; ++n)
          {
            film.report = StepReport();
            std::optional<StepStart> start;
            start.emplace(film, remeshing);
            std::string     failure;
            bool            out_of_range = false, evaporated = false;
            for (unsigned int k = 0; k < stages.size() && failure.empty(); ++k)
              {
                dealii::TimerOutput::Scope scope(timer, stage_names[k]);
                try
                  {
                    const unsigned int topology = film.topology_version;
                    stages[k]->advance(film, dt);
                    failure      = blow_up(stage_names[k]);
                    out_of_range = !failure.empty();
                    if (failure.empty() && film.topology_version != topology)
                      {
                        // A new mesh (remeshing): the step goes on from it.
                        rebuild_stages(k);
                        diagnostics.follow(film);
                        fields.mesh_changed();
                        film.retired_fem.reset();
                        start.emplace(film, remeshing);
                      }
                  }
                catch (const NumericalBreakdown &e)
                  {
                    failure = where(stage_names[k]) + e.what();
                  }
                catch (const FilmEvaporated &e)
                  {
                    failure    = where(stage_names[k]) + e.what();
                    evaporated = true;
                  }
              }
            if (!failure.empty())
              {
                const unsigned int topology = film.topology_version;
                start->restore(film);
                if (film.topology_version != topology)
                  {
                    // Back on the mesh from before this step's remesh.
                    rebuild_stages(stages.size());
                    diagnostics.follow_fresh(film);
                    fields.mesh_changed();
                  }
                // The stages explain a blow-up from the state before it: a
                // stability limit, a Courant or Mach number.
                if (out_of_range)
                  for (const auto &s : stages)
                    if (const std::string note = s->diagnose(film, dt); !note.empty())
                      failure += "; " + note;
                summary.final = diagnostics.measure(film, exact_thickness.get());
                if (evaporated)
                  throw FilmEvaporated(failure);
                throw NumericalBreakdown(failure);
              }
            film.step = n;
            film.time = n * dt;

            const bool last = (n == steps);
            // A stop asked for during this step: its state is the final one.
            const bool stop = !last && interruption.requested();
            if (last || stop || (diagnostics_interval && n % diagnostics_interval == 0))
              {
                dealii::TimerOutput::Scope scope(timer, "diagnostics");
                summary.final = diagnostics.measure(film, exact_thickness.get());
                diagnostics.append(summary.final);
              }
            const bool field_output = writes && any_fields &&
                                      (last || stop || (output_interval && n % output_interval == 0));
            if (field_output)
              output_fields();
            if (images && (last || n % renderer.interval() == 0))
              write_image();
            const bool checkpoint =
              checkpoint_interval && (last || stop || n % checkpoint_interval == 0);
            if (checkpoint)
              save_checkpoint();
            if (writes && !last && (field_output || checkpoint))
              {
                summary.status = "running";
                fill_timing();
                write_summary(summary);
                summary.status = "completed";
              }
            progress_line.update(n, film.time);
            if (step_observer)
              step_observer(film);
            if (stop)
              {
                std::ostringstream msg;
                msg << "interrupted by " << Interruption::name(interruption.requested())
                    << " after step " << n << " of " << steps << " (t = " << film.time << " s); ";
                if (checkpoint_interval)
                  msg << "checkpoint " << checkpoint_path(output_directory)
                      << ": continue with 'lamella --resume " << output_directory << "'";
                else
                  msg << "no checkpoint written (Output/Checkpoint interval = 0): the run "
                         "cannot be continued";
                summary.status    = "interrupted";
                summary.diagnosis = msg.str();
                break;
              }
          }
      }
    catch (const NumericalBreakdown &breakdown)
      {
        summary.status    = "numerical breakdown";
        summary.diagnosis = breakdown.what();
      }
    catch (const FilmEvaporated &end)
      {
        summary.status    = "film evaporated";
        summary.diagnosis = end.what();
      }
    catch (const OutputError &failure)
      {
        summary.status    = "output failed";
        summary.diagnosis = failure.what();
      }
    progress_line.finish();

    fill_timing();
    if (summary.status == "completed" || summary.status == "interrupted")
      summary.state_digest = state_digest(film);
    if (writes)
      try
        {
          write_summary(summary);
        }
      catch (const OutputError &failure)
        {
          // A full disk may refuse the summary too; the first failure is
          // the one to report.
          if (summary.status != "output failed")
            {
              summary.status    = "output failed";
              summary.diagnosis = failure.what();
            }
        }
    // After the summary: a run killed while encoding still has it.
    if (writes && summary.status != "output failed")
      finish_pictures(image_files);
    last_summary = summary;
    if (summary.status == "numerical breakdown")
      throw NumericalBreakdown(summary.diagnosis);
    if (summary.status == "film evaporated")
      throw FilmEvaporated(summary.diagnosis);
    if (summary.status == "interrupted")
      throw RunInterrupted(summary.diagnosis, interruption.requested());
    if (summary.status == "output failed")
      throw OutputError(summary.diagnosis);
    return summary;
  }

  void Simulation::finish_pictures(const std::vector<std::string> &images) const
  {
    const auto warn = [](const std::string &problem) {
      if (!problem.empty())
        std::cerr << "lamella: warning: " << problem << std::endl;
    };
    if (plots)
      warn(plot_diagnostics(output_directory + "/diagnostics.csv"));
    if (renderer.interval() > 0 && movie.enabled())
      for (const std::string &format : movie.file_formats())
        warn(movie.assemble(images, renderer.interval() * dt, output_directory + "/" + name + "." + format));
  }

  std::vector<std::string> Simulation::earlier_images() const
  {
    namespace fs = std::filesystem;
    // NAME_images/NAME_STEP.png, in the order of their steps.
    std::vector<std::pair<unsigned long, std::string>> found;
    const std::string prefix = name + "_";
    std::error_code   ec;
    for (const auto &entry : fs::directory_iterator(output_directory + "/" + name + "_images", ec))
      {
        const std::string file = entry.path().filename().string();
        if (file.size() <= prefix.size() + 4 || file.rfind(prefix, 0) != 0 ||
            file.substr(file.size() - 4) != ".png")
          continue;
        const std::string digits = file.substr(prefix.size(), file.size() - prefix.size() - 4);
        if (digits.find_first_not_of("0123456789") != std::string::npos)
          continue;
        const unsigned long step = std::stoul(digits);
        if (step <= film.step)
          found.emplace_back(step, entry.path().string());
      }
    std::sort(found.begin(), found.end());
    std::vector<std::string> files;
    for (const auto &f : found)
      files.push_back(f.second);
    return files;
  }

  void Simulation::write_summary(const RunSummary &s) const
  {
    AtomicFile file(output_directory + "/summary.json");
    auto      &out = file.stream();
    out << "{\n  \"scene\": " << json_string(name)
        << ",\n  \"run_id\": " << json_string(run_identity.run_id)
        << ",\n  \"scene_digest\": " << json_string(run_identity.scene_digest)
        << ",\n  \"status\": "
        << json_string(s.status) << ",\n  \"diagnosis\": " << json_string(s.diagnosis)
        << ",\n  \"vertices\": " << film.mesh.n_vertices()
        << ",\n  \"triangles\": " << film.mesh.n_triangles()
        << ",\n  \"time_step\": " << json_number(dt) << ",\n  \"steps\": " << s.steps
        << ",\n  \"resumed_from_step\": " << s.first_step
        << ",\n  \"wall_time_s\": " << json_number(s.wall_time)
        << ",\n  \"ms_per_step\": {";
    bool first = true;
    for (const auto &[section, ms] : s.ms_per_step)
      {
        out << (first ? "" : ", ") << json_string(section) << ": " << json_number(ms);
        first = false;
      }
    out << "},\n  \"initial\": " << json_row(s.initial) << ",\n  \"final\": "
        << json_row(s.final) << ",\n  \"state_digest\": " << json_string(s.state_digest)
        << "\n}\n";
    file.commit();
  }
} // namespace lamella
