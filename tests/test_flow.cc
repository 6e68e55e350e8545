// Verification of film flow on static surfaces (MODEL.md sections 3-4):
// the draining equilibrium and the exact draining transient for the
// coupled scheme (space and time), the split scheme on the same case, film
// mass over 1000 steps, and the stability of each scheme. Runs go through
// the shipped Newton-pattern scene with -s overrides.

#include <deal.II/base/mpi.h>

#include <lamella/app/simulation.h>
#include <lamella/base/errors.h>
#include <lamella/physics/film_forces.h>

#include "test_support.h"

#include <deal.II/base/function_parser.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iterator>
#include <sstream>
#include <tuple>

#include <unistd.h>

using namespace lamella;
using namespace lamella::testing;

namespace
{
  const std::string newton = std::string(LAMELLA_SOURCE_DIR) + "/prm/newton_pattern.prm";

  /// The scene on a structured vertical rectangle (10 cm, N x N), quiet.
  std::vector<std::string> draining(unsigned int N, std::vector<std::string> more = {})
  {
    std::vector<std::string> o = {"Mesh/Source=rectangle",
                                  "Mesh/Rectangle/Subdivisions=" + std::to_string(N) + "," + std::to_string(N)};
    o.insert(o.end(), more.begin(), more.end());
    return quiet(o);
  }

  // The first draining mode about the equilibrium (MODEL.md 4.3), z up,
  // g = -9.81: phi_1 = exp(a z)(cos kz + B sin kz), a = g/(2c^2), k = pi/L,
  // B = (g/c^2 - a)/k, lambda_1 = c^2 k^2 + g^2/(4c^2); amplitude
  // a_1(t) = exp(-gamma t/2)(cos wt + gamma/(2w) sin wt), w^2 = lambda_1 - gamma^2/4.
  const std::string c2 = "(c^2)";
  const std::string a_ = "(-g/(2*" + c2 + "))";
  const std::string k_ = "(pi/L)";
  const std::string B_ = "((-g/" + c2 + "-" + a_ + ")/" + k_ + ")";
  const std::string phi1 = "exp(" + a_ + "*z)*(cos(" + k_ + "*z)+" + B_ + "*sin(" + k_ + "*z))";
  const std::string lambda1 = "(" + c2 + "*" + k_ + "^2+g^2/(4*" + c2 + "))";
  const std::string omega = "sqrt(" + lambda1 + "-G^2/4)";
  const std::string amplitude = "exp(-G*t/2)*(cos(" + omega + "*t)+G/(2*" + omega + ")*sin(" + omega + "*t))";
  const std::string equilibrium = "H*(L*g/c^2)*exp(-z*g/c^2)/(1-exp(-L*g/c^2))";

  std::vector<std::string> transient(double gamma, double eps)
  {
    return {"Initial conditions/Function constants=H=500, L=0.1, g=9.81, G=" + number(gamma) + ", E=" + number(eps),
            "Initial conditions/Thickness=" + equilibrium + "+E*" + phi1,
            "Analytic solution/Thickness=" + equilibrium + "+E*" + amplitude + "*" + phi1,
            "Film flow/Damping rate=" + number(gamma), "Advection/Method=none"};
  }

  void draining_equilibrium()
  {
    // Critically damped-ish drag: the film settles in well under a second.
    std::vector<double> n, coupled, split_error, split_range;
    for (const unsigned int N : {8u, 16u, 32u, 64u})
      {
        Simulation sim(newton, draining(N, {"Film flow/Damping rate=40", "Simulation/End time=2",
                                            "Simulation/Time step=0.005"}));
        const RunSummary s = sim.run();
        n.push_back(N);
        coupled.push_back(s.final.l2_error_nm);
      }
    auto p = convergence_table("Draining equilibrium, coupled scheme (10 cm vertical film, l = 3 cm): RMS error vs h0 exp(-z/l) [nm]",
                               "draining_equilibrium_coupled.csv", "cells_per_side", n, coupled);
    check("coupled: equilibrium order (16->32)", p[2] >= 1.8, p[2], ">= 1.8");
    check("coupled: equilibrium order (32->64)", p[3] >= 1.8, p[3], ">= 1.8");
    check("coupled: equilibrium error on 64x64 below 1 nm", coupled.back() < 1, coupled.back(), "< 1 nm");

    // The paper's strong wire condition (normal velocity removed in wire
    // triangles) on the same case: it converges, but more slowly.
    std::vector<double> strong;
    for (const unsigned int N : {8u, 16u, 32u, 64u})
      {
        Simulation sim(newton, draining(N, {"Film flow/Damping rate=40", "Film flow/Wire condition=strong",
                                            "Simulation/End time=2", "Simulation/Time step=0.005"}));
        strong.push_back(sim.run().final.l2_error_nm);
      }
    p = convergence_table("Draining equilibrium, coupled scheme, strong wire condition: RMS error [nm]",
                          "draining_equilibrium_coupled_strong_wires.csv", "cells_per_side", n, strong);
    check("coupled, strong wires: converges (order > 1)", p[3] > 1, p[3], "> 1");
    check("coupled, strong wires: less accurate than weak on 64x64", strong.back() > coupled.back(),
          strong.back(), "> weak");

    // The split scheme on the same case (explicit waves: dt below its limit).
    for (const unsigned int N : {8u, 16u, 32u})
      {
        Simulation sim(newton, draining(N, {"Film flow/Scheme=split", "Film flow/Damping rate=40",
                                            "Simulation/End time=2", "Simulation/Time step=0.001"}));
        const RunSummary s = sim.run();
        split_error.push_back(s.final.l2_error_nm);
        split_range.push_back(s.final.max_thickness_nm - s.final.min_thickness_nm);
      }
    std::vector<double> n3(n.begin(), n.begin() + 3);
    convergence_table("Draining equilibrium, split scheme (paper): RMS error vs the exponential [nm]; max-min thickness [nm]",
                      "draining_equilibrium_split.csv", "cells_per_side", n3, split_error,
                      {{"thickness_range_nm", split_range}});
    // MODEL.md: the projection removes gravity from a flat uniform film.
    check("split: a flat film does not drain (max-min thickness < 1 nm of 500)",
          split_range.back() < 1, split_range.back(), "< 1 nm");
    check("split: far from the exponential (error > 100 nm)", split_error.back() > 100, split_error.back(), "> 100 nm");
  }

  void draining_transient()
  {
    const double gamma = 2, eps = 5; // perturbation of 5 nm on ~500 nm: linear regime
    // Space, at a step small enough for the finest mesh.
    std::vector<double> n, err;
    for (const unsigned int N : {8u, 16u, 32u})
      {
        auto o = draining(N, transient(gamma, eps));
        o.push_back("Simulation/End time=0.1");
        o.push_back("Simulation/Time step=0.00001");
        Simulation sim(newton, o);
        n.push_back(N);
        err.push_back(sim.run().final.l2_error_nm);
      }
    auto p = convergence_table("Draining transient (first mode, 5 nm, gamma = 2/s) at t = 0.1 s, dt = 1e-5 s: RMS error vs exact [nm]",
                               "draining_transient_space.csv", "cells_per_side", n, err);
    check("coupled: transient spatial order (16->32)", p[2] >= 1.7, p[2], ">= 1.7");

    // Time, on the 16x16 mesh against a run with 64x more steps (the
    // mesh's own spatial error would hide the time error otherwise).
    const auto final_thickness = [&](unsigned int steps) {
      auto o = draining(16, transient(gamma, eps));
      o.push_back("Simulation/End time=0.1");
      o.push_back("Simulation/Time step=" + number(0.1 / steps));
      Simulation sim(newton, o);
      sim.run();
      return sim.state().thickness;
    };
    const Simulation probe(newton, draining(16));
    const auto      &fem       = *probe.state().fem;
    const Vector     reference = final_thickness(51200);
    std::vector<double> steps, terr;
    for (const unsigned int n_steps : {200u, 400u, 800u, 1600u})
      {
        Vector h = final_thickness(n_steps);
        h -= reference;
        steps.push_back(n_steps);
        terr.push_back(1e9 * std::sqrt(fem.mass_matrix().matrix_norm_square(h) / fem.total_area()));
      }
    p = convergence_table("Draining transient, 16x16, t = 0.1 s: RMS difference to a 51200-step run [nm]",
                          "draining_transient_time.csv", "steps", steps, terr);
    check("coupled: transient temporal order (first order, finest pair)", p.back() >= 0.9 && p.back() <= 1.2,
          p.back(), "~1");
  }

  /// Issue 9 item 2: the trapezoidal coupled step is second order in dt.
  /// (a) The exact transient (linear regime) on 16x16 against a run with
  /// many more steps, for both time integrations. (b) Draining from the
  /// uniform film (nonlinear: h changes by 100 % at the top), where the
  /// thickness coefficients at the old time would make it first order:
  /// the midpoint extrapolation keeps it second.
  void second_order_time()
  {
    const double gamma = 2, eps = 5;
    const auto run = [&](std::vector<std::string> o, unsigned int steps, double end) {
      o.push_back("Simulation/End time=" + number(end));
      o.push_back("Simulation/Time step=" + number(end / steps));
      Simulation sim(newton, draining(16, o));
      sim.run();
      return sim.state().thickness;
    };
    const Simulation probe(newton, draining(16));
    const auto      &fem = *probe.state().fem;
    const auto rms_difference = [&](Vector h, const Vector &reference) {
      h -= reference;
      return 1e9 * std::sqrt(fem.mass_matrix().matrix_norm_square(h) / fem.total_area());
    };
    const std::vector<std::string> trapezoidal = {"Coupled scheme/Time integration=trapezoidal"};
    struct Study
    {
      std::string              name, csv;
      std::vector<std::string> overrides;
      double                   end;
    };
    auto linear = transient(gamma, eps);
    auto nonlinear = std::vector<std::string>{"Film flow/Damping rate=10", "Advection/Method=none",
                                              "Analytic solution/Thickness="};
    const std::vector<Study> studies = {
      {"exact transient (5 nm mode, gamma = 2/s) at t = 0.1 s", "transient", linear, 0.1},
      {"draining from the uniform film (gamma = 10/s) at t = 0.2 s", "nonlinear", nonlinear, 0.2}};
    for (const Study &study : studies)
      {
        auto with_trapezoidal = study.overrides;
        with_trapezoidal.insert(with_trapezoidal.end(), trapezoidal.begin(), trapezoidal.end());
        auto with_bdf = study.overrides;
        with_bdf.push_back("Coupled scheme/Time integration=tr-bdf2");
        const Vector reference = run(with_trapezoidal, 25600, study.end);
        std::vector<double> steps, euler, trapezoid, bdf;
        for (const unsigned int n_steps : {100u, 200u, 400u, 800u})
          {
            steps.push_back(n_steps);
            euler.push_back(rms_difference(run(study.overrides, n_steps, study.end), reference));
            trapezoid.push_back(rms_difference(run(with_trapezoidal, n_steps, study.end), reference));
            bdf.push_back(rms_difference(run(with_bdf, n_steps, study.end), reference));
          }
        const auto p = convergence_table("Time integration, " + study.name +
                                           ", 16x16: RMS difference to a 25600-step trapezoidal run [nm]; "
                                           "backward euler and tr-bdf2 beside it",
                                         "time_integration_" + study.csv + ".csv", "steps", steps, trapezoid,
                                         {{"backward_euler", euler}, {"tr_bdf2", bdf}}, "trapezoidal");
        const auto q = orders(steps, euler), r = orders(steps, bdf);
        std::cout << "  backward euler orders: " << q[1] << ", " << q[2] << ", " << q[3] << "; tr-bdf2 orders: " << r[1]
                  << ", " << r[2] << ", " << r[3] << "\n";
        for (unsigned int k = 1; k < p.size(); ++k)
          {
            const std::string pair = " (" + std::to_string(int(steps[k - 1])) + "->" + std::to_string(int(steps[k])) +
                                     " steps)";
            check("trapezoidal: temporal order, " + study.name + pair, p[k] >= 1.9, p[k], ">= 1.9");
            check("tr-bdf2: temporal order, " + study.name + pair, r[k] >= 1.9, r[k], ">= 1.9");
          }
        // (Pre-asymptotic on the nonlinear study: 0.77-0.81 measured.)
        check("backward euler: first order on the same study (finest pair)", q.back() > 0.7 && q.back() < 1.2,
              q.back(), "0.7 .. 1.2");
        check("trapezoidal more accurate than backward euler at 100 steps", trapezoid[0] < 0.2 * euler[0],
              trapezoid[0] / euler[0], "< 0.2");
        check("tr-bdf2 more accurate than backward euler at 100 steps", bdf[0] < 0.2 * euler[0], bdf[0] / euler[0],
              "< 0.2");
      }
  }

  /// The stability function of one step of each time integration for the
  /// drag mode u' = -gamma u, z = -gamma dt: backward Euler 1/(1 - z),
  /// trapezoidal (1 + z/2)/(1 - z/2), and TR-BDF2 with first stage g: the
  /// trapezoidal rule over g dt, then y+ = (y1 - (1-g)^2 y)/(g(2-g)) + w z y+,
  /// w = (1-g)/(2-g).
  double drag_step(const std::string &integration, double z, double g = 2 - std::sqrt(2.))
  {
    if (integration == "backward euler")
      return 1 / (1 - z);
    if (integration == "trapezoidal")
      return (1 + z / 2) / (1 - z / 2);
    const double y1 = (1 + g * z / 2) / (1 - g * z / 2), w = (1 - g) / (2 - g);
    return (y1 - (1 - g) * (1 - g)) / (g * (2 - g)) / (1 - w * z);
  }

  /// TR-BDF2's constant g = 2 - sqrt 2 (issue 16): it fixes the method's
  /// error constant and its damping of stiff modes, which a drag mode shows
  /// alone. On a prism tube (a closed polygon of flat facets, open at both
  /// ends) the azimuthal flow of uniform speed has zero weak divergence to
  /// round-off (unfolded about the tube's edges it is one uniform field,
  /// parallel to the wires), so with a uniform film and no gravity h stays
  /// uniform and one step multiplies u by the stability function R(z) of
  /// the drag, z = -gamma dt. Measured against R for each integration at
  /// z = -0.1 (the error constant (R - e^z)/z^3) and z = -3, -50 (stiff:
  /// R ~ K/z with K = (1 + (1-g)^2)/(g(1-g)) for TR-BDF2 as z -> -inf), to
  /// 1e-10. The constant is where both are smallest, so they move little
  /// near it, but far more than 1e-10: g = 1/2 is 3 % off in the error
  /// constant and in R(-50), g = 1 - 1/sqrt 2 (SDIRK's) 44 % in R(-50).
  void tr_bdf2_constant()
  {
    const std::string dir = (std::filesystem::temp_directory_path() /
                             ("lamella-drag-" + std::to_string(::getpid()))).string();
    std::filesystem::create_directories(dir);
    {
      // 12 facets of a 2 cm tube, 4 cm high, 4 rows.
      std::ofstream obj(dir + "/tube.obj");
      obj.precision(17); // flat facets: no rounding of the vertices
      const unsigned int sides = 12, rows = 4;
      for (unsigned int j = 0; j <= rows; ++j)
        for (unsigned int i = 0; i < sides; ++i)
          obj << "v " << 0.02 * std::cos(2 * M_PI * i / sides) << " " << 0.02 * std::sin(2 * M_PI * i / sides) << " "
              << 0.04 * j / rows << "\n";
      for (unsigned int j = 0; j < rows; ++j)
        for (unsigned int i = 0; i < sides; ++i)
          {
            const unsigned int a = j * sides + i + 1, b = j * sides + (i + 1) % sides + 1;
            obj << "f " << a << " " << b << " " << b + sides << "\nf " << a << " " << b + sides << " " << a + sides
                << "\n";
          }
    }
    const double dt = 0.01, g_exact = 2 - std::sqrt(2.);
    for (const std::string integration : {"backward euler", "trapezoidal", "tr-bdf2"})
      for (const double z : {-0.1, -3., -50.})
        {
          Simulation sim(newton, quiet({"Mesh/Source=file", "Mesh/File/File name=" + dir + "/tube.obj",
                                        "Physics/Gravity=0, 0, 0", "Advection/Method=none",
                                        "Initial conditions/Thickness=500", "Initial conditions/Velocity=-y; x; 0",
                                        "Analytic solution/Thickness=", "Film flow/Damping rate=" + number(-z / dt),
                                        "Coupled scheme/Time integration=" + integration,
                                        "Simulation/Time step=" + number(dt), "Simulation/End time=" + number(dt)}));
          const std::vector<Tangent> u0 = sim.state().velocity;
          sim.run();
          // Per triangle: u+ along u0, |u+| / |u0|; the worst departure
          // from R over the triangles, and from a uniform film.
          const double exact = drag_step(integration, z);
          double       worst = 0, ratio = 0;
          for (unsigned int t = 0; t < u0.size(); ++t)
            {
              ratio = sim.state().velocity[t] * u0[t] / u0[t].norm_square();
              worst = std::max({worst, std::abs(ratio / exact - 1),
                                (sim.state().velocity[t] - ratio * u0[t]).norm() / u0[t].norm()});
            }
          const double h_range = sim.state().thickness.linfty_norm() - *std::min_element(sim.state().thickness.begin(),
                                                                                            sim.state().thickness.end());
          std::string label = integration + ", z = " + text(z) + ": one step multiplies u by R(z) = " + text(exact);
          if (integration == "tr-bdf2")
            label += " (g = 1/2 would give " + text(drag_step(integration, z, 0.5)) + ", g = 1 - 1/sqrt 2 " +
                     text(drag_step(integration, z, 1 - 1 / std::sqrt(2.))) + ")";
          check(label, worst < 1e-10 && h_range < 1e-12 * 500e-9, worst, "< 1e-10 (relative; h uniform to 1e-12)");
          if (integration == "tr-bdf2" && z == -0.1)
            {
              const double e = std::exp(z), measured = (ratio - e) / (z * z * z), expected = (exact - e) / (z * z * z);
              std::cout << "  tr-bdf2 error constant (R - e^z)/z^3 at z = -0.1: " << measured << " (g = 2 - sqrt 2: "
                        << expected << "; g = 1/2: " << (drag_step(integration, z, 0.5) - e) / (z * z * z)
                        << "; trapezoidal: " << (drag_step("trapezoidal", z) - e) / (z * z * z) << ")\n";
              check("tr-bdf2: error constant of g = 2 - sqrt 2", std::abs(measured / expected - 1) < 1e-6, measured,
                    text(expected) + " +- 1e-6 (relative)");
            }
          if (integration == "tr-bdf2" && z == -50.)
            {
              const double K = (1 + (1 - g_exact) * (1 - g_exact)) / (g_exact * (1 - g_exact));
              std::cout << "  tr-bdf2 stiff damping: R(-50) * (-50) = " << ratio * z << " (K = " << K
                        << " as z -> -inf; backward euler 1)\n";
            }
        }
    std::filesystem::remove_all(dir);
  }

  /// Issue 9 item 3: the upwind (positivity-preserving) thickness flux.
  /// Far beyond the centred flux's limit (~0.04 s under gravity, Mach ~1.4)
  /// the thickness stays >= 0 with the mass per component conserved; a
  /// film drained to nearly nothing at the top stays non-negative without
  /// a floor. The centred flux breaks down on the same runs.
  void positivity()
  {
    const std::vector<std::string> upwind = {"Coupled scheme/Thickness flux=upwind"};
    const auto run = [](const std::string &scene, std::vector<std::string> o, bool flux_upwind) {
      if (flux_upwind)
        o.push_back("Coupled scheme/Thickness flux=upwind");
      Simulation   sim(scene, quiet(o));
      unsigned int n_components = 0;
      const auto   component    = vertex_components(sim.state().mesh, n_components);
      const auto   before       = component_masses(sim.state(), component, n_components);
      // The upwind solve's round-off is put back by scaling: asserted is
      // that it is round-off, before it is applied.
      double fixup = 0;
      sim.observe_steps([&fixup](const FilmState &f) { fixup = std::max(fixup, f.report.mass_fixup); });
      const RunSummary s        = sim.run();
      const auto   after        = component_masses(sim.state(), component, n_components);
      double       drift        = 0;
      for (unsigned int c = 0; c < n_components; ++c)
        drift = std::max(drift, std::abs(after[c] - before[c]) / before[c]);
      double lowest = sim.state().thickness[0];
      for (const double h : sim.state().thickness)
        lowest = std::min(lowest, h);
      check(std::string(flux_upwind ? "upwind" : "centred") + ", " + scene.substr(scene.rfind('/') + 1) + " (" +
              std::to_string(s.steps) + " steps): largest mass put-back of a step",
            fixup < 1e-11, fixup, "< 1e-11 (round-off of a direct solve whose matrix has c^2 dt^2 / cell^2 ~ 1e4)");
      return std::make_tuple(s, drift, lowest);
    };
    // The Newton scene (gmsh frame, semi-Lagrangian advection) stirred, at
    // 10x (0.4 s) and 25x (1 s) the centred limit, 100 steps each.
    for (const double dt : {0.4, 1.0})
      {
        const std::vector<std::string> o = {"Initial conditions/Velocity=0.05*sin(31.4*z); 0; 0.05*sin(31.4*x)",
                                            "Simulation/Time step=" + number(dt),
                                            "Simulation/End time=" + number(100 * dt)};
        const auto [s, drift, lowest] = run(newton, o, true);
        const std::string label = "upwind, Newton scene stirred, dt = " + number(dt) + " s";
        check(label + ": 100 steps", s.steps == 100 && s.status == "completed", s.steps, "100");
        check(label + ": min h >= 0 [nm]", lowest >= 0, 1e9 * lowest, ">= 0");
        check(label + ": relative mass drift", drift < 1e-12, drift, "< 1e-12");
        std::cout << "  " << label << ": thickness " << s.final.min_thickness_nm << ".." << s.final.max_thickness_nm
                  << " nm, error vs the exponential " << s.final.l2_error_nm << " nm\n";
        try
          {
            run(newton, o, false);
            check("centred, Newton scene stirred, dt = " + number(dt) + " s: breaks down", false, 0,
                  "NumericalBreakdown");
          }
        catch (const NumericalBreakdown &)
          {
            check("centred, Newton scene stirred, dt = " + number(dt) + " s: breaks down (the option matters)",
                  true, dt, "NumericalBreakdown");
          }
      }
    // Mach 6 on the swirl scene (level 4), where the centred flux breaks
    // down within 43 steps (test_flow.subsonic).
    const std::string swirl = std::string(LAMELLA_SOURCE_DIR) + "/prm/sphere_swirl.prm";
    const auto [s, drift, lowest] =
      run(swirl, {"Mesh/Icosphere/Refinement level=4", "Initial conditions/Function constants=R=0.05, W=4.6",
                  "Simulation/End time=3"}, true);
    const double mach = s.initial.max_speed / std::sqrt(1.0 / 1000);
    check("upwind, swirl: initial Mach number", mach >= 6, mach, ">= 6");
    check("upwind, swirl at Mach 6: 300 steps", s.steps == 300, s.steps, "300");
    check("upwind, swirl at Mach 6: min h >= 0 [nm]", lowest >= 0, 1e9 * lowest, ">= 0");
    check("upwind, swirl at Mach 6: relative mass drift", drift < 1e-12, drift, "< 1e-12");
    // Draining at a huge step empties the top of the frame: thickness near
    // zero there, never below, and no mass added.
    const auto [t, t_drift, t_lowest] =
      run(newton, {"Physics/Gravity=0, 0, -98.1", "Simulation/Time step=1", "Simulation/End time=50"}, true);
    std::cout << "  upwind, 10 g, dt = 1 s: thinnest " << 1e9 * t_lowest << " nm of " << t.final.max_thickness_nm
              << " nm\n";
    check("upwind, 10 g, dt = 1 s: top drained below 1 % of the mean thickness, min h >= 0",
          t_lowest >= 0 && t_lowest < 5e-9, 1e9 * t_lowest, "0 <= h < 5 nm");
    check("upwind, 10 g, dt = 1 s: relative mass drift", t_drift < 1e-12, t_drift, "< 1e-12");

    // Combinations that would lose positivity are refused, naming the entry.
    for (const auto &[entry, value] : {std::make_pair("Linear solver/Method", "cg"),
                                       std::make_pair("Film flow/Mass matrix", "consistent"),
                                       std::make_pair("Coupled scheme/Time integration", "tr-bdf2")})
      try
        {
          Simulation sim(newton, quiet({"Coupled scheme/Thickness flux=upwind", std::string(entry) + "=" + value}));
          check(std::string("upwind with ") + entry + " = " + value + ": refused", false, "it ran");
        }
      catch (const InputError &e)
        {
          const std::string what  = e.what();
          const std::string named = std::string(entry).substr(std::string(entry).find('/') + 1);
          check(std::string("upwind with ") + entry + " = " + value + ": one-line error naming the entry",
                what.find(named) != std::string::npos && what.find('\n') == std::string::npos, what);
        }
  }

  /// Film mass over 1000 steps of the Newton scene (gmsh mesh,
  /// semi-Lagrangian advection). The coupled scheme conserves mass by its
  /// form (1^T K = 0, 1^T D = 0, TR-BDF2's combination sums to one) and
  /// puts back what round-off leaves every step, so the drift after the
  /// put-back proves nothing. Asserted instead: the put-back itself, before
  /// it is applied (the largest StepReport::mass_fixup over the steps), is
  /// round-off; and with it off (Coupled scheme/Mass put-back = false) the
  /// mass still holds, for every time integration and the upwind flux. The
  /// split scheme's correction is no round-off (semi-Lagrangian h is not
  /// conservative): its size per step is bounded, and without it the mass
  /// drifts.
  void mass()
  {
    const auto run = [](const std::vector<std::string> &o) {
      Simulation sim(newton, quiet(o));
      return run_watching_mass(sim);
    };
    const std::vector<std::string> coupled_steps = {"Simulation/Time step=0.001", "Simulation/End time=1"};
    std::ofstream csv(results_file("mass_drift.csv"));
    csv << "case,relative_drift_1000_steps,largest_fixup_per_step\n";
    const auto record = [&](const std::string &name, const MassRecord &m) {
      std::string key = name; // a CSV cell: words joined by '_'
      for (char &c : key)
        c = (c == ' ' || c == ',' || c == '-') ? '_' : c;
      key.erase(std::unique(key.begin(), key.end(), [](char a, char b) { return a == '_' && b == '_'; }), key.end());
      csv << key << "," << m.drift << "," << m.fixup << "\n";
      check(name + ": 1000 steps", m.steps == 1000, m.steps, "1000");
    };
    for (const std::string advection : {"semi-lagrangian", "bfecc"})
      {
        auto o = coupled_steps;
        o.push_back("Advection/Method=" + advection);
        const MassRecord m = run(o);
        record("coupled_" + advection, m);
        check("coupled + " + advection + ": largest mass put-back of a step, before it is applied", m.fixup < 1e-13,
              m.fixup, "< 1e-13 (round-off)");
        check("coupled + " + advection + ": relative mass drift over 1000 steps", m.drift < 1e-12, m.drift, "< 1e-12");
      }
    for (const std::string option : {"Coupled scheme/Time integration=backward euler",
                                     "Coupled scheme/Time integration=trapezoidal",
                                     "Coupled scheme/Time integration=tr-bdf2", "Coupled scheme/Thickness flux=upwind"})
      {
        auto o = coupled_steps;
        o.insert(o.end(), {option, "Coupled scheme/Mass put-back=false"});
        const MassRecord  m    = run(o);
        const std::string name = option.substr(option.find('=') + 1) + ", no put-back";
        record(name, m);
        // (Measured even when not applied.)
        check(name + ": largest mass correction a step would need", m.fixup < 1e-13, m.fixup, "< 1e-13 (round-off)");
        check(name + ": relative mass drift over 1000 steps", m.drift < 1e-12, m.drift, "< 1e-12");
      }
    const std::vector<std::string> split = {"Film flow/Scheme=split", "Simulation/Time step=0.0002",
                                            "Physics/Gravity=0, 0, 0",
                                            "Simulation/End time=0.2",
                                            "Initial conditions/Thickness=500+200*sin(31.4*x)*sin(31.4*z)",
                                            "Initial conditions/Velocity=0.05*sin(31.4*z); 0; 0.05*sin(31.4*x)"};
    const MassRecord corrected = run(split);
    record("split_corrected", corrected);
    check("split + correction: relative mass drift over 1000 steps", corrected.drift < 1e-12, corrected.drift,
          "< 1e-12");
    auto uncorrected_run = split;
    uncorrected_run.push_back("Split scheme/Mass correction=false");
    const MassRecord uncorrected = run(uncorrected_run);
    record("split_uncorrected", uncorrected);
    std::cout << "  split: largest correction of a step " << corrected.fixup
              << "; without it, relative mass drift over 1000 steps " << uncorrected.drift << "\n";
    check("split: the correction of a step is small (the advection's mass error)", corrected.fixup < 1e-3,
          corrected.fixup, "< 1e-3");
    check("split without correction drifts (semi-Lagrangian h is not conservative)", uncorrected.drift > 1e-10,
          uncorrected.drift, "> 1e-10 (reported)");
  }

  /// Largest dt (up to a cap) for which 200 steps of the draining case stay
  /// finite and in range; beyond it the run stops with a diagnosis.
  double largest_stable_dt(const std::string &scheme, unsigned int N, double cap, std::string &failure,
                           const std::vector<std::string> &option = {})
  {
    const auto stable = [&](double dt) {
      try
        {
          auto o = option;
          o.insert(o.end(), {"Film flow/Scheme=" + scheme, "Film flow/Check stability limit=false",
                             "Initial conditions/Velocity=0.05*sin(31.4*z); 0; 0.05*sin(31.4*x)",
                             "Simulation/Time step=" + number(dt), "Simulation/End time=" + number(200 * dt)});
          Simulation sim(newton, draining(N, o));
          sim.run();
          return true;
        }
      catch (const NumericalBreakdown &e)
        {
          failure = e.what();
          return false;
        }
    };
    if (stable(cap))
      return cap;
    double lo = cap / 1024, hi = cap;
    if (!stable(lo))
      return 0;
    for (unsigned int k = 0; k < 12; ++k)
      {
        const double mid = std::sqrt(lo * hi);
        (stable(mid) ? lo : hi) = mid;
      }
    stable(hi * 1.5); // the failure message beyond the limit
    return lo;
  }

  void stability()
  {
    std::vector<double> n, split, coupled, trapezoidal, bdf, upwind;
    std::string         split_failure, coupled_failure, trapezoidal_failure, bdf_failure, upwind_failure;
    for (const unsigned int N : {8u, 16u, 32u})
      {
        n.push_back(N);
        split.push_back(largest_stable_dt("split", N, 0.1, split_failure));
        coupled.push_back(largest_stable_dt("coupled", N, 0.1, coupled_failure));
        trapezoidal.push_back(largest_stable_dt("coupled", N, 0.1, trapezoidal_failure,
                                                {"Coupled scheme/Time integration=trapezoidal"}));
        bdf.push_back(largest_stable_dt("coupled", N, 0.1, bdf_failure, {"Coupled scheme/Time integration=tr-bdf2"}));
        // Capped at 10 s: 200 steps of 10 s is 30 min of draining.
        upwind.push_back(largest_stable_dt("coupled", N, 10, upwind_failure, {"Coupled scheme/Thickness flux=upwind"}));
      }
    const auto p = convergence_table("Largest stable dt [s] over 200 steps (draining with a stirred start); cap 0.1 s "
                                     "(upwind flux: 10 s)",
                                     "flow_stability.csv", "cells_per_side", n, split,
                                     {{"coupled_dt_max", coupled},
                                      {"coupled_trapezoidal_dt_max", trapezoidal},
                                      {"coupled_tr_bdf2_dt_max", bdf},
                                      {"coupled_upwind_dt_max", upwind}},
                                     "split_dt_max");
    std::cout << "  coupled trapezoidal beyond its limit: " << trapezoidal_failure << "\n";
    std::cout << "  coupled tr-bdf2 beyond its limit: " << bdf_failure << "\n";
    // Measured: the trapezoidal rule does not damp short thickness waves,
    // so its limit shrinks with h (~h/c); TR-BDF2 damps them and its limit
    // stops shrinking (0.053, 0.018, 0.018 s), below backward Euler's.
    check("coupled trapezoidal: limit shrinks with h (no damping of short waves)", trapezoidal[2] < 0.5 * trapezoidal[0],
          trapezoidal[2] / trapezoidal[0], "< 0.5 x the coarse one");
    check("coupled tr-bdf2: limit does not shrink from 16^2 to 32^2", bdf[2] >= 0.8 * bdf[1], bdf[2] / bdf[1],
          ">= 0.8");
    check("coupled tr-bdf2: limit >= 2 x the trapezoidal rule's on 32x32", bdf[2] >= 2 * trapezoidal[2],
          bdf[2] / trapezoidal[2], ">= 2");
    for (unsigned int k = 0; k < n.size(); ++k)
      check("coupled, upwind flux: stable up to the 10 s cap, " + std::to_string(int(n[k])) + "^2 cells",
            upwind[k] == 10, upwind[k], "10 s (>= 10x the centred flux's " + text(coupled[k]) + " s)");
    std::cout << "  split beyond its limit: " << split_failure << "\n";
    std::cout << "  coupled beyond its limit: " << coupled_failure << "\n";
    check("split: explicit limit shrinks with h (order ~1)", p.back() > 0.7 && p.back() < 1.3, p.back(), "~1");
    check("split: stopped with a diagnosis naming the stage", split_failure.find("stage 'film flow'") != std::string::npos,
          split.back(), "diagnosis");
    // Measured: the coupled scheme's limit does not shrink with the mesh
    // (no wave CFL; it is set by the flow itself) and is ~10x the split one.
    check("coupled: limit does not shrink with h", coupled[2] >= 0.9 * coupled[0], coupled[2] / coupled[0],
          ">= 0.9 x the coarse one");
    check("coupled: limit >= 5x the split scheme's on 32x32", coupled[2] >= 5 * split[2], coupled[2] / split[2], ">= 5");
    check("coupled: stopped with a diagnosis naming the stage",
          coupled_failure.find("stage 'film flow'") != std::string::npos, coupled.back(), "diagnosis");
  }
  /// The coupled scheme's explicit centred flux is damped only by the
  /// implicit c^2 dt^2 K term: subsonic flow is fine, strongly supersonic
  /// flow breaks down. The swirl scene on a coarse sphere at Mach 0.6 runs;
  /// at Mach 6 it stops with a diagnosis.
  void subsonic()
  {
    const std::string swirl = std::string(LAMELLA_SOURCE_DIR) + "/prm/sphere_swirl.prm";
    Vector     still_thickness, swirled_thickness;
    const auto run = [&](double W, Vector *thickness = nullptr) {
      Simulation sim(swirl, quiet({"Mesh/Icosphere/Refinement level=4",
                                   "Initial conditions/Function constants=R=0.05, W=" + number(W),
                                   "Simulation/End time=3"}));
      const RunSummary summary = sim.run();
      if (thickness)
        *thickness = sim.state().thickness;
      return summary;
    };
    const double c = std::sqrt(1.0 / 1000);
    const RunSummary slow = run(0.4, &swirled_thickness); // |u| <= 0.4 * 0.05 = 2 cm/s
    run(0, &still_thickness);
    const double mach = slow.initial.max_speed / c;
    check("coupled: subsonic swirl (Mach " + number(mach).substr(0, 4) + ") runs 300 steps with h > 0",
          slow.steps == 300 && slow.final.min_thickness_nm > 0 && mach > 0.5, slow.final.min_thickness_nm, "> 0 nm");
    // The run must have carried the film: its thickness differs from the
    // unstirred film's by the graded profile turned about the axis (~0.3
    // rad/s for 3 s), and the swirl is still there. A flux or advection
    // that ignores u leaves the two the same.
    Vector difference = swirled_thickness;
    difference -= still_thickness;
    const double moved_nm = 1e9 * difference.l2_norm() / std::sqrt(double(difference.size()));
    check("coupled: the subsonic swirl moves the thickness (RMS difference from the unstirred film)",
          moved_nm > 50, moved_nm, "> 50 nm (measured 109)");
    check("coupled: the swirl is still there after 3 s (final / initial max |u|)",
          slow.final.max_speed > 0.7 * slow.initial.max_speed, slow.final.max_speed / slow.initial.max_speed,
          "> 0.7 (measured 1.35)");
    try
      {
        run(4.0); // 20 cm/s
        check("coupled: supersonic swirl (Mach 6) breaks down", false, 0, "NumericalBreakdown");
      }
    catch (const NumericalBreakdown &e)
      {
        std::cout << "  message: " << e.what() << "\n";
        check("coupled: supersonic swirl (Mach 6) breaks down with a diagnosis",
              std::string(e.what()).find("stage 'film flow'") != std::string::npos, 6.3, "diagnosis");
      }
  }
  /// Constant-rate evaporation (section 3.6) after the flow step: a still,
  /// uniform film thins by exactly rate x time and loses that mass; a film
  /// evaporated away stops the run (FilmEvaporated: the model has no
  /// holes) in the step that thins it to zero, the step before it final.
  void evaporation()
  {
    const auto run = [](double rate) {
      auto o = quiet({"Simulation/Stages=film flow, evaporation", "Physics/Gravity=0, 0, 0",
                      "Evaporation/Rate=" + number(rate), "Simulation/Time step=0.01", "Simulation/End time=1"});
      // summary.json only: where the run stopped.
      o.insert(o.end(), {"Output/Directory=" + results_file("evaporation"), "Output/Formats=", "Images/Interval=0"});
      Simulation sim(newton, o);
      return sim.run().final;
    };
    const DiagnosticsRow slow = run(10);
    check("evaporation 10 nm/s for 1 s: thickness 490 nm everywhere",
          std::abs(slow.min_thickness_nm - 490) < 1e-9 && std::abs(slow.max_thickness_nm - 490) < 1e-9,
          slow.max_thickness_nm, "490");
    check("evaporation 10 nm/s for 1 s: 2 % of the mass gone", std::abs(slow.mass_drift - 0.02) < 1e-12,
          slow.mass_drift, "0.02");
    // 500 nm at 6 nm per step: 2 nm left after step 83, gone in step 84.
    try
      {
        run(600);
        check("a film evaporated away stops the run", false, 0, "FilmEvaporated");
      }
    catch (const FilmEvaporated &e)
      {
        std::cout << "  message: " << e.what() << "\n";
        check("a film evaporated away stops the run in step 84",
              std::string(e.what()).find("step 84 (t = 0.83 -> 0.84 s), stage 'evaporation': the film evaporated") !=
                std::string::npos,
              84, "step 84");
      }
    std::ifstream     summary(results_file("evaporation") + "/summary.json");
    const std::string json((std::istreambuf_iterator<char>(summary)), std::istreambuf_iterator<char>());
    check("summary.json: status 'film evaporated', final = step 83 with 2 nm left",
          json.find("\"status\": \"film evaporated\"") != std::string::npos &&
            json.find("\"final\": {\"step\": 83, ") != std::string::npos &&
            json.find("\"min_thickness_nm\": 2,") != std::string::npos,
          json.size(), "status and final row");
  }

  /// Final thickness [m] of a quiet run of the Newton scene.
  Vector final_thickness(const std::vector<std::string> &overrides)
  {
    Simulation sim(newton, quiet(overrides));
    sim.run();
    return sim.state().thickness;
  }

  /// RMS over the surface (lumped mass) of a vertex field, in nm.
  double rms_nm(const SurfaceFEM &fem, const Vector &v)
  {
    double sum = 0;
    for (unsigned int i = 0; i < v.size(); ++i)
      sum += fem.lumped_mass()[i] * v[i] * v[i];
    return 1e9 * std::sqrt(sum / fem.total_area());
  }

  /// Strong drag (gamma dt >> 1): the flux must use the damped velocity, so
  /// the film follows the Smoluchowski limit dh/dt = (c^2/gamma) h'' -
  /// (g/gamma) h' (MODEL.md 4.3) whatever the step. The first mode's
  /// amplitude decays as the overdamped oscillator a'' + gamma a' + lambda a
  /// = 0; the linear response (run with the mode minus run without it)
  /// cancels the mesh's equilibrium error and is compared with it.
  void strong_drag()
  {
    const double gamma = 1000, eps = 5, end = 1;
    const auto   overrides = [&](double e, double dt) {
      auto o = draining(16, transient(gamma, e));
      // Overdamped: the oscillator form of the exact solution does not
      // apply (it is compared below with the overdamped one).
      o.insert(o.end(), {"Simulation/End time=" + number(end), "Simulation/Time step=" + number(dt),
                         "Analytic solution/Thickness="});
      return o;
    };
    const Simulation probe(newton, draining(16));
    const SurfaceFEM &fem = *probe.state().fem;
    // phi_1 [nm per nm of amplitude] and the exact amplitude at t = end.
    dealii::FunctionParser<3> phi(1);
    phi.initialize("x,y,z", phi1, {{"g", 9.81}, {"L", 0.1}, {"c", std::sqrt(294.3 / 1000)}, {"pi", M_PI}});
    const double c2 = 294.3 / 1000, k = M_PI / 0.1, g = 9.81;
    const double lambda = c2 * k * k + g * g / (4 * c2);
    const double root = std::sqrt(gamma * gamma / 4 - lambda);
    const double s1 = -gamma / 2 + root, s2 = -gamma / 2 - root;
    const double a  = (s2 * std::exp(s1 * end) - s1 * std::exp(s2 * end)) / (s2 - s1);
    Vector       exact(fem.n_dofs());
    fem.interpolate(phi, exact);
    exact *= 1e-9 * eps * a;
    std::cout << "  first-mode amplitude after " << end << " s: exact " << a << " (Smoluchowski "
              << std::exp(-lambda / gamma * end) << ")\n";

    std::vector<double> dts, errors, amplitudes;
    for (const double dt : {0.1, 0.01, 0.001})
      {
        Vector response = final_thickness(overrides(eps, dt));
        response -= final_thickness(overrides(0, dt));
        double projection = 0, norm = 0;
        for (unsigned int i = 0; i < response.size(); ++i)
          {
            projection += fem.lumped_mass()[i] * response[i] * exact[i];
            norm += fem.lumped_mass()[i] * exact[i] * exact[i];
          }
        amplitudes.push_back(a * projection / norm);
        response -= exact;
        dts.push_back(dt);
        errors.push_back(rms_nm(fem, response) / rms_nm(fem, exact));
      }
    convergence_table("Strong drag (gamma = 1000/s), first mode after 1 s on 16x16: relative RMS error of the linear "
                      "response vs the overdamped exact one",
                      "strong_drag.csv", "dt", dts, errors, {{"measured_amplitude", amplitudes}},
                      "relative_error");
    for (unsigned int k = 0; k < dts.size(); ++k)
      check("strong drag, gamma dt = " + number(gamma * dts[k]) + ": mode decay matches the exact one",
            errors[k] < 0.03, errors[k], "< 3 % of the response");
    // Implicit Euler's own error at dt = 0.1 s: (1 + lambda dt/gamma)^-10
    // vs exp(-lambda t/gamma), 0.8 % of the amplitude.
    check("strong drag: the decay does not depend on dt (gamma dt = 100 vs 1)",
          std::abs(amplitudes[0] - amplitudes[2]) < 0.02 * a, std::abs(amplitudes[0] - amplitudes[2]) / a,
          "< 2 % of the amplitude");

    // The defect as a user met it: uniform start, gamma = 1e4, no advection,
    // t = 0.5 s; the thickness range must not depend on dt.
    const auto range = [](double dt) {
      Simulation sim(newton, quiet({"Film flow/Damping rate=1e4", "Advection/Method=none",
                                    "Simulation/End time=0.5", "Simulation/Time step=" + number(dt)}));
      const auto s = sim.run();
      return std::make_pair(s.final.min_thickness_nm, s.final.max_thickness_nm);
    };
    const auto coarse = range(5e-3), fine = range(5e-5);
    std::cout << "  Newton scene, gamma = 1e4, t = 0.5 s: " << coarse.first << ".." << coarse.second
              << " nm at dt = 5e-3, " << fine.first << ".." << fine.second << " nm at dt = 5e-5\n";
    check("strong drag on the Newton scene: thickness range independent of dt",
          std::abs(coarse.first - fine.first) < 2 && std::abs(coarse.second - fine.second) < 2,
          std::max(std::abs(coarse.first - fine.first), std::abs(coarse.second - fine.second)), "< 2 nm");
  }

  /// The model is scale-free in h: the Newton scene at 5 nm is the 500 nm
  /// one scaled by 1/100 (no hidden floor stops or bends it).
  void thin_film()
  {
    const auto run = [](double H) {
      Simulation sim(newton, quiet({"Initial conditions/Function constants=H=" + number(H) + ", L=0.1, g=9.81"}));
      return sim.run();
    };
    const RunSummary thick = run(500), thin = run(5), thinner = run(0.05);
    check("a 5 nm film completes the Newton scene", thin.steps == thick.steps, thin.steps, "all steps");
    const double ratio = thin.final.l2_error_nm / thick.final.l2_error_nm;
    check("5 nm vs 500 nm: error scales with the thickness", std::abs(ratio - 0.01) < 1e-8, ratio, "0.01");
    const double range = thinner.final.min_thickness_nm / thick.final.min_thickness_nm;
    check("0.05 nm vs 500 nm: minimum thickness scales too", std::abs(range - 1e-4) < 1e-12, range, "1e-4");
  }

  /// An iterative solve's tolerance is relative to the step's change: the
  /// default reproduces the direct solve, the iterations and residual are
  /// reported, and a tolerance too loose to conserve mass by itself stops
  /// the run with a diagnosis instead of being papered over.
  void solver_tolerance()
  {
    const std::vector<std::string> base = {"Simulation/End time=0.5"};
    const Vector direct = final_thickness(base);
    for (const std::string method : {"cg", "amg"})
      {
        auto o = base;
        o.push_back("Linear solver/Method=" + method);
        Simulation sim(newton, quiet(o));
        const RunSummary s = sim.run();
        Vector difference = sim.state().thickness;
        difference -= direct;
        const double relative = difference.linfty_norm() / direct.linfty_norm();
        check(method + " (default tolerance) matches the direct solve", relative < 1e-9, relative, "< 1e-9");
        check(method + ": iterations and residual reported",
              s.final.solver_iterations > 0 && s.final.solver_residual <= 1e-10 && s.final.mass_fixup < 1e-12,
              std::to_string(s.final.solver_iterations) + " iterations, residual " + text(s.final.solver_residual) +
                ", mass fix-up " + text(s.final.mass_fixup) +
                " (expected > 0, <= 1e-10, < 1e-12)");
      }
    try
      {
        final_thickness({"Linear solver/Method=cg", "Linear solver/Tolerance=0.9"});
        check("cg with Tolerance 0.9 stops with a diagnosis", false, "it completed");
      }
    catch (const NumericalBreakdown &e)
      {
        const std::string what = e.what();
        std::cout << "  message: " << what << "\n";
        check("cg with Tolerance 0.9 stops with a diagnosis naming the tolerance",
              what.find("Tolerance") != std::string::npos && what.find("stage 'film flow'") != std::string::npos,
              "diagnosis");
      }
  }

  /// The split scheme's projection makes the velocity carry the thickness
  /// rate, div(h u) = -h' (eq. 28): for the standing mode h0 + eps cos(kx)
  /// cos(wt) that is u_x = (eps c / h0) sin(kx) sin(wt), the same velocity
  /// as the linear coupled dynamics. Compared at a quarter period.
  void split_wave_velocity()
  {
    const double L = 0.1, h0 = 500, eps = 5, c = std::sqrt(294.3 / 1000), k = M_PI / L;
    const double quarter = 0.5 * M_PI / (c * k);
    for (const std::string scheme : {"split", "coupled"})
      {
        const double dt = quarter / 400;
        std::vector<std::string> o = {"Film flow/Scheme=" + scheme, "Physics/Gravity=0, 0, 0",
                                      "Film flow/Damping rate=0", "Advection/Method=none",
                                      "Initial conditions/Thickness=500+5*cos(pi*x/0.1)",
                                      "Simulation/Time step=" + number(dt), "Simulation/End time=" + number(quarter)};
        // Only the split scheme reads its wave integrator (set otherwise, it
        // is refused as having no effect).
        if (scheme == "split")
          o.push_back("Split scheme/Wave integrator=crank nicolson");
        Simulation sim(newton, draining(32, o));
        sim.run();
        const auto &state = sim.state();
        double error = 0, norm = 0;
        for (unsigned int t = 0; t < state.mesh.n_triangles(); ++t)
          {
            const auto &v = state.mesh.triangles[t];
            const double x = (state.mesh.vertices[v[0]][0] + state.mesh.vertices[v[1]][0] +
                              state.mesh.vertices[v[2]][0]) / 3;
            const double exact = eps * c / h0 * std::sin(k * x) * std::sin(c * k * state.time);
            Tangent      difference = state.velocity[t];
            difference[0] -= exact;
            error += state.fem->cell_areas()[t] * difference.norm_square();
            norm += state.fem->cell_areas()[t] * exact * exact;
          }
        const double relative = std::sqrt(error / norm);
        check(scheme + ": velocity of the standing wave at a quarter period vs exact", relative < 0.05, relative,
              "< 5 % (relative RMS)");
      }
  }

  /// Largest |u| over the triangles [m/s].
  double max_speed(const FilmState &state)
  {
    double speed = 0;
    for (const Tangent &u : state.velocity)
      speed = std::max(speed, u.norm());
    return speed;
  }

  /// From the P1 exponential h = H exp(g.x / c^2) (the discrete rest state
  /// of the well-balanced form) and u = 0, undamped: the largest |u| and
  /// the largest change of h relative to max h after the run.
  std::pair<double, double> rest_drift(const std::string &scene, const std::string &form,
                                       const std::array<double, 3> &g, std::vector<std::string> o)
  {
    const std::string gravity = number(g[0]) + ", " + number(g[1]) + ", " + number(g[2]);
    o.insert(o.end(), {"Physics/Gravity=" + gravity, "Physics/Flow tension=294.3",
                       "Film flow/Pressure form=" + form, "Film flow/Damping rate=0",
                       "Initial conditions/Function constants=H=500, gx=" + number(g[0]) +
                         ", gy=" + number(g[1]) + ", gz=" + number(g[2]),
                       "Initial conditions/Thickness=H*exp((gx*x+gy*y+gz*z)/c^2)",
                       "Initial conditions/Velocity=0; 0; 0", "Analytic solution/Thickness="});
    Simulation   sim(scene, quiet(o));
    const Vector start = sim.state().thickness;
    const RunSummary s = sim.run();
    if (s.status != "completed")
      throw std::runtime_error(s.status + ": " + s.diagnosis);
    Vector change = sim.state().thickness;
    change -= start;
    return {max_speed(sim.state()), change.linfty_norm() / start.linfty_norm()};
  }

  /// Issue 9, item 1: the exponential at rest stays at rest, exactly, with
  /// the well-balanced pressure form on tilted flat films (both diagonal
  /// orientations against gravity, and an inclined plane), a sphere and a
  /// foam; the centred form starts to move from the same state.
  void rest_state()
  {
    const double c30 = std::cos(M_PI / 6), s30 = std::sin(M_PI / 6), c20 = std::cos(M_PI / 9),
                 s20 = std::sin(M_PI / 9);
    const auto rectangle = [](const std::string &first, const std::string &second) {
      return std::vector<std::string>{"Mesh/Source=rectangle", "Mesh/Rectangle/Subdivisions=24,24",
                                      "Mesh/Rectangle/First edge=" + first,
                                      "Mesh/Rectangle/Second edge=" + second,
                                      "Simulation/Time step=0.005", "Simulation/End time=5"};
    };
    const auto edge = [](double x, double y, double z) {
      return number(0.1 * x) + ", " + number(0.1 * y) + ", " + number(0.1 * z);
    };
    const std::array<double, 3> down = {{0, 0, -9.81}};
    struct Case
    {
      std::string                 name, scene;
      std::array<double, 3>       g;
      std::vector<std::string>    overrides;
    };
    const std::string swirl = std::string(LAMELLA_SOURCE_DIR) + "/prm/sphere_swirl.prm";
    const std::string foam  = std::string(LAMELLA_SOURCE_DIR) + "/prm/three_films.prm";
    const std::vector<Case> cases = {
      {"rectangle turned +30 deg in its vertical plane", newton, down,
       rectangle(edge(c30, 0, s30), edge(-s30, 0, c30))},
      {"rectangle turned -20 deg, edges swapped (other diagonals, other normal)", newton, down,
       rectangle(edge(-s20, 0, c20), edge(c20, 0, s20))},
      {"rectangle inclined 30 deg from vertical, gravity off its axes", newton, {{1.5, -2, -9.5}},
       rectangle(edge(1, 0, 0), edge(0, s30, c30))},
      {"icosphere (level 4, BFECC)", swirl, down,
       {"Mesh/Icosphere/Refinement level=4", "Simulation/Time step=0.01", "Simulation/End time=5"}},
      {"three films at a Plateau border", foam, down,
       {"Mesh/Global refinements=1", "Simulation/Time step=0.005", "Simulation/End time=2.5"}}};
    for (const Case &c : cases)
      {
        for (const std::string integration : {"trapezoidal", "tr-bdf2"})
          {
            auto o = c.overrides;
            o.push_back("Coupled scheme/Time integration=" + integration);
            const auto second = rest_drift(c.scene, "well-balanced", c.g, o);
            check("well-balanced at rest, " + integration + ", " + c.name + ": max |u| [m/s]",
                  second.first <= 1e-12, second.first, "<= 1e-12");
            check("well-balanced at rest, " + integration + ", " + c.name + ": max |h - h(0)| / max h",
                  second.second <= 1e-12, second.second, "<= 1e-12");
          }
        const auto balanced = rest_drift(c.scene, "well-balanced", c.g, c.overrides);
        const auto centred  = rest_drift(c.scene, "centred", c.g, c.overrides);
        std::cout << "  " << c.name << ": centred form max |u| " << centred.first << " m/s, h changed by "
                  << centred.second << " of max h\n";
        check("well-balanced at rest, " + c.name + ": max |u| [m/s]", balanced.first <= 1e-12, balanced.first,
              "<= 1e-12");
        check("well-balanced at rest, " + c.name + ": max |h - h(0)| / max h", balanced.second <= 1e-12,
              balanced.second, "<= 1e-12");
      }
  }

  /// Draining from a uniform film (gamma = 40/s, 4 s: settled to 1e-13 of
  /// the start): the speed left at equilibrium is the spurious one. The
  /// centred form's is first order in the mesh size; the well-balanced
  /// form's is round-off, at no cost in the equilibrium's order. Also the
  /// size of the correction, c^2 (G h / h_T - G log h), at equilibrium.
  void spurious_velocity()
  {
    std::vector<double> n, speed[2], error[2], correction, correction_rms;
    const std::string   forms[2] = {"centred", "well-balanced"};
    for (const unsigned int N : {8u, 16u, 32u, 64u})
      {
        n.push_back(N);
        for (unsigned int f = 0; f < 2; ++f)
          {
            Simulation sim(newton, draining(N, {"Film flow/Damping rate=40", "Film flow/Pressure form=" + forms[f],
                                                "Simulation/End time=4", "Simulation/Time step=0.005"}));
            const RunSummary s = sim.run();
            speed[f].push_back(max_speed(sim.state()));
            error[f].push_back(s.final.l2_error_nm);
            if (f == 1)
              {
                const FilmState     &state = sim.state();
                std::vector<double>  h_T;
                std::vector<Tangent> force(state.fem->n_cells());
                triangle_thickness(*state.fem, state.thickness, h_T);
                add_pressure_balance(*state.fem, state.thickness, h_T, state.material.wave_speed_squared(), force);
                double largest = 0, sum = 0;
                for (unsigned int t = 0; t < force.size(); ++t)
                  {
                    largest = std::max(largest, force[t].norm());
                    sum += state.fem->cell_areas()[t] * force[t].norm_square();
                  }
                correction.push_back(largest);
                correction_rms.push_back(std::sqrt(sum / state.fem->total_area()));
              }
          }
      }
    const auto p = convergence_table(
      "Spurious velocity after draining (10 cm vertical film, gamma = 40/s, t = 4 s): max |u| [m/s] of the centred "
      "and well-balanced pressure forms, their RMS equilibrium errors [nm], and the largest well-balanced "
      "correction c^2 |G h / h_T - G log h| [m/s^2]",
      "spurious_velocity.csv", "cells_per_side", n, speed[0],
      {{"well_balanced_max_speed", speed[1]},
       {"centred_error_nm", error[0]},
       {"well_balanced_error_nm", error[1]},
       {"correction_max", correction},
       {"correction_rms", correction_rms}},
      "centred_max_speed");
    const auto p_balanced = orders(n, error[1]), p_centred = orders(n, error[0]);
    std::cout << "  equilibrium error order 32->64: centred " << p_centred[3] << ", well-balanced " << p_balanced[3]
              << "; order of the correction 32->64: max " << orders(n, correction)[3] << ", RMS "
              << orders(n, correction_rms)[3] << " (first order pointwise, G of the P1 interpolant of a quadratic)\n";
    check("centred: spurious speed first order in the mesh size (32->64)", p[3] > 0.8 && p[3] < 1.3, p[3],
          "0.8 .. 1.3");
    for (unsigned int k = 0; k < n.size(); ++k)
      check("well-balanced: speed left at equilibrium, " + std::to_string(int(n[k])) + "^2 cells [m/s]",
            speed[1][k] <= 1e-12 && speed[1][k] < 1e-6 * speed[0][k], speed[1][k],
            "<= 1e-12 and < 1e-6 x the centred " + text(speed[0][k]));
    check("well-balanced: equilibrium order (16->32)", p_balanced[2] >= 1.8, p_balanced[2], ">= 1.8");
    check("well-balanced: equilibrium order (32->64)", p_balanced[3] >= 1.8, p_balanced[3], ">= 1.8");
  }

  /// Mass per connected component over a run, relative, for both forms:
  /// the Newton scene (gmsh mesh, 1000 steps) and the three-film foam.
  void pressure_form_mass()
  {
    const std::string foam = std::string(LAMELLA_SOURCE_DIR) + "/prm/three_films.prm";
    const std::vector<std::pair<std::string, std::vector<std::string>>> options = {
      {"centred", {"Film flow/Pressure form=centred"}},
      {"well-balanced", {}},
      {"trapezoidal, centred", {"Film flow/Pressure form=centred", "Coupled scheme/Time integration=trapezoidal"}},
      {"trapezoidal, well-balanced", {"Coupled scheme/Time integration=trapezoidal"}},
      {"tr-bdf2, well-balanced", {"Coupled scheme/Time integration=tr-bdf2"}},
      {"upwind flux", {"Coupled scheme/Thickness flux=upwind"}}};
    for (const auto &[form, option] : options)
      for (const auto &[name, scene, end, refinements] : {std::make_tuple("Newton scene", newton, 1.0, 0),
                                                          std::make_tuple("three films", foam, 0.5, 1)})
        {
          auto o = option;
          o.insert(o.end(), {"Simulation/Time step=0.001", "Simulation/End time=" + number(end),
                             "Mesh/Global refinements=" + std::to_string(refinements)});
          Simulation sim(scene, quiet(o));
          unsigned int  n_components = 0;
          const auto    component    = vertex_components(sim.state().mesh, n_components);
          const auto    before       = component_masses(sim.state(), component, n_components);
          const MassRecord m         = run_watching_mass(sim);
          const auto after = component_masses(sim.state(), component, n_components);
          double     drift = 0;
          for (unsigned int c = 0; c < n_components; ++c)
            drift = std::max(drift, std::abs(after[c] - before[c]) / before[c]);
          const std::string run = std::string(name) + " (" + std::to_string(n_components) + " component(s), " +
                                  std::to_string(int(std::round(end / 0.001))) + " steps)";
          // The drift is after the scheme's put-back: that it is round-off is the point.
          check(form + ": largest mass put-back of a step, " + run, m.fixup < 1e-13, m.fixup, "< 1e-13 (round-off)");
          check(form + ": relative mass drift per component, " + run, drift < 1e-12, drift, "< 1e-12");
        }
  }
} // namespace

int main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, dealii::numbers::invalid_unsigned_int);
  return run_cases(argc, argv,
                   {{"draining_equilibrium", draining_equilibrium},
                    {"draining_transient", draining_transient},
                    {"mass", mass},
                    {"stability", stability},
                    {"subsonic", subsonic},
                    {"evaporation", evaporation},
                    {"strong_drag", strong_drag},
                    {"thin_film", thin_film},
                    {"solver_tolerance", solver_tolerance},
                    {"split_wave_velocity", split_wave_velocity},
                    {"rest_state", rest_state},
                    {"spurious_velocity", spurious_velocity},
                    {"pressure_form_mass", pressure_form_mass},
                    {"second_order_time", second_order_time},
                    {"tr_bdf2_constant", tr_bdf2_constant},
                    {"positivity", positivity}});
}
