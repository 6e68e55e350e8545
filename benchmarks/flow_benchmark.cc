// Cost and accuracy of film flow (issue: flow on static surfaces).
//  1. ms per step, by stage part, on the authors' giantBubble.obj
//     (../shared/meshes; read with the OBJ reader, not copied), for the
//     scheme/advection/solver combinations;
//  2. ms per step on icospheres from ~1k to ~1M vertices;
//  3. error against wall time for every combination (scheme, advection,
//     solver, resolution) on the draining transient and on solid-body
//     rotation, for the speed-accuracy chart;
//  4. error against wall time in dt (backward Euler, trapezoidal, TR-BDF2,
//     upwind flux) on fixed meshes: where the second-order form pays.
// Release build. Writes CSV into --csv-dir only (tools/run bench: doc/data).
//
//   lamella-flow-benchmark [--source-dir DIR] [--csv-dir DIR] [--max-vertices N] [--skip PART]

#include <deal.II/base/mpi.h>

#include <lamella/app/simulation.h>
#include <lamella/base/errors.h>

#include "benchmark_options.h"

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

using namespace lamella;

namespace
{
  std::string number(double x)
  {
    std::ostringstream s;
    s.precision(17);
    s << x;
    return s.str();
  }

  RunSummary run(const std::string &scene, std::vector<std::string> o)
  {
    o.insert(o.end(), {"Output/Directory=", "Output/Diagnostics interval=0", "Output/Progress=false"});
    Simulation sim(scene, o);
    return sim.run();
  }

  void print_parts(const RunSummary &s)
  {
    for (const auto &[part, ms] : s.ms_per_step)
      std::cout << "    " << std::setw(40) << std::left << part << std::right << std::fixed
                << std::setprecision(3) << ms << " ms\n";
  }

  void giant_bubble(const std::string &src, const std::string &csv_dir)
  {
    const std::string mesh = src + "/../shared/meshes/giantBubble.obj";
    if (!std::filesystem::exists(mesh))
      {
        std::cout << "giantBubble: " << mesh << " not found, skipped\n";
        return;
      }
    std::ofstream csv = benchmarks::csv_file(csv_dir, "flow_giant_bubble.csv");
    csv << "scheme,advection,solver,ms_per_step,advection_ms,forces_ms,scheme_ms\n";
    std::cout << "giantBubble.obj (20,939 vertices), 100 steps, ms per step:\n";
    for (const std::string scheme : {"coupled", "split"})
      for (const std::string advection : {"semi-lagrangian", "bfecc"})
        for (const std::string solver : {"direct", "amg", "cg"})
          {
            if (scheme == "split" && solver == "cg")
              continue; // Jacobi-CG is for mass-dominated systems, not Poisson
            const RunSummary s = run(src + "/benchmarks/giant_bubble.prm",
                                     {"Mesh/File/File name=" + mesh, "Film flow/Scheme=" + scheme,
                                      "Advection/Method=" + advection, "Linear solver/Method=" + solver,
                                      "Simulation/Time step=0.001", "Simulation/End time=0.1"});
            const double total = s.ms_per_step.at("film flow");
            std::cout << "  " << scheme << ", " << advection << ", " << solver << ": " << std::fixed
                      << std::setprecision(2) << total << " ms/step\n";
            print_parts(s);
            csv << scheme << "," << advection << "," << solver << "," << total << ","
                << s.ms_per_step.at("film flow: advection of u") << ","
                << s.ms_per_step.at("film flow: forces") << ","
                << s.ms_per_step.at("film flow: scheme " + scheme) << "\n";
          }
  }

  void icospheres(const std::string &src, const std::string &csv_dir, unsigned int max_vertices)
  {
    std::ofstream csv = benchmarks::csv_file(csv_dir, "flow_icospheres.csv");
    csv << "vertices,solver,ms_per_step,advection_ms,scheme_ms\n";
    std::cout << "icospheres, coupled scheme + semi-Lagrangian, ms per step:\n";
    for (const unsigned int f : {8u, 16u, 32u, 64u, 128u, 256u, 320u})
      {
        const unsigned int vertices = 10 * f * f + 2;
        if (vertices > max_vertices)
          break;
        for (const std::string solver : {"direct", "amg", "cg"})
          {
            if (solver == "direct" && vertices > 200000)
              continue; // UMFPACK's factorisation alone takes minutes there
            const RunSummary s = run(src + "/prm/sphere_swirl.prm",
                                     {"Mesh/Icosphere/Subdivisions=" + std::to_string(f),
                                      "Advection/Method=semi-lagrangian", "Linear solver/Method=" + solver,
                                      "Simulation/End time=" + number(f >= 128 ? 0.05 : 0.2)});
            std::cout << "  " << std::setw(8) << vertices << " " << solver << ": " << std::fixed
                      << std::setprecision(2) << s.ms_per_step.at("film flow") << " ms/step\n";
            csv << vertices << "," << solver << "," << s.ms_per_step.at("film flow") << ","
                << s.ms_per_step.at("film flow: advection of u") << ","
                << s.ms_per_step.at("film flow: scheme coupled") << "\n";
          }
      }
  }

  void tradeoffs(const std::string &src, const std::string &csv_dir)
  {
    std::ofstream csv = benchmarks::csv_file(csv_dir, "flow_tradeoffs.csv");
    csv << "case,scheme,advection,solver,resolution,dt,error_nm,wall_s\n";
    // Draining transient (first mode about the equilibrium), t = 0.1 s.
    const std::string newton = src + "/prm/newton_pattern.prm";
    const std::string transient_constants = "Initial conditions/Function constants=H=500, L=0.1, g=9.81, G=2, E=5";
    const std::string c2 = "(c^2)", a = "(-g/(2*" + c2 + "))", k = "(pi/L)", B = "((-g/" + c2 + "-" + a + ")/" + k + ")";
    const std::string phi1 = "exp(" + a + "*z)*(cos(" + k + "*z)+" + B + "*sin(" + k + "*z))";
    const std::string w = "sqrt(" + c2 + "*" + k + "^2+g^2/(4*" + c2 + ")-G^2/4)";
    const std::string amplitude = "exp(-G*t/2)*(cos(" + w + "*t)+G/(2*" + w + ")*sin(" + w + "*t))";
    const std::string eq = "H*(L*g/c^2)*exp(-z*g/c^2)/(1-exp(-L*g/c^2))";
    std::cout << "speed against accuracy (draining transient, solid-body rotation):\n";
    // The coupled scheme's options as scheme names of their own.
    const std::map<std::string, std::vector<std::string>> variants = {
      {"coupled", {"Film flow/Scheme=coupled"}},
      {"coupled_trapezoidal", {"Film flow/Scheme=coupled", "Coupled scheme/Time integration=trapezoidal"}},
      {"coupled_tr_bdf2", {"Film flow/Scheme=coupled", "Coupled scheme/Time integration=tr-bdf2"}},
      {"coupled_upwind", {"Film flow/Scheme=coupled", "Coupled scheme/Thickness flux=upwind"}},
      {"split", {"Film flow/Scheme=split"}}};
    for (const auto &[scheme, variant] : variants)
      for (const std::string advection : {"none", "semi-lagrangian", "bfecc"})
        for (const std::string solver : {"direct", "amg", "cg"})
          for (const unsigned int N : {8u, 16u, 32u, 64u})
            {
              if ((scheme == "split" && advection == "none") || (scheme == "split" && solver == "cg") ||
                  (scheme == "coupled_upwind" && solver != "direct"))
                continue;
              // The split scheme's explicit wave step needs dt below ~0.69 h/c.
              const double dt = scheme == "split" ? 0.5 * 0.69 * (0.1 / N) / std::sqrt(0.2943) : 0.1 / (4 * N);
              const unsigned int steps = std::ceil(0.1 / dt);
              RunSummary s;
              try
                {
                  auto o = variant;
                  o.insert(o.end(), {"Mesh/Source=rectangle",
                                     "Mesh/Rectangle/Subdivisions=" + std::to_string(N) + "," + std::to_string(N),
                                     transient_constants, "Initial conditions/Thickness=" + eq + "+E*" + phi1,
                                     "Analytic solution/Thickness=" + eq + "+E*" + amplitude + "*" + phi1,
                                     "Film flow/Damping rate=2", "Advection/Method=" + advection,
                                     "Linear solver/Method=" + solver, "Simulation/Time step=" + number(0.1 / steps),
                                     "Simulation/End time=0.1"});
                  s = run(newton, o);
                }
              catch (const NumericalBreakdown &e)
                {
                  // The split scheme does not hold the exponential: it sloshes
                  // towards uniform and can break down at the thin top.
                  std::cout << "  draining " << scheme << " " << advection << " " << solver << " N=" << N
                            << ": broke down: " << e.what() << "\n";
                  csv << "draining," << scheme << "," << advection << "," << solver << "," << N << ","
                      << 0.1 / steps << ",nan,nan\n";
                  continue;
                }
              csv << "draining," << scheme << "," << advection << "," << solver << "," << N << ","
                  << 0.1 / steps << "," << s.final.l2_error_nm << "," << s.wall_time << "\n";
              std::cout << "  draining " << scheme << " " << advection << " " << solver << " N=" << N
                        << ": " << s.final.l2_error_nm << " nm in " << s.wall_time << " s\n";
            }
    for (const std::string advection : {"semi-lagrangian", "bfecc"})
      for (const unsigned int level : {3u, 4u, 5u, 6u})
        {
          // Courant number ~1 on every level: steps double with the level.
          const unsigned int steps = 25u << (level - 3);
          const RunSummary s = run(src + "/prm/solid_body_rotation.prm",
                                   {"Mesh/Icosphere/Refinement level=" + std::to_string(level),
                                    "Advection/Method=" + advection,
                                    "Simulation/Time step=" + number(4.0 / steps)});
          csv << "rotation,transport," << advection << ",none," << (1u << level) << "," << 4.0 / steps
              << "," << s.final.l2_error_nm << "," << s.wall_time << "\n";
          std::cout << "  rotation " << advection << " level " << level << ": " << s.final.l2_error_nm
                    << " nm in " << s.wall_time << " s\n";
        }
  }
  /// Error against cost in time: the exact draining transient (no
  /// advection, direct solver) on fixed meshes with ever more steps, for
  /// backward Euler, the trapezoidal rule and the upwind flux. The error
  /// falls with dt until the mesh's spatial error is reached; where each
  /// form gets there, and at what wall time, is the chart.
  void time_tradeoffs(const std::string &src, const std::string &csv_dir)
  {
    std::ofstream csv = benchmarks::csv_file(csv_dir, "flow_time_tradeoffs.csv");
    csv << "form,resolution,steps,dt,error_nm,wall_s,ms_per_step\n";
    const std::string newton = src + "/prm/newton_pattern.prm";
    const std::string c2 = "(c^2)", a = "(-g/(2*" + c2 + "))", k = "(pi/L)", B = "((-g/" + c2 + "-" + a + ")/" + k + ")";
    const std::string phi1 = "exp(" + a + "*z)*(cos(" + k + "*z)+" + B + "*sin(" + k + "*z))";
    const std::string w = "sqrt(" + c2 + "*" + k + "^2+g^2/(4*" + c2 + ")-G^2/4)";
    const std::string amplitude = "exp(-G*t/2)*(cos(" + w + "*t)+G/(2*" + w + ")*sin(" + w + "*t))";
    const std::string eq = "H*(L*g/c^2)*exp(-z*g/c^2)/(1-exp(-L*g/c^2))";
    const std::map<std::string, std::vector<std::string>> forms = {
      {"backward_euler", {}},
      {"trapezoidal", {"Coupled scheme/Time integration=trapezoidal"}},
      {"tr_bdf2", {"Coupled scheme/Time integration=tr-bdf2"}},
      {"upwind", {"Coupled scheme/Thickness flux=upwind"}}};
    std::cout << "time integration: error against cost, draining transient to t = 0.5 s:\n";
    for (const auto &[form, option] : forms)
      for (const unsigned int N : {16u, 32u, 64u})
        for (const unsigned int steps : {5u, 10u, 20u, 40u, 80u, 160u, 320u, 640u, 1280u})
          {
            auto o = option;
            o.insert(o.end(), {"Mesh/Source=rectangle",
                               "Mesh/Rectangle/Subdivisions=" + std::to_string(N) + "," + std::to_string(N),
                               "Initial conditions/Function constants=H=500, L=0.1, g=9.81, G=2, E=5",
                               "Initial conditions/Thickness=" + eq + "+E*" + phi1,
                               "Analytic solution/Thickness=" + eq + "+E*" + amplitude + "*" + phi1,
                               "Film flow/Damping rate=2", "Advection/Method=none", "Linear solver/Method=direct",
                               "Simulation/Time step=" + number(0.5 / steps), "Simulation/End time=0.5"});
            const RunSummary s = run(newton, o);
            const double ms = 1e3 * s.wall_time / s.steps;
            csv << form << "," << N << "," << steps << "," << 0.5 / steps << "," << s.final.l2_error_nm << ","
                << s.wall_time << "," << ms << "\n";
            std::cout << "  " << form << " N=" << N << " steps=" << steps << ": " << s.final.l2_error_nm
                      << " nm in " << s.wall_time << " s\n";
          }
  }
} // namespace

int main(int argc, char **argv)
{
  std::string           src = ".", csv_dir;
  unsigned int          max_vertices = 1100000;
  std::set<std::string> skip;
  benchmarks::CommandLine cli("lamella-flow-benchmark",
                              "Cost and accuracy of film flow: ms per step on giantBubble.obj and on "
                              "icospheres, error against wall time (doc/benchmark.md).");
  cli.source_dir(src);
  cli.csv_dir(csv_dir, "flow_giant_bubble.csv, flow_icospheres.csv, flow_tradeoffs.csv, "
                       "flow_time_tradeoffs.csv");
  cli.count("--max-vertices", "largest icosphere", max_vertices, 1);
  cli.choices("--skip", "leave out a part", {"giant", "icospheres", "tradeoffs", "time"}, skip);
  cli.parse(argc, argv);
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, dealii::numbers::invalid_unsigned_int);
  try
    {
      if (!skip.count("giant"))
        giant_bubble(src, csv_dir);
      if (!skip.count("icospheres"))
        icospheres(src, csv_dir, max_vertices);
      if (!skip.count("tradeoffs"))
        tradeoffs(src, csv_dir);
      if (!skip.count("time"))
        time_tradeoffs(src, csv_dir);
    }
  catch (const std::exception &e)
    {
      std::cerr << "lamella-flow-benchmark: " << e.what() << "\n";
      return 1;
    }
  return 0;
}
