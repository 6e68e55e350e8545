// Cost of film flow on foams (issue: foams), ms per step:
//  1. the authors' 10bubbles.obj with its face labels (../shared/meshes;
//     read, never copied), coupled scheme, semi-Lagrangian advection with
//     junction branching, each linear solver, on one core and on two;
//  2. a gmsh bubble cluster of ~25k vertices (the paper: 0.59 s per frame
//     for its 25k-vertex 100-bubble foam, flow only);
//  3. the manifold giantBubble.obj for the record that a manifold scene
//     builds no junction data (compare with lamella-flow-benchmark's figure
//     from before foams existed, doc/benchmark.md).
//  4. the authors' 10bubbles moving (normal motion): the flow's geometry
//     refresh against the static step, per linear solver.
// Release build. Writes foam_benchmark.csv and foam_benchmark_moving.csv
// into --csv-dir only (doc/data for the figures in doc/benchmark.md).
//
//   lamella-foam-benchmark [--source-dir DIR] [--csv-dir DIR] [--steps N]

#include <deal.II/base/mpi.h>
#include <deal.II/base/multithread_info.h>

#include <lamella/app/simulation.h>
#include <lamella/base/errors.h>

#include "benchmark_options.h"

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

using namespace lamella;

namespace
{
  struct Timing
  {
    double       ms_per_step, advection_ms, scheme_ms;
    unsigned int vertices, triangles;
  };

  Timing run(const std::string &scene, std::vector<std::string> o)
  {
    o.insert(o.end(), {"Output/Directory=", "Output/Diagnostics interval=0", "Output/Progress=false"});
    Simulation       sim(scene, o);
    const RunSummary s = sim.run();
    std::string      scheme_part;
    for (const auto &[part, ms] : s.ms_per_step)
      if (part.rfind("film flow: scheme", 0) == 0)
        scheme_part = part;
    return {s.ms_per_step.at("film flow"), s.ms_per_step.at("film flow: advection of u"),
            s.ms_per_step.at(scheme_part), sim.state().mesh.n_vertices(), sim.state().mesh.n_triangles()};
  }
} // namespace

int main(int argc, char **argv)
{
  std::string  src = ".", csv_dir;
  unsigned int steps = 200;
  benchmarks::CommandLine cli("lamella-foam-benchmark",
                              "Cost of film flow on foams: ms per step on 10bubbles.obj, a gmsh bubble "
                              "cluster and giantBubble.obj (doc/benchmark.md).");
  cli.source_dir(src);
  cli.csv_dir(csv_dir, "foam_benchmark.csv and foam_benchmark_moving.csv");
  cli.count("--steps", "steps of 1 ms per case", steps, 1);
  cli.parse(argc, argv);
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, dealii::numbers::invalid_unsigned_int);
  try
    {
      std::ofstream csv = benchmarks::csv_file(csv_dir, "foam_benchmark.csv");
      csv << "mesh,vertices,triangles,solver,threads,ms_per_step,advection_ms,scheme_ms\n";
      const auto case_row = [&](const std::string &name, const std::string &scene,
                                const std::vector<std::string> &overrides, const std::string &solver) {
        for (const unsigned int threads : {1u, 2u})
          {
            dealii::MultithreadInfo::set_thread_limit(threads);
            auto o = overrides;
            o.insert(o.end(), {"Linear solver/Method=" + solver, "Simulation/End time=" + std::to_string(steps * 1e-3),
                               "Simulation/Time step=0.001"});
            const Timing t = run(scene, o);
            std::cout << "  " << std::setw(28) << std::left << name << std::right << " " << std::setw(6) << solver
                      << ", " << threads << " thread(s): " << std::fixed << std::setprecision(2) << t.ms_per_step
                      << " ms/step (advection " << t.advection_ms << ", scheme " << t.scheme_ms << "), "
                      << t.vertices << " vertices\n";
            csv << name << "," << t.vertices << "," << t.triangles << "," << solver << "," << threads << ","
                << t.ms_per_step << "," << t.advection_ms << "," << t.scheme_ms << "\n";
          }
      };

      std::cout << "film flow, coupled scheme + semi-Lagrangian advection, " << steps << " steps of 1 ms:\n";
      const std::string ten = src + "/../shared/meshes/10bubbles.obj";
      if (std::filesystem::exists(ten))
        for (const std::string solver : {"cg", "direct", "amg"})
          case_row("10bubbles.obj", src + "/benchmarks/ten_bubbles.prm",
                   {"Mesh/File/File name=" + ten,
                    "Mesh/File/Face labels=" + src + "/../shared/meshes/10bubbles_flabel.txt"},
                   solver);
      else
        std::cout << "  10bubbles.obj: " << ten << " not found, skipped\n";

      // The same foam moving (film flow + semi-implicit normal motion, 30
      // steps: its start triangles of quality 0.004 let it run ~45 before
      // the flow breaks down): the flow's refresh of what depends on the
      // shape, against the static step above.
      if (std::filesystem::exists(ten))
        {
          std::ofstream moving = benchmarks::csv_file(csv_dir, "foam_benchmark_moving.csv");
          moving << "solver,threads,flow_ms,geometry_refresh_ms,scheme_ms,advection_ms,motion_ms\n";
          std::cout << "10bubbles.obj moving (film flow + normal motion), 30 steps of 1 ms:\n";
          for (const std::string solver : {"auto", "direct", "amg"})
            for (const unsigned int threads : {1u, 2u})
              {
                dealii::MultithreadInfo::set_thread_limit(threads);
                Simulation sim(src + "/benchmarks/ten_bubbles.prm",
                               {"Mesh/File/File name=" + ten,
                                "Mesh/File/Face labels=" + src + "/../shared/meshes/10bubbles_flabel.txt",
                                "Simulation/Stages=film flow, normal motion", "Normal motion/Minimum quality=0",
                                "Linear solver/Method=" + solver, "Simulation/End time=0.03", "Output/Directory=",
                                "Output/Diagnostics interval=0", "Output/Progress=false"});
                const RunSummary r    = sim.run();
                const auto       part = [&](const std::string &name) {
                  const auto it = r.ms_per_step.find(name);
                  return it == r.ms_per_step.end() ? 0. : it->second;
                };
                std::cout << "  " << std::setw(6) << solver << ", " << threads << " thread(s): flow " << std::fixed
                          << std::setprecision(2) << part("film flow") << " ms/step (geometry refresh "
                          << part("film flow: geometry refresh") << ", scheme " << part("film flow: scheme coupled")
                          << ", advection " << part("film flow: advection of u") << "), normal motion "
                          << part("normal motion") << "\n";
                moving << solver << "," << threads << "," << part("film flow") << ","
                       << part("film flow: geometry refresh") << "," << part("film flow: scheme coupled") << ","
                       << part("film flow: advection of u") << "," << part("normal motion") << "\n";
              }
        }

      for (const std::string solver : {"cg", "direct"})
        case_row("gmsh cluster, 100 bubbles", src + "/prm/bubble_cluster.prm",
                 {"Mesh/Bubble cluster/Number of bubbles=100", "Mesh/Bubble cluster/Radius range=0.01, 0.0175",
                  "Mesh/Bubble cluster/Seed=1", "Mesh/Bubble cluster/Mesh size=0.0032", "Images/Interval=0"},
                 solver);

      const std::string giant = src + "/../shared/meshes/giantBubble.obj";
      if (std::filesystem::exists(giant))
        case_row("giantBubble.obj (manifold)", src + "/benchmarks/giant_bubble.prm", {"Mesh/File/File name=" + giant},
                 "cg");
    }
  catch (const std::exception &e)
    {
      std::cerr << "lamella-foam-benchmark: " << e.what() << "\n";
      return 1;
    }
  return 0;
}
