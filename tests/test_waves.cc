// Verification of the thickness-wave stage (MODEL.md 4.1): convergence in
// space on a square with no-flux and with fixed-thickness wires and on a
// sphere, the temporal order of each integrator, and the explicit
// scheme's stability limit with how a run stops beyond it. Runs go through
// the shipped scenes with -s style overrides, like a user's study would.

#include <deal.II/base/mpi.h>

#include <lamella/app/simulation.h>
#include <lamella/base/errors.h>
#include <lamella/physics/thickness_waves.h>

#include "test_support.h"

#include <random>
#include <sstream>

using namespace lamella;
using namespace lamella::testing;

namespace
{
  const std::string square = std::string(LAMELLA_SOURCE_DIR) + "/prm/capillary_waves_square.prm";
  const std::string sphere = std::string(LAMELLA_SOURCE_DIR) + "/prm/capillary_waves_sphere.prm";

  double final_error(const std::string &scene, const std::vector<std::string> &overrides)
  {
    Simulation sim(scene, quiet(overrides));
    return sim.run().final.l2_error_nm;
  }

  void square_space()
  {
    // Half a period of the (2,1) mode, CN with a step small enough that the
    // time error is far below the space error on the finest mesh.
    std::vector<double> n, err;
    for (const unsigned int N : {8u, 16u, 32u, 64u})
      {
        n.push_back(N);
        err.push_back(final_error(square, {"Mesh/Rectangle/Subdivisions=" + std::to_string(N) + "," + std::to_string(N),
                                           "Simulation/End time=1.415", "Simulation/Time step=0.0025"}));
      }
    const auto p = convergence_table("Square, no-flux wires, (2,1) mode after half a period: RMS error [nm]",
                                     "waves_square_space.csv", "cells_per_side", n, err);
    check("square no-flux spatial order (16->32)", p[2] >= 1.9, p[2], ">= 1.9");
    check("square no-flux spatial order (32->64)", p[3] >= 1.9, p[3], ">= 1.9");
  }

  void square_fixed_wires()
  {
    // Fixed thickness on all wires: sine modes vanish there.
    const std::string mode = "eps*sin(2*pi*x/L)*sin(pi*y/L)";
    std::vector<double> n, err;
    for (const unsigned int N : {8u, 16u, 32u, 64u})
      {
        n.push_back(N);
        err.push_back(final_error(square, {"Mesh/Rectangle/Subdivisions=" + std::to_string(N) + "," + std::to_string(N),
                                           "Thickness waves/Fixed-thickness wires=1",
                                           "Initial conditions/Thickness=h0+" + mode,
                                           "Analytic solution/Thickness=h0+" + mode + "*cos(c*pi*sqrt(5)/L*t)",
                                           "Simulation/End time=1.415", "Simulation/Time step=0.0025"}));
      }
    const auto p = convergence_table("Square, fixed-thickness wires, sine (2,1) mode: RMS error [nm]",
                                     "waves_square_fixed_space.csv", "cells_per_side", n, err);
    check("square fixed-thickness spatial order (32->64)", p[3] >= 1.9, p[3], ">= 1.9");
  }

  void sphere_space()
  {
    std::vector<double> n, err;
    for (const unsigned int L : {2u, 3u, 4u, 5u})
      {
        n.push_back(1u << L);
        err.push_back(final_error(sphere, {"Mesh/Icosphere/Refinement level=" + std::to_string(L),
                                           "Simulation/End time=2.03", "Simulation/Time step=0.0025"}));
      }
    const auto p = convergence_table("Sphere, l=2 + l=3 modes after half an l=2 period: RMS error [nm]",
                                     "waves_sphere_space.csv", "frequency", n, err);
    check("sphere spatial order (8->16)", p[2] >= 1.9, p[2], ">= 1.9");
    check("sphere spatial order (16->32)", p[3] >= 1.9, p[3], ">= 1.9");
  }

  /// Final thickness of the square scene, 16x16, lumped mass, to t = 0.64 s.
  Vector square_run(const std::string &integrator, double dt)
  {
    Simulation sim(square, quiet({"Mesh/Rectangle/Subdivisions=16,16", "Thickness waves/Mass matrix=lumped",
                                  "Thickness waves/Integrator=" + integrator,
                                  "Simulation/End time=0.64", "Simulation/Time step=" + number(dt)}));
    sim.run();
    return sim.state().thickness;
  }

  void temporal_order()
  {
    Simulation probe(square, quiet({"Mesh/Rectangle/Subdivisions=16,16"}));
    const double limit = explicit_stability_limit(*probe.state().fem,
                                                  probe.state().material.wave_speed_squared(), true);
    // Steps per 0.64 s: the coarsest explicit one is below the limit.
    const unsigned int n0 = 1u << static_cast<unsigned int>(std::ceil(std::log2(0.64 / (0.5 * limit))));
    const Vector       reference = square_run("crank nicolson", 0.64 / (64 * 16 * n0));
    const auto         area      = std::sqrt(probe.state().fem->total_area());

    for (const std::string integrator : {"symplectic euler", "crank nicolson"})
      {
        std::vector<double> steps, err;
        for (unsigned int k = 0; k < 5; ++k)
          {
            const unsigned int n = n0 << k;
            Vector             diff = square_run(integrator, 0.64 / n);
            diff -= reference;
            steps.push_back(n);
            err.push_back(1e9 * std::sqrt(probe.state().fem->mass_matrix().matrix_norm_square(diff)) / area);
          }
        const std::string tag = integrator == "crank nicolson" ? "crank_nicolson" : "symplectic_euler";
        const auto p = convergence_table("Temporal convergence, " + integrator + " (square 16x16, t = 0.64 s): RMS difference to a fine-step reference [nm]",
                                         "waves_time_" + tag + ".csv", "steps", steps, err);
        if (integrator == "crank nicolson")
          check("crank nicolson temporal order", p.back() >= 1.9 && p.back() <= 2.1, p.back(), "2 (1.9..2.1)");
        else
          check("symplectic euler temporal order", p.back() >= 0.9 && p.back() <= 1.1, p.back(), "1 (0.9..1.1)");
      }
  }

  /// True if the explicit step stays bounded for many steps from random data.
  bool stays_bounded(const SurfaceFEM &fem, double c2, double dt)
  {
    auto integrator = Registry<WaveIntegrator>::create("symplectic euler");
    integrator->initialize(fem, c2, dt, true, {}, LinearSolverSettings());
    std::mt19937 random(11);
    std::uniform_real_distribution<double> u(-1, 1);
    Vector h(fem.n_dofs()), rate(fem.n_dofs());
    for (auto &x : h)
      x = 1e-9 * u(random);
    const double e0 = wave_energy(fem, c2, h, rate);
    for (unsigned int n = 0; n < 4000; ++n)
      integrator->step(h, rate);
    return wave_energy(fem, c2, h, rate) < 1e8 * e0;
  }

  void stability()
  {
    std::vector<double> n, measured, predicted;
    for (const unsigned int N : {8u, 16u, 32u, 64u})
      {
        Simulation   probe(square, quiet({"Mesh/Rectangle/Subdivisions=" + std::to_string(N) + "," + std::to_string(N)}));
        const auto  &fem = *probe.state().fem;
        const double c2  = probe.state().material.wave_speed_squared();
        const double estimate = explicit_stability_limit(fem, c2, true, 2000);
        double stable = 0.5 * estimate, unstable = 1.5 * estimate;
        check("N=" + std::to_string(N) + ": bracket is stable below, unstable above",
              stays_bounded(fem, c2, stable) && !stays_bounded(fem, c2, unstable), N, "bracketed");
        for (unsigned int k = 0; k < 14; ++k)
          {
            const double mid = 0.5 * (stable + unstable);
            (stays_bounded(fem, c2, mid) ? stable : unstable) = mid;
          }
        n.push_back(N);
        measured.push_back(stable);
        predicted.push_back(estimate);
        check("N=" + std::to_string(N) + ": measured limit / 2/(c sqrt(lambda_max))",
              std::abs(stable / estimate - 1) < 0.02, stable / estimate, "1 +- 0.02");
      }
    // The limit scales with the mesh size: order 1 in 1/h.
    const auto p = convergence_table("Largest stable explicit time step [s] (square film, lumped mass)",
                                     "waves_stability.csv", "cells_per_side", n, measured,
                                     {{"predicted", predicted}}, "dt_max");
    check("stability limit ~ h (order of dt_max in 1/h)", std::abs(p.back() - 1) < 0.1, p.back(), "1 +- 0.1");

    // Beyond the limit a run refuses to start, or (check off) is stopped
    // with a diagnosis naming the stage and step.
    const double dt = 1.2 * predicted[1];
    const std::vector<std::string> too_large = {"Mesh/Rectangle/Subdivisions=16,16",
                                                "Thickness waves/Integrator=symplectic euler",
                                                "Thickness waves/Mass matrix=lumped",
                                                "Simulation/Time step=" + number(dt),
                                                "Simulation/End time=" + number(2000 * dt)};
    try
      {
        Simulation sim(square, quiet(too_large));
        check("dt above the limit is refused", false, dt, "InputError");
      }
    catch (const InputError &e)
      {
        std::cout << "  message: " << e.what() << "\n";
        check("dt above the limit is refused", std::string(e.what()).find("exceeds the stability limit") != std::string::npos, dt, "InputError");
      }
    auto unchecked = too_large;
    unchecked.push_back("Thickness waves/Check stability limit=false");
    try
      {
        Simulation sim(square, quiet(unchecked));
        sim.run();
        check("unstable run is stopped", false, dt, "NumericalBreakdown");
      }
    catch (const NumericalBreakdown &e)
      {
        const std::string what = e.what();
        std::cout << "  message: " << what << "\n";
        check("unstable run is stopped with stage, step and the limit",
              what.find("stage 'thickness waves'") != std::string::npos && what.find("step ") == 0 &&
                what.find("stability limit") != std::string::npos,
              dt, "diagnosis");
      }
  }

  /// Symplectic Euler (h' += dt c^2 M^-1(-K h), then h += dt h') conserves
  /// the modified energy h'^T M h' + c^2 h^T K h - dt c^2 h^T K h' exactly:
  /// with v+ = v - dt M^-1 c^2 K h, both it and its update equal
  /// c^2 h^T K h + v+^T M v. Any change to the update (explicit Euler, a
  /// wrong factor, a slowly growing mode) breaks that identity.
  double modified_energy(const SurfaceFEM &fem, double c2, double dt, const Vector &h,
                         const Vector &rate)
  {
    Vector Kh(h.size());
    fem.stiffness_matrix().vmult(Kh, h);
    double kinetic = 0;
    for (unsigned int i = 0; i < h.size(); ++i)
      kinetic += fem.lumped_mass()[i] * rate[i] * rate[i];
    return kinetic + c2 * (h * Kh) - dt * c2 * (rate * Kh);
  }

  void energy_and_mass()
  {
    // Crank-Nicolson conserves the discrete wave energy and the film mass.
    Simulation sim(square, quiet({"Simulation/End time=2.83", "Simulation/Time step=0.01"}));
    const RunSummary s = sim.run();
    const std::string over = " over " + std::to_string(s.steps) + " steps";
    const double     drift = std::abs(s.final.wave_energy - s.initial.wave_energy) / s.initial.wave_energy;
    check("crank nicolson: relative wave energy drift" + over, drift < 1e-10, drift, "< 1e-10");
    check("crank nicolson: relative mass drift" + over, s.final.mass_drift < 1e-12, s.final.mass_drift, "< 1e-12");

    const double dt = 0.01;
    Simulation explicit_sim(square, quiet({"Thickness waves/Integrator=symplectic euler",
                                           "Thickness waves/Mass matrix=lumped",
                                           "Simulation/End time=2.83", "Simulation/Time step=" + number(dt)}));
    const SurfaceFEM &fem = *explicit_sim.state().fem;
    const double      c2  = explicit_sim.state().material.wave_speed_squared();
    const double      i0  = modified_energy(fem, c2, dt, explicit_sim.state().thickness,
                                            explicit_sim.state().thickness_rate);
    const RunSummary e = explicit_sim.run();
    const std::string e_over = " over " + std::to_string(e.steps) + " steps";
    check("symplectic euler: relative mass drift" + e_over, e.final.mass_drift < 1e-12, e.final.mass_drift, "< 1e-12");
    const double i1 = modified_energy(fem, c2, dt, explicit_sim.state().thickness,
                                      explicit_sim.state().thickness_rate);
    const double i_drift = std::abs(i1 - i0) / i0;
    check("symplectic euler: relative drift of its conserved modified energy" + e_over, i_drift < 1e-10,
          i_drift, "< 1e-10 (round-off)");
    // The plain energy only oscillates around it, by O(omega dt) = 2 %.
    const double e_drift = std::abs(e.final.wave_energy - e.initial.wave_energy) / e.initial.wave_energy;
    check("symplectic euler: relative wave energy error after one period", e_drift < 0.02, e_drift, "< 0.02");
  }
} // namespace

int main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, dealii::numbers::invalid_unsigned_int);
  return run_cases(argc, argv,
                   {{"square_space", square_space},
                    {"square_fixed_wires", square_fixed_wires},
                    {"sphere_space", sphere_space},
                    {"temporal_order", temporal_order},
                    {"stability", stability},
                    {"energy_and_mass", energy_and_mass}});
}
