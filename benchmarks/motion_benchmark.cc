// Cost of moving films (issue: moving films), ms per step by part:
// film flow + normal motion on the authors' giantBubble.obj (../shared/
// meshes; read, never copied), 20,939 vertices, one closed bubble whose air
// volume is held every step; each solver of the semi-implicit normal step,
// and the explicit one at a step below its limit; one core and two.
// (The authors' full model, flow + motion + remeshing, takes 2.1-2.3 s
// per step on this machine type, their flow alone 150-240 ms.)
// Release build. Writes motion_benchmark.csv into --csv-dir only (doc/data
// for the table in doc/benchmark.md).
//
//   lamella-motion-benchmark [--source-dir DIR] [--csv-dir DIR] [--steps N]

#include <deal.II/base/mpi.h>
#include <deal.II/base/multithread_info.h>

#include <lamella/app/simulation.h>
#include <lamella/base/errors.h>

#include "benchmark_options.h"

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>

using namespace lamella;

int main(int argc, char **argv)
{
  std::string  src = ".", csv_dir;
  unsigned int steps = 50;
  benchmarks::CommandLine cli("lamella-motion-benchmark",
                              "Cost of moving films: film flow + normal motion on giantBubble.obj, "
                              "ms per step by part (doc/benchmark.md).");
  cli.source_dir(src);
  cli.csv_dir(csv_dir, "motion_benchmark.csv");
  cli.count("--steps", "steps per case", steps, 1);
  cli.parse(argc, argv);
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, dealii::numbers::invalid_unsigned_int);
  const std::string giant = src + "/../shared/meshes/giantBubble.obj";
  if (!std::filesystem::exists(giant))
    {
      std::cerr << "lamella-motion-benchmark: " << giant << " not found\n";
      return 1;
    }
  try
    {
      std::ofstream csv = benchmarks::csv_file(csv_dir, "motion_benchmark.csv");
      csv << "integrator,motion_solver,threads,ms_per_step,flow_ms,motion_ms,geometry_refresh_ms,"
             "velocity_step_ms,air_volume_ms,move_surface_ms\n";
      std::cout << "giantBubble.obj, film flow (coupled, semi-Lagrangian, cg) + normal motion, " << steps
                << " steps, ms per step:\n";
      struct Case
      {
        std::string integrator, solver;
        double      dt;
      };
      for (const Case &c : {Case{"semi-implicit", "cg", 1e-3}, Case{"semi-implicit", "amg", 1e-3},
                            Case{"semi-implicit", "direct", 1e-3}, Case{"symplectic euler", "-", 2e-5}})
        for (const unsigned int threads : {1u, 2u})
          {
            dealii::MultithreadInfo::set_thread_limit(threads);
            Simulation sim(src + "/benchmarks/giant_bubble.prm",
                           {"Mesh/File/File name=" + giant, "Simulation/Stages=film flow, normal motion",
                            "Linear solver/Method=cg", "Normal motion/Integrator=" + c.integrator,
                            "Normal motion/Solver=" + (c.solver == "-" ? std::string("cg") : c.solver),
                            "Normal motion/Tangential relaxation=0.05",
                            // Timing only: the bubble's sharp folds need remeshing after a few steps.
                            "Normal motion/Minimum quality=0", "Simulation/Time step=" + std::to_string(c.dt),
                            "Simulation/End time=" + std::to_string(steps * c.dt), "Output/Directory=",
                            "Output/Diagnostics interval=0", "Output/Progress=false"});
            const RunSummary s    = sim.run();
            const auto       part = [&](const std::string &name) {
              const auto it = s.ms_per_step.find(name);
              return it == s.ms_per_step.end() ? 0. : it->second;
            };
            const double flow = part("film flow"), motion = part("normal motion");
            std::cout << "  " << std::setw(16) << c.integrator << " " << std::setw(6) << c.solver << ", " << threads
                      << " thread(s): " << std::fixed << std::setprecision(1) << flow + motion << " (flow " << flow
                      << " of which geometry refresh " << part("film flow: geometry refresh") << "; motion " << motion
                      << ": velocity step " << part("normal motion: velocity step") << ", air volume "
                      << part("normal motion: air volume") << ", move surface " << part("normal motion: move surface")
                      << ")\n";
            csv << c.integrator << "," << c.solver << "," << threads << "," << flow + motion << "," << flow << ","
                << motion << "," << part("film flow: geometry refresh") << "," << part("normal motion: velocity step")
                << "," << part("normal motion: air volume") << "," << part("normal motion: move surface") << "\n";
          }
    }
  catch (const std::exception &e)
    {
      std::cerr << "lamella-motion-benchmark: " << e.what() << "\n";
      return 1;
    }
  return 0;
}
