// Cost of the foundation's pieces against mesh size, on icospheres from
// ~1k to ~1M vertices: mesh generation, FE setup, assembly of M and K (both
// cores), one explicit wave step, and one Crank-Nicolson step with the
// direct and the AMG solver (with their one-off factor/setup costs).
// Release build; prints a table, and writes it as CSV with --csv (tools/run
// bench: doc/data/wave_benchmark.csv).
//
//   lamella-benchmark [--max-vertices N] [--csv FILE]

#include <deal.II/base/mpi.h>
#include <deal.II/base/multithread_info.h>

#include <lamella/fem/linear_solver.h>
#include <lamella/fem/surface_fem.h>
#include <lamella/mesh/generators.h>
#include <lamella/physics/thickness_waves.h>

#include "benchmark_options.h"

#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>

using namespace lamella;

namespace
{
  using Clock = std::chrono::steady_clock;

  double seconds(const std::function<void()> &f)
  {
    const auto start = Clock::now();
    f();
    return std::chrono::duration<double>(Clock::now() - start).count();
  }

  /// Mean wall time of one call, over enough repetitions to last ~0.5 s.
  double ms_per_call(const std::function<void()> &f)
  {
    const double first = seconds(f);
    const unsigned int repeats = std::max(1u, std::min(200u, unsigned(0.5 / std::max(first, 1e-6))));
    return 1e3 * seconds([&] {
             for (unsigned int k = 0; k < repeats; ++k)
               f();
           }) / repeats;
  }
} // namespace

int main(int argc, char **argv)
{
  unsigned int max_vertices = 1100000;
  std::string  csv_name;
  benchmarks::CommandLine cli("lamella-benchmark",
                              "Cost of the foundation against mesh size on icospheres: mesh, FE setup, "
                              "assembly, explicit and Crank-Nicolson wave steps (doc/benchmark.md).");
  cli.count("--max-vertices", "largest icosphere", max_vertices, 1);
  cli.csv(csv_name, "the table (tools/run bench: doc/data/wave_benchmark.csv)");
  cli.parse(argc, argv);
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, dealii::numbers::invalid_unsigned_int);

  const double c2 = 1e-3, radius = 0.05;
  std::ofstream csv;
  if (!csv_name.empty())
    csv.open(csv_name);
  csv << "vertices,triangles,mesh_ms,fe_setup_ms,assembly_ms,explicit_step_ms,"
         "cn_direct_factor_ms,cn_direct_step_ms,cn_amg_setup_ms,cn_amg_step_ms\n";
  std::cout << "threads: " << dealii::MultithreadInfo::n_threads() << "\n"
            << std::setw(9) << "vertices" << std::setw(10) << "mesh" << std::setw(10) << "FE setup"
            << std::setw(10) << "assembly" << std::setw(10) << "explicit" << std::setw(10) << "LU fact."
            << std::setw(10) << "CN LU" << std::setw(10) << "AMG set" << std::setw(10) << "CN AMG"
            << "   [ms]\n";

  for (const unsigned int frequency : {10u, 16u, 32u, 64u, 128u, 256u, 320u})
    {
      if (10 * frequency * frequency + 2 > max_vertices)
        break;
      SurfaceMesh mesh;
      const double mesh_ms = 1e3 * seconds([&] {
                               mesh = icosphere({0, 0, 0}, radius, frequency);
                               validate_and_orient(mesh, "icosphere");
                             });
      std::unique_ptr<SurfaceFEM> fem;
      const double setup_ms = 1e3 * seconds([&] { fem = std::make_unique<SurfaceFEM>(mesh); });
      const double assembly_ms = ms_per_call([&] { fem->assemble(); });

      const double dt = 0.5 * explicit_stability_limit(*fem, c2, true, 50);
      Vector h(fem->n_dofs()), rate(fem->n_dofs());
      fem->interpolate(dealii::Functions::ConstantFunction<3>(500e-9), h);
      for (unsigned int i = 0; i < h.size(); ++i)
        h[i] += 1e-9 * mesh.vertices[i][0] * mesh.vertices[i][1] / (radius * radius);

      auto explicit_step = Registry<WaveIntegrator>::create("symplectic euler");
      explicit_step->initialize(*fem, c2, dt, true, {}, LinearSolverSettings());
      const double explicit_ms = ms_per_call([&] { explicit_step->step(h, rate); });

      LinearSolverSettings direct, amg;
      amg.method = "amg";
      amg.tolerance = 1e-10;
      auto cn_direct = Registry<WaveIntegrator>::create("crank nicolson");
      const double factor_ms =
        1e3 * seconds([&] { cn_direct->initialize(*fem, c2, 20 * dt, false, {}, direct); });
      const double cn_direct_ms = ms_per_call([&] { cn_direct->step(h, rate); });

      auto cn_amg = Registry<WaveIntegrator>::create("crank nicolson");
      const double amg_setup_ms =
        1e3 * seconds([&] { cn_amg->initialize(*fem, c2, 20 * dt, false, {}, amg); });
      const double cn_amg_ms = ms_per_call([&] { cn_amg->step(h, rate); });

      std::cout << std::setw(9) << mesh.n_vertices() << std::fixed << std::setprecision(2)
                << std::setw(10) << mesh_ms << std::setw(10) << setup_ms << std::setw(10) << assembly_ms
                << std::setw(10) << explicit_ms << std::setw(10) << factor_ms << std::setw(10)
                << cn_direct_ms << std::setw(10) << amg_setup_ms << std::setw(10) << cn_amg_ms
                << std::endl;
      csv << mesh.n_vertices() << "," << mesh.n_triangles() << "," << mesh_ms << "," << setup_ms
          << "," << assembly_ms << "," << explicit_ms << "," << factor_ms << "," << cn_direct_ms
          << "," << amg_setup_ms << "," << cn_amg_ms << "\n";
    }
  if (!csv_name.empty())
    std::cout << "wrote " << csv_name << "\n";
  return 0;
}
