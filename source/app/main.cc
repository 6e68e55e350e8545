#include <deal.II/base/mpi.h>

#include <lamella/app/simulation.h>
#include <lamella/app/study.h>
#include <lamella/base/errors.h>
#include <lamella/io/output.h>

#include <cstdlib>
#include <cstring>
#include <memory>
#include <iomanip>
#include <iostream>

namespace
{
  const char *usage =
    "usage: lamella SCENE.prm [-s 'Section/Entry=value' ...]\n"
    "       lamella --resume DIR [-s 'Simulation/End time=...' ...]\n"
    "       lamella --study 'Section/Entry=v1;v2;...' [--study ...] SCENE.prm [-s ...]\n"
    "       lamella --print-parameters   every parameter, default and documentation\n"
    "       lamella --help\n"
    "\n"
    "Runs a soap-film scene described by a deal.II parameter file. Each -s\n"
    "overrides one entry after the file is read (e.g. -s 'Mesh/Icosphere/\n"
    "Refinement level=5'), for scripted convergence studies.\n"
    "--resume continues a run from DIR/checkpoint.lamella (written every\n"
    "Output/Checkpoint interval steps and on SIGINT/SIGTERM) into DIR, exactly\n"
    "as if it had not stopped; DIR may also name a checkpoint file. A checkpoint\n"
    "copied from another run's folder is refused; a whole run folder may move.\n"
    "--study runs a convergence study: the scene once per value (several\n"
    "--study flags vary together), each run into Output/Directory/study/run-K,\n"
    "then the table of the final RMS error against the scene's analytic\n"
    "solution with observed orders and wall times, as text, CSV and a gnuplot\n"
    "chart of error against time (Output/Directory/study/convergence.*).\n"
    "Exit codes: 0 done, 1 bad input or an output that cannot be written,\n"
    "2 internal error, 3 numerical breakdown, 4 the film evaporated (thickness 0\n"
    "somewhere: the model has no holes), 130/143 stopped by SIGINT/SIGTERM.\n";

  /// What the command line asks for.
  struct CommandLine
  {
    std::string                      scene, resume;
    std::vector<std::string>         overrides;
    std::vector<lamella::StudyEntry> studies;
    bool                             print_parameters = false;
  };

  /// Reads the arguments before anything starts (MPI included, so --help
  /// and a refused argument answer at once). Returns -1 to go on, else the
  /// exit code: 0 after --help, 1 after a refused argument (one line).
  int parse(int argc, char **argv, CommandLine &line)
  {
    using lamella::InputError;
    // --help wins wherever it is (it asks what the rest would mean).
    for (int k = 1; k < argc; ++k)
      if (std::strcmp(argv[k], "--help") == 0 || std::strcmp(argv[k], "-h") == 0)
        {
          std::cout << usage;
          return 0;
        }
    // An option's value: the next argument, unless it is missing or is
    // itself an option (a forgotten value must not swallow it).
    const auto value = [&](int &k, const std::string &need) -> std::string {
      if (k + 1 >= argc || argv[k + 1][0] == '-')
        throw InputError(std::string(argv[k]) + " needs " + need + " (see --help)");
      return argv[++k];
    };
    try
      {
        for (int k = 1; k < argc; ++k)
          {
            const std::string arg = argv[k];
            if (arg == "--print-parameters")
              line.print_parameters = true;
            else if (arg == "--resume")
              {
                if (!line.resume.empty())
                  throw InputError("--resume given twice (see --help)");
                line.resume = value(k, "the output directory of the run to continue");
              }
            else if (arg == "-s")
              line.overrides.push_back(value(k, "an argument 'Section/Entry=value'"));
            else if (arg == "--study")
              line.studies.push_back(
                lamella::parse_study_flag(value(k, "an argument 'Section/Entry=v1;v2;...'")));
            else if (arg.rfind("-", 0) == 0)
              throw InputError("unknown option '" + arg + "' (see --help)");
            else if (line.scene.empty())
              line.scene = arg;
            else
              throw InputError("more than one scene file given ('" + line.scene + "', '" + arg + "')");
          }
        if (line.print_parameters && argc > 2)
          throw InputError("--print-parameters takes no other argument (see --help)");
        if (!line.resume.empty() && !line.scene.empty())
          throw InputError("--resume takes the scene from the checkpoint; drop '" + line.scene + "'");
        if (!line.studies.empty() && line.scene.empty())
          throw InputError("--study needs a scene file (not --resume)");
      }
    catch (const InputError &e)
      {
        std::cerr << "lamella: error: " << e.what() << std::endl;
        return 1;
      }
    if (!line.print_parameters && line.scene.empty() && line.resume.empty())
      {
        std::cerr << usage;
        return 1;
      }
    return -1;
  }
} // namespace

int main(int argc, char **argv)
{
  using namespace lamella;
  CommandLine line;
  if (const int exit_code = parse(argc, argv, line); exit_code >= 0)
    return exit_code;
  const std::string &scene = line.scene, &resume = line.resume;
  const auto        &overrides = line.overrides;
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv,
                                               dealii::numbers::invalid_unsigned_int);
  try
    {
      if (line.print_parameters)
        {
          dealii::ParameterHandler prm;
          Simulation::declare_parameters(prm);
          prm.print_parameters(std::cout, dealii::ParameterHandler::PRM |
                                            dealii::ParameterHandler::KeepDeclarationOrder);
          return 0;
        }
      if (!line.studies.empty())
        {
          run_study(scene, overrides, line.studies, std::cout);
          return 0;
        }

      const auto simulation = resume.empty() ? std::make_unique<Simulation>(scene, overrides)
                                             : Simulation::resume(resume, overrides);
      for (const auto &note : simulation->notes())
        std::cout << "lamella: " << note << "\n";
      const FilmState &film = simulation->state();
      std::cout << "lamella: " << (resume.empty() ? scene : resume) << ": "
                << film.mesh.n_vertices() << " vertices, " << film.mesh.n_triangles()
                << " triangles, ";
      if (film.step > 0)
        std::cout << "resuming at step " << film.step << " of ";
      std::cout << simulation->n_steps() << " steps of " << simulation->time_step() << " s\n";
      const RunSummary s = simulation->run();
      std::cout << "lamella: done, " << s.steps << " steps in " << std::setprecision(3)
                << s.wall_time << " s; relative mass drift " << s.final.mass_drift
                << "; thickness " << s.final.min_thickness_nm << ".."
                << s.final.max_thickness_nm << " nm";
      if (s.final.l2_error_nm >= 0)
        std::cout << "; RMS error vs analytic " << s.final.l2_error_nm << " nm";
      std::cout << "\n  ms per step:";
      for (const auto &[stage, ms] : s.ms_per_step)
        std::cout << "  " << stage << " " << ms;
      std::cout << std::endl;
      return 0;
    }
  catch (const InputError &e)
    {
      std::cerr << "lamella: error: " << e.what() << std::endl;
      return 1;
    }
  catch (const OutputError &e)
    {
      std::cerr << "lamella: error: " << e.what() << std::endl;
      if (hdf5_broken())
        std::_Exit(1);
      return 1;
    }
  catch (const NumericalBreakdown &e)
    {
      std::cerr << "lamella: stopped: " << e.what() << std::endl;
      return 3;
    }
  catch (const FilmEvaporated &e)
    {
      std::cerr << "lamella: stopped: " << e.what() << std::endl;
      return 4;
    }
  catch (const RunInterrupted &e)
    {
      std::cerr << "lamella: " << e.what() << std::endl;
      return 128 + e.signal;
    }
  catch (const dealii::ExceptionBase &e)
    {
      std::cerr << "lamella: internal error: " << one_line(e) << std::endl;
      return 2;
    }
  catch (const std::exception &e)
    {
      std::cerr << "lamella: internal error: " << e.what() << std::endl;
      return 2;
    }
}
