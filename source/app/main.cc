#include <deal.II/base/mpi.h>

#include <lamella/app/simulation.h>
#include <lamella/base/errors.h>

#include <cstring>
#include <iomanip>
#include <iostream>

namespace
{
  const char *usage =
    "usage: lamella SCENE.prm [-s 'Section/Entry=value' ...]\n"
    "       lamella --print-parameters   every parameter, default and documentation\n"
    "       lamella --help\n"
    "\n"
    "Runs a soap-film scene described by a deal.II parameter file. Each -s\n"
    "overrides one entry after the file is read (e.g. -s 'Mesh/Icosphere/\n"
    "Refinement level=5'), for scripted convergence studies.\n"
    "Exit codes: 0 done, 1 bad input, 2 internal error, 3 numerical breakdown.\n";
}

int main(int argc, char **argv)
{
  using namespace lamella;
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv,
                                               dealii::numbers::invalid_unsigned_int);
  try
    {
      std::string              scene;
      std::vector<std::string> overrides;
      for (int k = 1; k < argc; ++k)
        {
          const std::string arg = argv[k];
          if (arg == "--help" || arg == "-h")
            {
              std::cout << usage;
              return 0;
            }
          if (arg == "--print-parameters")
            {
              dealii::ParameterHandler prm;
              Simulation::declare_parameters(prm);
              prm.print_parameters(std::cout, dealii::ParameterHandler::PRM |
                                                dealii::ParameterHandler::KeepDeclarationOrder);
              return 0;
            }
          if (arg == "-s")
            {
              if (k + 1 >= argc)
                throw InputError("-s needs an argument 'Section/Entry=value'");
              overrides.push_back(argv[++k]);
            }
          else if (arg.rfind("-", 0) == 0)
            throw InputError("unknown option '" + arg + "' (see --help)");
          else if (scene.empty())
            scene = arg;
          else
            throw InputError("more than one scene file given ('" + scene + "', '" + arg + "')");
        }
      if (scene.empty())
        {
          std::cerr << usage;
          return 1;
        }

      Simulation simulation(scene, overrides);
      std::cout << "lamella: " << scene << ": " << simulation.state().mesh.n_vertices()
                << " vertices, " << simulation.state().mesh.n_triangles() << " triangles, "
                << simulation.n_steps() << " steps of " << simulation.time_step() << " s\n";
      const RunSummary s = simulation.run();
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
  catch (const NumericalBreakdown &e)
    {
      std::cerr << "lamella: stopped: " << e.what() << std::endl;
      return 3;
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
