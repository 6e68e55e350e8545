// A long run (doc/reliability.md): prm/sphere_swirl.prm for 10^5 steps,
// sampled every --sample steps for the film's mass drift, its flow kinetic
// and wave energy, the thickness range, the process's memory (resident and
// peak, /proc/self/status) and the wall time per step. Memory must not grow
// with the number of steps; the program says whether it did. Not a test:
// it takes about an hour on 2 cores (tools/run long-run runs it niced, with
// --csv doc/data/long_run.csv; without --csv the samples are printed only).
//
//   lamella-long-run [--source-dir DIR] [--csv FILE] [--steps N] [--sample K]

#include <deal.II/base/mpi.h>

#include <lamella/app/simulation.h>
#include <lamella/io/diagnostics.h>

#include "benchmark_options.h"

#include <chrono>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>

using namespace lamella;

namespace
{
  /// A field of /proc/self/status in MB ("VmRSS", "VmHWM").
  double status_mb(const std::string &field)
  {
    std::ifstream in("/proc/self/status");
    std::string   line;
    while (std::getline(in, line))
      if (line.rfind(field + ":", 0) == 0)
        return std::stod(line.substr(field.size() + 1)) / 1024.; // kB
    return -1;
  }

  /// 1/2 rho sum_T |T| h_T |u_T|^2 [J]: the flow's kinetic energy.
  double kinetic_energy(const FilmState &state)
  {
    const SurfaceFEM &fem = *state.fem;
    double            e   = 0;
    for (unsigned int t = 0; t < fem.n_cells(); ++t)
      {
        const auto  &v   = fem.cell_dofs(t);
        const double h_T = (state.thickness[v[0]] + state.thickness[v[1]] + state.thickness[v[2]]) / 3;
        e += fem.cell_areas()[t] * h_T * state.velocity[t].norm_square();
      }
    return 0.5 * state.material.density * e;
  }
} // namespace

int main(int argc, char **argv)
{
  std::string  source = ".", csv_file;
  unsigned int steps = 100000, sample = 1000;
  benchmarks::CommandLine cli("lamella-long-run",
                              "prm/sphere_swirl.prm for many steps: mass drift, energies, thickness "
                              "range, memory and ms per step every --sample steps (doc/reliability.md).");
  cli.source_dir(source);
  cli.csv(csv_file, "the samples (tools/run long-run: doc/data/long_run.csv)");
  cli.count("--steps", "steps of 0.01 s", steps, 1);
  cli.count("--sample", "steps between samples", sample, 1);
  cli.parse(argc, argv);
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, dealii::numbers::invalid_unsigned_int);

  const double dt = 0.01; // the scene's step
  std::ostringstream end;
  end.precision(17);
  end << steps * dt;
  Simulation sim(source + "/prm/sphere_swirl.prm",
                 {"Simulation/End time=" + end.str(), "Output/Directory=",
                  "Output/Diagnostics interval=0", "Output/Progress=false"});
  const Diagnostics diagnostics(sim.state());

  std::ofstream csv;
  if (!csv_file.empty())
    csv.open(csv_file);
  csv << "step,time,relative_mass_drift,min_thickness_nm,max_thickness_nm,kinetic_energy_J,"
         "wave_energy,max_speed,rss_mb,peak_rss_mb,ms_per_step\n";
  using Clock = std::chrono::steady_clock;
  auto       lap    = Clock::now();
  double     first_ms = -1, last_ms = 0, first_rss = 0, last_rss = 0;
  const auto record = [&](const FilmState &state, double ms) {
    const DiagnosticsRow row = diagnostics.measure(state, nullptr);
    const double         rss = status_mb("VmRSS"), peak = status_mb("VmHWM");
    csv << row.step << ',' << std::setprecision(10) << row.time << ',' << row.mass_drift << ','
        << row.min_thickness_nm << ',' << row.max_thickness_nm << ',' << kinetic_energy(state) << ','
        << row.wave_energy << ',' << row.max_speed << ',' << rss << ',' << peak << ',' << ms
        << std::endl;
    std::cout << "step " << row.step << ": drift " << row.mass_drift << ", h " << row.min_thickness_nm
              << ".." << row.max_thickness_nm << " nm, RSS " << rss << " MB (peak " << peak << "), "
              << ms << " ms/step" << std::endl;
    return rss;
  };
  record(sim.state(), 0);
  sim.observe_steps([&](const FilmState &state) {
    if (state.step % sample != 0)
      return;
    const auto   now = Clock::now();
    const double ms  = 1e3 * std::chrono::duration<double>(now - lap).count() / sample;
    const double rss = record(state, ms);
    if (first_ms < 0)
      {
        first_ms  = ms;
        first_rss = rss;
      }
    last_ms  = ms;
    last_rss = rss;
    lap      = Clock::now(); // sampling is not part of the step time
  });
  const RunSummary s = sim.run();
  std::cout << "sphere_swirl, " << sim.state().mesh.n_vertices() << " vertices, " << s.steps
            << " steps in " << s.wall_time << " s\n"
            << "  relative mass drift " << s.final.mass_drift << "\n"
            << "  ms per step: first " << sample << " steps " << first_ms << ", last " << sample << " steps "
            << last_ms << "\n"
            << "  resident memory after " << sample << " steps " << first_rss << " MB, at the end "
            << last_rss << " MB (growth " << last_rss - first_rss << " MB), peak "
            << status_mb("VmHWM") << " MB\n"
            << "  CSV: " << (csv_file.empty() ? "none (no --csv)" : csv_file) << "\n";
  return 0;
}
