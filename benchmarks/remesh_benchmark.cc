// Cost of remeshing (issue 17), on the authors' meshes (../shared/meshes;
// read, never copied):
//  1. one remesh event on giantBubble.obj (20,939 vertices): the edits, the
//     rebuild of the deal.II side (sheets, DoFs, constraints, operators),
//     the transfer (smoothing re-sample, liquid put-back) and the exact
//     intersection check, each averaged over five events;
//  2. film flow + normal motion + remeshing per step on giantBubble, with
//     a remesh every step (as the authors' LosTopos) and only when the
//     worst triangle falls below the remesh quality (what the scene needs),
//     one core and two;
//  3. the same on the authors' 10bubbles.obj with its labels (how far it
//     gets, and why it stops);
//  the motion's solver as each case runs fastest (printed and in the CSV).
// Release build. Writes remesh_benchmark.csv into --csv-dir only.
//
//   lamella-remesh-benchmark [--source-dir DIR] [--csv-dir DIR] [--steps N]

#include <deal.II/base/mpi.h>
#include <deal.II/base/multithread_info.h>

#include <lamella/app/simulation.h>
#include <lamella/base/errors.h>
#include <lamella/mesh/readers.h>
#include <lamella/remesh/intersections.h>
#include <lamella/remesh/remesher.h>

#include "benchmark_options.h"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>

using namespace lamella;

namespace
{
  double part(const RunSummary &s, const std::string &name)
  {
    const auto it = s.ms_per_step.find(name);
    return it == s.ms_per_step.end() ? 0. : it->second;
  }
} // namespace

int main(int argc, char **argv)
{
  std::string  src = ".", csv_dir;
  unsigned int steps = 200;
  benchmarks::CommandLine cli("lamella-remesh-benchmark",
                              "Cost of remeshing: one event on giantBubble.obj by part, and flow + motion + "
                              "remeshing per step on giantBubble and 10bubbles (doc/remeshing.md).");
  cli.source_dir(src);
  cli.csv_dir(csv_dir, "remesh_benchmark.csv");
  cli.count("--steps", "steps per run", steps, 1);
  cli.parse(argc, argv);
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, dealii::numbers::invalid_unsigned_int);
  const std::string meshes = src + "/../shared/meshes", giant = meshes + "/giantBubble.obj",
                    ten = meshes + "/10bubbles.obj";
  if (!std::filesystem::exists(giant) || !std::filesystem::exists(ten))
    {
      std::cerr << "lamella-remesh-benchmark: the authors' meshes are not in " << meshes << "\n";
      return 1;
    }
  try
    {
      std::ofstream csv = benchmarks::csv_file(csv_dir, "remesh_benchmark.csv");
      csv << "mesh,case,threads,motion_solver,steps_done,ms_per_step,flow_ms,motion_ms,remesh_ms,remesh_edit_ms,"
             "remesh_rebuild_ms,remesh_transfer_ms,intersection_check_ms,stop\n";

      // 1. One event.
      {
        SurfaceMesh mesh = read_obj(giant);
        for (auto &x : mesh.vertices)
          x = dealii::Point<3>(0.025 * x);
        validate_and_orient(mesh, giant);
        FilmState state;
        state.mesh = mesh;
        state.fem  = std::make_unique<SurfaceFEM>(state.mesh);
        state.thickness.reinit(mesh.n_vertices());
        state.thickness = 600e-9;
        state.thickness_rate.reinit(mesh.n_vertices());
        state.velocity.assign(mesh.n_triangles(), Tangent());
        RemeshSettings settings;
        settings.target_length = mean_edge_length(mesh);
        settings.passes        = 2;
        double edit = 0, rebuild = 0, transfer = 0, check = 0;
        unsigned int edits = 0;
        const unsigned int events = 5;
        for (unsigned int k = 0; k < events; ++k)
          {
            const RemeshReport r = remesh(state, settings);
            edit += r.seconds_edit;
            rebuild += r.seconds_rebuild;
            transfer += r.seconds_transfer;
            edits += r.splits + r.collapses + r.flips;
            const auto start = std::chrono::steady_clock::now();
            const auto pairs = intersecting_triangles(state.mesh);
            check += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            if (!pairs.empty())
              std::cout << "  (intersections: " << describe_intersections(state.mesh, pairs) << ")\n";
          }
        const double ms = 1e3 / events;
        std::cout << "giantBubble.obj, one remesh event (2 passes at the mean edge), mean of " << events << ": "
                  << std::fixed << std::setprecision(1) << ms * (edit + rebuild + transfer + check)
                  << " ms = edit " << ms * edit << " + rebuild " << ms * rebuild << " + transfer " << ms * transfer
                  << " + intersection check " << ms * check << " (" << edits / events << " edits per event)\n";
        csv << "giantBubble,one event," << dealii::MultithreadInfo::n_threads() << ",,0,"
            << ms * (edit + rebuild + transfer + check) << ",0,0," << ms * (edit + rebuild + transfer) << ","
            << ms * edit << "," << ms * rebuild << "," << ms * transfer << "," << ms * check << ",\n";
      }

      // 2 and 3. Per step.
      // The motion's solver as each case runs fastest: Jacobi-CG where the
      // mesh changes at (nearly) every step (an AMG hierarchy would be built
      // anew each time), ML AMG kept for Preconditioner reuse steps where
      // it does not.
      struct Case
      {
        std::string mesh, label;
        unsigned int interval;
        std::string motion_solver;
      };
      for (const Case &c : {Case{"giantBubble", "remesh every step", 1, "cg"},
                            Case{"giantBubble", "remesh when needed", 0, "amg"},
                            Case{"10bubbles", "remesh every step", 1, "cg"},
                            Case{"10bubbles", "remesh when needed", 0, "cg"}})
        for (const unsigned int threads : {1u, 2u})
          {
            dealii::MultithreadInfo::set_thread_limit(threads);
            const bool                 foam = c.mesh == "10bubbles";
            std::vector<std::string>   o = {"Simulation/Stages=remesh, film flow, normal motion",
                                            "Linear solver/Method=auto", "Normal motion/Solver=" + c.motion_solver,
                                            "Remeshing/Interval=" + std::to_string(c.interval),
                                            "Simulation/Time step=0.001",
                                            "Simulation/End time=" + std::to_string(steps * 0.001),
                                            "Output/Directory=", "Output/Diagnostics interval=0",
                                            "Output/Progress=false"};
            std::string scene = src + "/benchmarks/giant_bubble.prm";
            if (foam)
              {
                scene = src + "/benchmarks/ten_bubbles.prm";
                o.insert(o.end(), {"Mesh/File/File name=" + ten, "Mesh/File/Face labels=" + meshes + "/10bubbles_flabel.txt",
                                   "Normal motion/Minimum quality=0.005", "Normal motion/Damping rate=100",
                                   "Normal motion/Hold slivers=true"});
              }
            else
              o.push_back("Mesh/File/File name=" + giant);
            Simulation sim(scene, o);
            RunSummary s;
            try
              {
                s = sim.run();
              }
            catch (const NumericalBreakdown &)
              {
                s = sim.summary();
              }
            const double flow = part(s, "film flow"), motion = part(s, "normal motion"), re = part(s, "remesh");
            std::cout << c.mesh << ", flow + motion (" << c.motion_solver << ") + " << c.label << ", " << threads
                      << " thread(s): " << s.steps
                      << " steps, " << std::fixed << std::setprecision(1) << flow + motion + re
                      << " ms/step (flow " << flow << ", motion " << motion << ", remesh " << re << ": edit "
                      << part(s, "remesh: edit") << ", rebuild " << part(s, "remesh: rebuild") << ", transfer "
                      << part(s, "remesh: transfer") << ", intersection check " << part(s, "remesh: intersection check")
                      << ")" << (s.status == "completed" ? "" : "; " + s.status + ": " + s.diagnosis) << "\n";
            csv << c.mesh << "," << c.label << "," << threads << "," << c.motion_solver << "," << s.steps << ","
                << flow + motion + re << ","
                << flow << "," << motion << "," << re << "," << part(s, "remesh: edit") << ","
                << part(s, "remesh: rebuild") << "," << part(s, "remesh: transfer") << ","
                << part(s, "remesh: intersection check") << "," << (s.status == "completed" ? "" : s.status) << "\n";
          }
    }
  catch (const std::exception &e)
    {
      std::cerr << "lamella-remesh-benchmark: " << e.what() << "\n";
      return 1;
    }
  return 0;
}
