// Verification of moving films (eq. 18, MODEL.md 4.6): the catenoid
// between two rings against a cosh(z/a), the oscillation of a spherical
// film against the linear theory, air volume and film mass while the
// surface moves, the double bubble's radii and angles, the explicit step's
// stability limit, and which integrator survives which step.

#include <deal.II/base/mpi.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/vector.h>

#include <lamella/app/simulation.h>
#include <lamella/base/errors.h>
#include <lamella/mesh/region_labels.h>
#include <lamella/fem/linear_solver.h>
#include <lamella/mesh/generators.h>
#include <lamella/mesh/junction_graph.h>
#include <lamella/mesh/plateau_angles.h>
#include <lamella/mesh/readers.h>
#include <lamella/physics/normal_motion.h>
#include <lamella/physics/surface_motion.h>

#include <lamella/mesh/wire_curves.h>
#include <lamella/remesh/intersections.h>
#include <lamella/remesh/remesher.h>

#include "film_fixtures.h"
#include "test_support.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <unistd.h>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <map>
#include <random>
#include <set>

using namespace lamella;
using namespace lamella::testing;

namespace
{
  const std::string source_dir = LAMELLA_SOURCE_DIR;

  /// The neck radius: the mean distance from the axis of the points where
  /// the surface's edges cross the plane z = 0.
  double neck_radius(const SurfaceMesh &mesh)
  {
    double sum   = 0;
    int    count = 0;
    for (const auto &tri : mesh.triangles)
      for (unsigned int k = 0; k < 3; ++k)
        {
          const auto &p = mesh.vertices[tri[k]], &q = mesh.vertices[tri[(k + 1) % 3]];
          if ((p[2] < 0) != (q[2] < 0))
            {
              const double s = p[2] / (p[2] - q[2]);
              sum += std::hypot(p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1]));
              ++count;
            }
        }
    return sum / count;
  }

  /// The catenoid through rings of radius R at separation d: the larger
  /// (stable) root a of R = a cosh(d / 2a); 0 where there is none.
  double catenoid_neck(double R, double d)
  {
    double a = R;
    for (unsigned int k = 0; k < 100; ++k)
      {
        const double f = a * std::cosh(d / (2 * a)) - R;
        const double df = std::cosh(d / (2 * a)) - d / (2 * a) * std::sinh(d / (2 * a));
        a -= f / df;
        if (!(a > 0))
          return 0;
      }
    return std::abs(a * std::cosh(d / (2 * a)) - R) < 1e-12 * R ? a : 0;
  }

  /// Rings of radius 5 cm at separation 5 cm: the film settles to the
  /// catenoid; its neck converges to the analytic one as the mesh (wires
  /// meshed exactly by gmsh) is refined. Stretched to d/R = 1.4, beyond
  /// the critical 1.3255, it has no catenoid to settle to: the neck
  /// collapses and the run says so.
  void catenoid()
  {
    const std::string scene = source_dir + "/prm/catenoid.prm";
    const double      R = 0.05, d = 0.05, a = catenoid_neck(R, d);
    std::vector<double> h, error, radius;
    for (const double factor : {1., 0.5, 0.25})
      {
        Simulation sim(scene, quiet({"Mesh/File/Mesh size factor=" + number(factor), "Simulation/End time=1",
                                     "Images/Interval=0"}));
        const RunSummary s = sim.run();
        h.push_back(1 / factor);
        radius.push_back(neck_radius(sim.state().mesh));
        error.push_back(std::abs(radius.back() - a) / a);
        check("catenoid, size factor " + number(factor) + ": at rest (max normal speed)",
              s.final.max_normal_speed < 1e-4, s.final.max_normal_speed, "< 1e-4 m/s");
      }
    const auto p = convergence_table("Catenoid, d/R = 1: neck radius vs a = " + number(a).substr(0, 8) +
                                       " m (R = a cosh(d/2a)), relative error",
                                     "motion_catenoid.csv", "refinement", h, error, {{"neck_radius_m", radius}},
                                     "relative_error");
    check("catenoid neck: second order in the mesh size (finest pair)", p.back() > 1.7, p.back(), "> 1.7");
    check("catenoid neck within 0.1 % on the finest mesh", error.back() < 1e-3, error.back(), "< 1e-3");

    // Just below the critical separation it still settles, onto the
    // stable (thicker) of the two catenoids.
    {
      Simulation sim(scene, quiet({"Mesh/Displacement=0; 0; 0.3*z", "Simulation/End time=2", "Images/Interval=0"}));
      const RunSummary s    = sim.run();
      const double     neck = neck_radius(sim.state().mesh), exact = catenoid_neck(R, 1.3 * d);
      check("d/R = 1.3 (< 1.3255): settles on the stable catenoid, a = " + number(exact / R).substr(0, 6) + " R",
            s.final.max_normal_speed < 1e-3 && std::abs(neck - exact) < 0.01 * exact, neck / R, "within 1 %");
    }

    // Beyond the critical separation: no catenoid; the neck thins until the
    // mesh cannot follow, and the run stops with a diagnosis.
    std::string reason;
    double      last_neck = R;
    try
      {
        Simulation sim(scene, quiet({"Mesh/Displacement=0; 0; 0.4*z", "Simulation/End time=4", "Images/Interval=0"}));
        sim.observe_steps([&](const FilmState &s) { last_neck = neck_radius(s.mesh); });
        sim.run();
      }
    catch (const NumericalBreakdown &e)
      {
        reason = e.what();
      }
    std::cout << "  d/R = 1.4: neck " << last_neck / R << " R when the run stopped: " << reason << "\n";
    check("d/R = 1.4 (> 1.3255): no catenoid, the neck collapses and the run stops with a diagnosis",
          !reason.empty() && last_neck < 0.5 * R, last_neck / R, "neck < 0.5 R, stopped");
  }

  /// The radial l-mode amplitude of a near-sphere: the area-weighted
  /// projection of r - mean(r) onto P_l(cos theta) about the centroid.
  double mode_amplitude(const FilmState &state, unsigned int l)
  {
    const auto &mesh = state.mesh;
    const auto &A    = state.fem->lumped_mass();
    dealii::Point<3> c;
    double           area = 0;
    for (unsigned int i = 0; i < mesh.n_vertices(); ++i)
      {
        c += A[i] * mesh.vertices[i];
        area += A[i];
      }
    c /= area;
    double mean = 0;
    for (unsigned int i = 0; i < mesh.n_vertices(); ++i)
      mean += A[i] * mesh.vertices[i].distance(c) / area;
    double up = 0, down = 0;
    for (unsigned int i = 0; i < mesh.n_vertices(); ++i)
      {
        const double r = mesh.vertices[i].distance(c), z = (mesh.vertices[i][2] - c[2]) / r;
        const double P = l == 2 ? 1.5 * z * z - 0.5 : 2.5 * z * z * z - 1.5 * z;
        up += A[i] * (r - mean) * P;
        down += A[i] * P * P;
      }
    return up / down;
  }

  struct Oscillation
  {
    double omega = 0, theory = 0, limit = 0, dt = 0, amplitude_ratio = 0;
    unsigned int vertices = 0;
  };

  /// Runs the oscillating bubble (prm/oscillating_bubble.prm) with an l-mode
  /// perturbation of relative size 1e-3 for about two periods at dt =
  /// step_factor x the explicit limit, and measures the angular frequency
  /// from the zero crossings of the mode's amplitude.
  Oscillation oscillate(unsigned int l, unsigned int level, double step_factor,
                        const std::string &integrator = "symplectic euler", double periods = 2)
  {
    const std::string P = l == 2 ? "(1.5*(z/sqrt(x^2+y^2+z^2))^2-0.5)"
                                 : "(2.5*(z/sqrt(x^2+y^2+z^2))^3-1.5*(z/sqrt(x^2+y^2+z^2)))";
    const std::string displacement = "1e-3*" + P + "*x; 1e-3*" + P + "*y; 1e-3*" + P + "*z";
    // The liquid lies uniformly on the underlying sphere (500 nm per its
    // area), as the linear theory assumes: on the displaced shape, whose
    // area element is (1 + eps P)^2 that of the sphere to O(eps^2), h is
    // 500 / (1 + eps P)^2. (500 nm on the displaced shape instead puts
    // liquid 500 (1 + 2 eps P) nm on the sphere, which shifts omega_l by
    // -eps int P^3 / int P^2 at first order: -(2/7) eps for l = 2, zero for
    // l = 3, the level at which l = 2 used to stop converging.)
    const std::string thickness = "500/(1+1e-3*" + P + ")^2";
    const double R = 0.02, h = 500e-9, sigma = 0.025, rho = 1000;
    Oscillation o;
    o.theory = std::sqrt(2 * sigma * (l - 1.) * (l + 2.) / (rho * h * R * R));
    // The limit is measured on the mesh first, then the run made with it.
    {
      Simulation probe(source_dir + "/prm/oscillating_bubble.prm",
                       quiet({"Mesh/Icosphere/Refinement level=" + std::to_string(level),
                              "Mesh/Displacement=" + displacement, "Initial conditions/Thickness=" + thickness,
                              "Images/Interval=0"}));
      o.limit = NormalMotion::explicit_stability_limit(probe.state());
    }
    const double period = 2 * M_PI / o.theory;
    o.dt                = step_factor * o.limit;
    const unsigned int steps = std::ceil(periods * period / o.dt);
    Simulation sim(source_dir + "/prm/oscillating_bubble.prm",
                   quiet({"Mesh/Icosphere/Refinement level=" + std::to_string(level),
                          "Mesh/Displacement=" + displacement, "Initial conditions/Thickness=" + thickness,
                          "Normal motion/Integrator=" + integrator,
                          "Normal motion/Check stability limit=false", "Simulation/Time step=" + number(o.dt),
                          "Simulation/End time=" + number(steps * o.dt), "Images/Interval=0"}));
    o.vertices = sim.state().mesh.n_vertices();
    std::vector<double> crossings;
    double              previous = mode_amplitude(sim.state(), l), first = previous, peak = 0;
    double              previous_time = 0;
    sim.observe_steps([&](const FilmState &s) {
      const double a = mode_amplitude(s, l);
      if ((a < 0) != (previous < 0))
        crossings.push_back(previous_time + (s.time - previous_time) * previous / (previous - a));
      if (s.time > periods * period - period)
        peak = std::max(peak, std::abs(a));
      previous      = a;
      previous_time = s.time;
    });
    sim.run();
    if (crossings.size() < 2)
      throw std::runtime_error("oscillation: fewer than two zero crossings");
    o.omega           = M_PI * (crossings.size() - 1) / (crossings.back() - crossings.front());
    o.amplitude_ratio = peak / std::abs(first);
    return o;
  }

  /// A spherical film's l = 2 and l = 3 oscillations against the linear
  /// theory omega^2 = 2 sigma (l-1)(l+2) / (rho h R^2) (MODEL.md 4.6): the
  /// frequency converges with the mesh (second order) and with the step
  /// (second order for symplectic Euler, first for the semi-implicit
  /// integrator, which also damps).
  void oscillation()
  {
    for (const unsigned int l : {2u, 3u})
      {
        std::vector<double> f, error, omega, verts;
        double              theory = 0;
        for (const unsigned int level : {3u, 4u, 5u})
          {
            const Oscillation o = oscillate(l, level, 0.25, "symplectic euler", 5);
            f.push_back(1 << level);
            omega.push_back(o.omega);
            theory = o.theory;
            verts.push_back(o.vertices);
            error.push_back(std::abs(o.omega - o.theory) / o.theory);
          }
        const auto p = convergence_table("Oscillation l = " + std::to_string(l) + ": omega vs theory " +
                                           number(theory) +
                                           " rad/s, mesh (icosphere edge / 2^level), dt = limit / 4, 5 periods",
                                         "motion_oscillation_l" + std::to_string(l) + "_mesh.csv", "edge_parts", f,
                                         error, {{"omega_rad_s", omega}, {"vertices", verts}}, "relative_error");
        // Both converge at second order once the start holds the liquid
        // the theory assumes (oscillate()); with 500 nm on the displaced
        // shape l = 2 levelled off at the first-order shift (orders 1.40,
        // 0.75).
        check("l = " + std::to_string(l) + ": frequency second order in the mesh (both pairs)",
              std::min(p[1], p[2]) > 1.7, std::min(p[1], p[2]), "> 1.7");
        check("l = " + std::to_string(l) + ": frequency within 0.05 % of the theory on the finest mesh",
              error.back() < 5e-4, error.back(), "< 5e-4");
      }

    // In the step, on one mesh, against the same mesh's frequency at a
    // step 40x smaller.
    const double reference = oscillate(2, 3, 0.0125).omega;
    for (const std::string integrator : {"symplectic euler", "semi-implicit"})
      {
        std::vector<double> n, error, ratio;
        const std::vector<double> factors = integrator == "semi-implicit" ? std::vector<double>{3.2, 1.6, 0.8, 0.4}
                                                                          : std::vector<double>{0.8, 0.4, 0.2, 0.1};
        double limit = 0;
        for (const double factor : factors)
          {
            const Oscillation o = oscillate(2, 3, factor, integrator);
            limit               = o.limit;
            n.push_back(2 * M_PI / o.theory / o.dt);
            error.push_back(std::abs(o.omega - reference) / reference);
            ratio.push_back(o.amplitude_ratio);
          }
        const auto p = convergence_table("Oscillation l = 2, " + integrator +
                                           ": omega vs dt -> 0 on the same mesh (explicit limit " +
                                           number(limit).substr(0, 7) + " s)",
                                         "motion_oscillation_" + std::string(integrator == "semi-implicit" ? "semi_implicit" : "symplectic") +
                                           "_step.csv",
                                         "steps_per_period", n, error, {{"amplitude_after_2_periods", ratio}},
                                         "relative_error");
        // Both are second order in the frequency; the semi-implicit step
        // damps at first order (the amplitude column).
        check(integrator + ": frequency converges in the step at order 2", p.back() > 1.8 && p.back() < 2.4,
              p.back(), "in (1.8, 2.4)");
        if (integrator == "symplectic euler")
          check("symplectic euler keeps the amplitude (no damping)", std::abs(ratio.back() - 1) < 0.02,
                ratio.back(), "1 +- 0.02");
      }
  }

  double max_normal_speed(const FilmState &s)
  {
    double v = 0;
    for (const auto &w : s.normal_velocity)
      v = std::max(v, w.norm());
    return v;
  }

  /// Runs a scene and reports how it ended: "ok", or why it stopped (the
  /// run's own diagnosis, or "blew up" once a normal speed exceeds
  /// blow_up m/s).
  std::string survives(const std::string &scene, const std::vector<std::string> &o, double blow_up)
  {
    try
      {
        Simulation sim(scene, quiet(o));
        sim.observe_steps([&](const FilmState &s) {
          if (!(max_normal_speed(s) < blow_up))
            throw NumericalBreakdown("blew up: normal speed " + number(max_normal_speed(s)) + " m/s at step " +
                                     std::to_string(s.step));
        });
        sim.run();
        return "ok";
      }
    catch (const std::exception &e)
      {
        return e.what();
      }
  }

  /// The explicit (symplectic Euler) step's stability limit measured by
  /// bisection (300 steps of the oscillating bubble: stable or not) against
  /// the power-iteration estimate 2 / sqrt(lambda_max(2 sigma D^-1 K)),
  /// over mesh size and thickness. The limit scales as edge x sqrt(h).
  void stability_limit()
  {
    std::ofstream csv(results_file("motion_stability_limit.csv"));
    csv << "level,vertices,thickness_nm,estimate_s,measured_s,ratio\n";
    std::cout << "  level  vertices  h [nm]  estimate [s]  measured [s]  measured/estimate\n";
    double worst = 0;
    std::vector<double> estimates, edges;
    for (const auto &[level, h] : std::vector<std::pair<unsigned int, double>>{{2, 500}, {3, 500}, {4, 500}, {3, 125}, {3, 2000}})
      {
        const std::string scene = source_dir + "/prm/oscillating_bubble.prm";
        std::vector<std::string> o = {"Mesh/Icosphere/Refinement level=" + std::to_string(level),
                                      "Initial conditions/Thickness=" + number(h), "Images/Interval=0",
                                      "Normal motion/Check stability limit=false"};
        double estimate = 0, edge = 1;
        unsigned int vertices = 0;
        {
          Simulation probe(scene, quiet(o));
          estimate = NormalMotion::explicit_stability_limit(probe.state());
          vertices = probe.state().mesh.n_vertices();
          const auto &m = probe.state().mesh;
          for (const auto &t : m.triangles)
            for (unsigned int k = 0; k < 3; ++k)
              edge = std::min(edge, m.vertices[t[k]].distance(m.vertices[t[(k + 1) % 3]]));
        }
        edges.push_back(edge);
        // Bisection in log dt from [0.5, 2] x estimate: 8 halvings, +-0.3 %.
        double stable = 0.5 * estimate, unstable = 2 * estimate;
        for (unsigned int k = 0; k < 8; ++k)
          {
            const double dt = std::sqrt(stable * unstable);
            auto run = o;
            run.push_back("Simulation/Time step=" + number(dt));
            run.push_back("Simulation/End time=" + number(300 * dt));
            (survives(scene, run, 10) == "ok" ? stable : unstable) = dt;
          }
        const double measured = std::sqrt(stable * unstable);
        csv << level << "," << vertices << "," << h << "," << estimate << "," << measured << ","
            << measured / estimate << "\n";
        std::cout << "  " << std::setw(5) << level << std::setw(10) << vertices << std::setw(8) << h
                  << std::setw(14) << estimate << std::setw(14) << measured << std::setw(12)
                  << measured / estimate << "\n";
        worst = std::max(worst, std::abs(measured / estimate - 1));
        estimates.push_back(estimate);
      }
    check("measured explicit limit within 5 % of the estimate (all meshes and thicknesses)", worst < 0.05, worst,
          "< 0.05");
    const double edge_ratio = edges[1] / edges[2];
    check("limit proportional to the smallest edge (level 3 -> 4: edges x" + number(edge_ratio).substr(0, 5) + ")",
          std::abs(estimates[1] / estimates[2] / edge_ratio - 1) < 0.05, estimates[1] / estimates[2], "edge ratio +- 5 %");
    check("limit scales as sqrt(h) (125 -> 2000 nm: x4)", std::abs(estimates[4] / estimates[3] - 4) < 1e-6,
          estimates[4] / estimates[3], "4");
  }

  /// Air volume of every region from the mesh alone, by the divergence
  /// theorem with the field (0, 0, z): V_r = sum of |T| n_z z_T over the
  /// films around r, n = (x1 - x0) x (x2 - x0) / 2|T| pointing out of
  /// regions[t][0] (exact on flat triangles; the code sums tetrahedra).
  std::vector<double> enclosed_volumes(const SurfaceMesh &mesh)
  {
    int n = 0;
    for (const auto &r : mesh.regions)
      n = std::max({n, r[0] + 1, r[1] + 1});
    std::vector<double> volume(n, 0.);
    for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
      {
        const auto &v = mesh.triangles[t];
        const auto &x = mesh.vertices;
        const auto  r = mesh.regions[t];
        if (r[0] == r[1])
          continue;
        const double flux = 0.5 * dealii::cross_product_3d(x[v[1]] - x[v[0]], x[v[2]] - x[v[0]])[2] *
                            (x[v[0]][2] + x[v[1]][2] + x[v[2]][2]) / 3;
        if (r[0] >= 0)
          volume[r[0]] += flux;
        if (r[1] >= 0)
          volume[r[1]] -= flux;
      }
    return volume;
  }

  /// Air volume and film mass while surfaces move: 1000 steps of each
  /// moving scene (meshes coarsened where the scene's is fine), every step
  /// checked. The air volume of each bubble against its volume at the
  /// start, both computed here from the mesh (not against the code's
  /// target, which a correction that followed the volume would match), on
  /// the scenes with bubbles (the others have none to keep): relative drift
  /// <= 1e-12. Film mass <= 1e-12, and where the film flows the coupled
  /// scheme's mass put-back is no more than its CG solve's residual.
  void volume_and_mass()
  {
    struct Case
    {
      std::string scene;
      std::vector<std::string> o;
      unsigned int bubbles;
      bool         flow = false;
    };
    const std::vector<Case> cases = {
      {"oscillating_bubble", {"Simulation/End time=0.01"}, 1},
      {"deforming_sphere", {"Mesh/Icosphere/Refinement level=4", "Simulation/End time=2", "Linear solver/Method=cg"}, 1, true},
      {"catenoid", {"Simulation/End time=2"}, 0},
      {"cube_frame", {"Simulation/End time=2"}, 0},
      {"double_bubble_relax", {"Simulation/End time=2"}, 2}};
    for (const auto &c : cases)
      {
        auto o = c.o;
        o.push_back("Images/Interval=0");
        Simulation sim(source_dir + "/prm/" + c.scene + ".prm", quiet(o));
        const auto   V0 = enclosed_volumes(sim.state().mesh);
        std::vector<unsigned int> bubbles;
        for (unsigned int r = 1; r < V0.size(); ++r)
          if (V0[r] > 0)
            bubbles.push_back(r);
        double       volume = 0, mass = 0, m0 = 0, fixup = 0;
        const auto   film_mass = [](const FilmState &s) {
          double m = 0;
          for (unsigned int i = 0; i < s.mesh.n_vertices(); ++i)
            m += s.thickness[i] * s.fem->lumped_mass()[i];
          return m;
        };
        m0 = film_mass(sim.state());
        unsigned int steps = 0;
        std::string  stop;
        sim.observe_steps([&](const FilmState &s) {
          if (steps >= 1000)
            return;
          ++steps;
          const auto V = enclosed_volumes(s.mesh);
          for (const unsigned int r : bubbles)
            volume = std::max(volume, std::abs(V[r] - V0[r]) / V0[r]);
          mass  = std::max(mass, std::abs(film_mass(s) - m0) / m0);
          fixup = std::max(fixup, s.report.mass_fixup);
        });
        try
          {
            sim.run();
          }
        catch (const NumericalBreakdown &e)
          {
            stop = std::string(" (stopped: ") + e.what() + ")";
          }
        check(c.scene + ": " + std::to_string(steps) + " steps, bubbles", steps >= 1000 && bubbles.size() == c.bubbles,
              bubbles.size(), std::to_string(c.bubbles) + stop);
        if (c.bubbles > 0)
          check(c.scene + ": air volume drift from the start (worst bubble)", volume <= 1e-12, volume, "<= 1e-12");
        check(c.scene + ": film mass drift", mass <= 1e-12, mass, "<= 1e-12");
        // CG stops at Linear solver/Tolerance = 1e-10 of the step's change:
        // its residual (4.5e-13 of the mass) is what is put back.
        if (c.flow)
          check(c.scene + ": largest mass put-back of the flow (CG) in a step", fixup < 1e-11, fixup, "< 1e-11");
      }
  }

  /// Which integrator survives which step on the deforming sphere (normal
  /// motion alone, level 4, 0.2 s or 400 steps): symplectic Euler up to
  /// its limit and no further, the semi-implicit one at any step tried.
  /// Where and why each run fails is printed and written to CSV.
  void stability_map()
  {
    const std::string scene = source_dir + "/prm/deforming_sphere.prm";
    const std::vector<std::string> base = {"Simulation/Stages=normal motion", "Mesh/Icosphere/Refinement level=4",
                                           "Images/Interval=0", "Normal motion/Check stability limit=false"};
    double limit = 0;
    {
      Simulation probe(scene, quiet(base));
      limit = NormalMotion::explicit_stability_limit(probe.state());
    }
    std::ofstream csv(results_file("motion_stability_map.csv"));
    csv << "integrator,dt_s,dt_over_limit,survived,reason\n";
    std::map<std::string, std::map<double, bool>> ok;
    for (const std::string integrator : {"symplectic euler", "semi-implicit"})
      for (const double factor : {0.5, 0.9, 1.1, 2., 10., 100., 1000.})
        {
          const double dt = factor * limit;
          auto         o  = base;
          o.push_back("Normal motion/Integrator=" + integrator);
          o.push_back("Simulation/Time step=" + number(dt));
          o.push_back("Simulation/End time=" + number(std::min(0.2, 400 * dt)));
          const std::string result = survives(scene, o, 100);
          ok[integrator][factor]   = result == "ok";
          std::string reason = result;
          std::replace(reason.begin(), reason.end(), ',', ';');
          csv << integrator << "," << dt << "," << factor << "," << (result == "ok") << ",\"" << reason << "\"\n";
          std::cout << "  " << std::setw(16) << integrator << "  dt = " << std::setw(5) << factor
                    << " x limit: " << result.substr(0, 160) << "\n";
        }
    check("symplectic euler survives below its limit (0.9 x)", ok["symplectic euler"][0.9], "");
    check("symplectic euler fails above its limit (1.1 x)", !ok["symplectic euler"][1.1], "");
    check("semi-implicit survives at 100 x the explicit limit", ok["semi-implicit"][100.], "");
  }

  struct SphereFit
  {
    dealii::Point<3> center;
    double           radius = 0, rms = 0;
    dealii::Point<3> centroid;
  };

  /// Least-squares sphere through the vertices of the triangles with the
  /// given pair of regions: |x|^2 = 2 c.x + k, r^2 = k + |c|^2.
  SphereFit fit_film(const SurfaceMesh &mesh, std::array<int, 2> regions)
  {
    std::sort(regions.begin(), regions.end());
    std::set<unsigned int> vertices;
    for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
      {
        auto r = mesh.regions[t];
        std::sort(r.begin(), r.end());
        if (r == regions)
          vertices.insert(mesh.triangles[t].begin(), mesh.triangles[t].end());
      }
    dealii::FullMatrix<double> A(4, 4);
    dealii::Vector<double>     b(4), c(4);
    SphereFit                  fit;
    for (const unsigned int i : vertices)
      {
        const auto  &x   = mesh.vertices[i];
        const double row[4] = {2 * x[0], 2 * x[1], 2 * x[2], 1};
        for (unsigned int a = 0; a < 4; ++a)
          {
            for (unsigned int e = 0; e < 4; ++e)
              A(a, e) += row[a] * row[e];
            b[a] += row[a] * x.norm_square();
          }
        fit.centroid += x / double(vertices.size());
      }
    A.gauss_jordan();
    A.vmult(c, b);
    fit.center = dealii::Point<3>(c[0], c[1], c[2]);
    fit.radius = std::sqrt(c[3] + fit.center.norm_square());
    for (const unsigned int i : vertices)
      fit.rms += std::pow(mesh.vertices[i].distance(fit.center) - fit.radius, 2) / vertices.size();
    fit.rms = std::sqrt(fit.rms);
    return fit;
  }

  /// The standard double bubble, three spherical caps meeting at 120
  /// degrees, for air volumes V1 >= V2: outer radii r1 >= r2, centres
  /// sqrt(r1^2 + r2^2 - r1 r2) apart, and between them a cap of radius r3 =
  /// r1 r2 / (r1 - r2) through the same ring, bulging into bubble 1. With
  /// the ring's plane at t from centre 1 (radius a) and the volume of a cap
  /// of height k of a sphere of radius R, pi k^2 (3R - k) / 3: V1 = cap of
  /// sphere 1 below the plane (k = r1 + t) less the lens between the plane
  /// and the middle cap, V2 = cap of sphere 2 above it (k = d + r2 - t)
  /// plus the lens. V2/V1 grows with q = r2/r1 from 0 to 1: bisection on q,
  /// then the scale from V1. Returns {r1, r2, r3}.
  std::array<double, 3> standard_double_bubble(double V1, double V2)
  {
    const auto cap = [](double R, double k) { return M_PI * k * k * (3 * R - k) / 3; };
    // Volumes for r1 = 1, r2 = q.
    const auto volumes = [&](double q) {
      const double d = std::sqrt(1 + q * q - q), t = (d * d + 1 - q * q) / (2 * d), a2 = 1 - t * t;
      double       lens = 0;
      if (q < 1)
        {
          const double r3 = q / (1 - q);
          lens            = cap(r3, r3 - std::sqrt(r3 * r3 - a2));
        }
      return std::array<double, 2>{{cap(1, 1 + t) - lens, cap(q, d + q - t) + lens}};
    };
    double lo = 1e-3, hi = 1;
    for (unsigned int k = 0; k < 200; ++k)
      {
        const double q = 0.5 * (lo + hi);
        const auto   v = volumes(q);
        (v[1] / v[0] < V2 / V1 ? lo : hi) = q;
      }
    const double q = 0.5 * (lo + hi), r1 = std::cbrt(V1 / volumes(q)[0]), r2 = q * r1;
    return {{r1, r2, r1 * r2 / (r1 - r2)}};
  }

  /// Area and liquid (the integral of the P1 thickness) of the films
  /// between a pair of regions.
  std::array<double, 2> film_area_and_liquid(const FilmState &state, std::array<int, 2> regions)
  {
    const SurfaceMesh &mesh = state.mesh;
    std::sort(regions.begin(), regions.end());
    std::array<double, 2> sum{};
    for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
      {
        auto r = mesh.regions[t];
        std::sort(r.begin(), r.end());
        const auto &v = mesh.triangles[t];
        if (r != regions)
          continue;
        const double area = 0.5 * dealii::cross_product_3d(mesh.vertices[v[1]] - mesh.vertices[v[0]],
                                                           mesh.vertices[v[2]] - mesh.vertices[v[0]])
                                    .norm();
        sum[0] += area;
        sum[1] += area * (state.thickness[v[0]] + state.thickness[v[1]] + state.thickness[v[2]]) / 3;
      }
    return sum;
  }

  /// A double bubble relaxing from the radical-plane start (flat film
  /// between the bubbles) to the standard double bubble: three spherical
  /// caps with 1/r3 = 1/r1 - 1/r2 meeting at 120 degrees. That relation and
  /// the angles hold for any pair of volumes; the radii are what the
  /// bubbles' air volumes (computed here from the initial mesh) fix: the
  /// fitted radii against the exact standard double bubble of those
  /// volumes (standard_double_bubble). Angles from the fitted spheres at
  /// their common ring (each film's tangent there, normal to the ring,
  /// towards the film). And the thickness: each vertex keeps its liquid
  /// h A as the films stretch (the relaxation's remap moves it a little
  /// and restores it per component), so from the uniform 500 nm each film
  /// thins or thickens by its area change, which from the flat-middle start
  /// is a few per cent.
  /// The relaxed double bubble's shape: spheres fitted to its films, the
  /// relation 1/r3 = 1/r2 - 1/r1 (relative error), the worst angle between
  /// the films along the ring (deg from 120) and the fitted radii against
  /// the exact standard double bubble of air volumes @p V.
  struct DoubleBubbleShape
  {
    SphereFit f1, f2, f3;
    double    relation_error = 0, angle_error = 0, radius_error = 0, curvature = 0;
  };

  DoubleBubbleShape double_bubble_shape(const SurfaceMesh &mesh, const std::vector<double> &V)
  {
    DoubleBubbleShape shape;
    const auto        exact = standard_double_bubble(V[1], V[2]);
    const SphereFit   f1 = fit_film(mesh, {{0, 1}}), f2 = fit_film(mesh, {{0, 2}}), f3 = fit_film(mesh, {{1, 2}});
    shape.f1 = f1;
    shape.f2 = f2;
    shape.f3 = f3;
    for (unsigned int f = 0; f < 3; ++f)
      shape.radius_error = std::max(shape.radius_error, std::abs((f == 0 ? f1 : f == 1 ? f2 : f3).radius / exact[f] - 1));
    shape.curvature      = 1 / f2.radius - 1 / f1.radius;
    shape.relation_error = std::abs(1 / f3.radius - shape.curvature) / shape.curvature;
    // The ring where the outer spheres meet.
    const double               d = f1.center.distance(f2.center);
    const dealii::Tensor<1, 3> n = (f2.center - f1.center) / d;
    const double t = (d * d + f1.radius * f1.radius - f2.radius * f2.radius) / (2 * d);
    const double ring = std::sqrt(f1.radius * f1.radius - t * t);
    dealii::Tensor<1, 3> u = dealii::cross_product_3d(n, dealii::Tensor<1, 3>({0, 0, 1}));
    if (u.norm() < 1e-6)
      u = dealii::cross_product_3d(n, dealii::Tensor<1, 3>({0, 1, 0}));
    u /= u.norm();
    for (unsigned int k = 0; k < 8; ++k)
      {
        const dealii::Tensor<1, 3> radial = std::cos(k * M_PI / 4) * u +
                                            std::sin(k * M_PI / 4) * dealii::cross_product_3d(n, u);
        const dealii::Point<3>     P = f1.center + t * n + ring * radial;
        const dealii::Tensor<1, 3> along = dealii::cross_product_3d(n, radial);
        std::array<dealii::Tensor<1, 3>, 3> tangent;
        for (unsigned int f = 0; f < 3; ++f)
          {
            const SphereFit     &fit    = f == 0 ? f1 : f == 1 ? f2 : f3;
            dealii::Tensor<1, 3> normal = (P - fit.center) / (P - fit.center).norm();
            dealii::Tensor<1, 3> w      = fit.centroid - P;
            w -= (w * normal) * normal + (w * along) * along;
            tangent[f] = w / w.norm();
          }
        for (unsigned int a = 0; a < 3; ++a)
          shape.angle_error = std::max(shape.angle_error, std::abs(std::acos(tangent[a] * tangent[(a + 1) % 3]) * 180 / M_PI - 120));
      }
    return shape;
  }

  void double_bubble()
  {
    std::vector<double> h, relation_error, angle_error, radius_error, thickness_low, thickness_high, liquid_error,
      area_change;
    for (const double size : {0.003, 0.0015})
      {
        Simulation       sim(source_dir + "/prm/double_bubble_relax.prm",
                             quiet({"Mesh/Bubble cluster/Mesh size=" + number(size), "Images/Interval=0"}));
        const auto       V     = enclosed_volumes(sim.state().mesh);
        const auto       exact = standard_double_bubble(V[1], V[2]);
        const std::array<std::array<int, 2>, 3> films = {{{{0, 1}}, {{0, 2}}, {{1, 2}}}};
        std::array<std::array<double, 2>, 3> start{};
        for (unsigned int f = 0; f < 3; ++f)
          start[f] = film_area_and_liquid(sim.state(), films[f]);
        const RunSummary s     = sim.run();
        const auto      &mesh  = sim.state().mesh;
        const DoubleBubbleShape shape = double_bubble_shape(mesh, V);
        const SphereFit &f1 = shape.f1, &f2 = shape.f2, &f3 = shape.f3;
        const double     worst_radius = shape.radius_error, curvature = shape.curvature, worst = shape.angle_error;
        radius_error.push_back(worst_radius);
        // Each film's area change, and its liquid.
        double stretch = 0, liquid = 0;
        for (unsigned int f = 0; f < 3; ++f)
          {
            const auto now = film_area_and_liquid(sim.state(), films[f]);
            stretch        = std::max(stretch, std::abs(now[0] / start[f][0] - 1));
            liquid         = std::max(liquid, std::abs(now[1] / start[f][1] - 1));
          }
        liquid_error.push_back(liquid);
        area_change.push_back(stretch);
        thickness_low.push_back(s.final.min_thickness_nm);
        thickness_high.push_back(s.final.max_thickness_nm);
        relation_error.push_back(shape.relation_error);
        angle_error.push_back(worst);
        h.push_back(0.003 / size);
        std::cout << "  mesh size " << size << " (" << mesh.n_vertices() << " vertices): r1 = " << f1.radius
                  << ", r2 = " << f2.radius << ", r3 = " << f3.radius << " (flat at the start), 1/r2 - 1/r1 = " << curvature << ", 1/r3 = " << 1 / f3.radius << "; fit rms "
                  << std::max({f1.rms, f2.rms, f3.rms}) << " m; max normal speed " << s.final.max_normal_speed
                  << " m/s; angles within " << worst << " deg of 120\n"
                  << "    air volumes " << V[1] << ", " << V[2] << " m^3: exact standard double bubble r1 = "
                  << exact[0] << ", r2 = " << exact[1] << ", r3 = " << exact[2] << " (fits within " << worst_radius
                  << "); thickness " << s.final.min_thickness_nm << " .. " << s.final.max_thickness_nm
                  << " nm; films' areas changed by up to " << stretch << ", their liquid by " << liquid << "\n";
      }
    const auto p = convergence_table("Double bubble: |1/r3 - (1/r2 - 1/r1)| / (1/r2 - 1/r1) after relaxing",
                                     "motion_double_bubble.csv", "refinement", h, relation_error,
                                     {{"max_angle_error_deg", angle_error}, {"radius_error", radius_error},
                                      {"min_thickness_nm", thickness_low}, {"max_thickness_nm", thickness_high}},
                                     "relative_error");
    check("double bubble: 1/r3 = 1/r1 - 1/r2 within 0.5 % on the finer mesh", relation_error.back() < 5e-3,
          relation_error.back(), "< 5e-3 (1 at the flat start)");
    check("double bubble: films meet at 120 degrees within 0.1 degree", angle_error.back() < 0.1, angle_error.back(),
          "< 0.1 deg (9 at the flat start)");
    check("double bubble: both errors fall with the mesh", relation_error[1] < relation_error[0] &&
                                                             angle_error[1] < angle_error[0],
          relation_error[1] / relation_error[0], "< 1");
    // (The polyhedra hold the initial mesh's volumes, a little below the
    // spheres': the radii converge at second order, 1.7e-3 -> 4.4e-4.)
    check("double bubble: fitted radii against the exact standard double bubble of the air volumes, on the finer "
          "mesh",
          radius_error.back() < 1e-3, radius_error.back(), "< 1e-3 (relative, worst of r1, r2, r3)");
    check("double bubble: the radius error falls with the mesh", radius_error[1] < radius_error[0],
          radius_error[1] / radius_error[0], "< 1");
    // Without flow each vertex keeps its liquid: only the ring's vertices,
    // shared by three films, and the relaxation's remap move a little
    // between the films.
    check("double bubble: each film keeps its liquid (worst film, both meshes)",
          std::max(liquid_error[0], liquid_error[1]) < 0.01, std::max(liquid_error[0], liquid_error[1]),
          "< 1 % (the films' areas change by " + text(area_change.back()) + ")");
    // The films stretch by at most 2.4 % from the flat-middle start, more
    // next to the ring, where the flat film bulges and the outer films
    // turn: measured 474..521 nm (3 mm) and 477..523 nm (1.5 mm), the same
    // on both meshes. Before the tangential relaxation stopped stretching
    // the film it slid (doc/motion.md), 387..622 and 385..693 nm, growing
    // with refinement.
    check("double bubble: thickness range, both meshes (from a uniform 500 nm)",
          std::min(thickness_low[0], thickness_low[1]) > 460 && std::max(thickness_high[0], thickness_high[1]) < 540,
          text(std::min(thickness_low[0], thickness_low[1])) + " .. " +
            text(std::max(thickness_high[0], thickness_high[1])) + " nm (expected within 460 .. 540)");
  }

  /// The 180-degree start (two fused spheres, the overlap given to the
  /// smaller): without remeshing the motion stops at the quality limit
  /// within the first steps; with the 'remesh' stage it relaxes to the
  /// standard double bubble, each bubble keeping its air and the foam its
  /// liquid through every remesh.
  void double_bubble_merge()
  {
    const std::string scene = source_dir + "/prm/double_bubble_merge.prm";
    {
      Simulation sim(scene, quiet({"Simulation/Stages=normal motion",
                                   "Images/Interval=0"}));
      bool stopped = false;
      try
        {
          sim.run();
        }
      catch (const NumericalBreakdown &e)
        {
          stopped = std::string(e.what()).find("quality") != std::string::npos;
          std::cout << "  without remeshing: " << e.what() << "\n";
        }
      check("double bubble from 180 degrees, no remeshing: stops at the quality limit", stopped,
            sim.state().step, "a stop naming the mesh quality");
    }
    Simulation sim(scene, quiet({"Images/Interval=0", "Output/Diagnostics interval=1"}));
    const auto V     = enclosed_volumes(sim.state().mesh);
    const auto start = double_bubble_shape(sim.state().mesh, V);
    unsigned int edits = 0, t1 = 0;
    double       worst_volume = 0, worst_mass = 0, q_min = 1;
    sim.observe_steps([&](const FilmState &state) {
      edits += state.report.remesh_edits;
      t1 += state.report.t1_events;
      q_min = std::min(q_min, worst_quality(state.mesh));
    });
    const RunSummary s = sim.run();
    worst_volume       = s.final.volume_drift;
    worst_mass         = s.final.mass_drift;
    const auto shape   = double_bubble_shape(sim.state().mesh, V);
    std::cout << "  start: films within " << start.angle_error << " deg of 120; end after " << edits
              << " remesh edits: r1 = " << shape.f1.radius << ", r2 = " << shape.f2.radius << ", r3 = " << shape.f3.radius
              << ", relation error " << shape.relation_error << ", angles within " << shape.angle_error
              << " deg, radii vs exact " << shape.radius_error << ", worst quality seen " << q_min << "\n";
    check("double bubble merge: the start is far from 120 degrees", start.angle_error > 30, start.angle_error, "> 30 deg");
    check("double bubble merge: remeshed on the way", edits > 100, edits, "> 100 edits");
    check("double bubble merge: no T1 (a double bubble has none)", t1 == 0, t1, "0");
    check("double bubble merge: 1/r3 = 1/r_small - 1/r_large within 1 %", shape.relation_error < 1e-2,
          shape.relation_error, "< 1e-2");
    check("double bubble merge: films at 120 degrees within 1 degree", shape.angle_error < 1, shape.angle_error, "< 1 deg");
    check("double bubble merge: air volumes through every remesh", worst_volume < 1e-10, worst_volume, "< 1e-10");
    check("double bubble merge: liquid through every remesh", worst_mass < 1e-13, worst_mass, "< 1e-13");
  }

  /// The number of wire edges (one film) of @p mesh and the largest
  /// @p off_curve of their vertices.
  std::pair<unsigned int, double> wire_vertices_off(const SurfaceMesh                                     &mesh,
                                                    const std::function<double(const dealii::Point<3> &)> &off_curve)
  {
    const EdgeIncidence edges(mesh);
    unsigned int        wire = 0;
    double              off  = 0;
    for (unsigned int e = 0; e < edges.n_edges(); ++e)
      if (edges.valence(e) == 1)
        {
          ++wire;
          for (const unsigned int v : edges.vertices[e])
            off = std::max(off, off_curve(mesh.vertices[v]));
        }
    return {wire, off};
  }

  /// A .geo's wire is gmsh's curve: the twisted loop's spline wire (a
  /// saddle, no circle) remeshed at 0.4 mean edges keeps every wire vertex
  /// on the spline (the circle through an edge and its neighbour is off it
  /// by the curve's torsion).
  void twisted_loop_wire()
  {
    Simulation sim(source_dir + "/prm/catenoid.prm",
                   quiet({"Images/Interval=0", "Mesh/File/File name=" + source_dir + "/meshes/twisted_loop.geo",
                          "Simulation/Stages=remesh, normal motion", "Remeshing/Target edge length=0.4",
                          "Simulation/End time=0.002"}));
    const unsigned int before = read_mesh(source_dir + "/meshes/twisted_loop.geo").wire_edges.size();
    sim.run();
    WireCurves spline(source_dir + "/meshes/twisted_loop.geo", 1);
    const auto [wire, off] =
      wire_vertices_off(sim.state().mesh, [&](const dealii::Point<3> &p) { return spline.distance(1, p); });
    check("twisted loop remeshed at 0.4 mean edges: wire edges " + std::to_string(before) + " -> " +
            std::to_string(wire) + ", every wire vertex on gmsh's spline",
          off < 1e-11 && wire >= 2 * before, off, "< 1e-11 m");
    // An edge across the closed spline's seam (its parameter jumps at the
    // loop's first point, (R, 0, 0)): between the points before and after.
    const double           step = 2 * M_PI / 32, R = 0.05, A = 0.02;
    const dealii::Point<3> a(R * std::cos(step), -R * std::sin(step), -A * std::sin(2 * step)),
      b(R * std::cos(step), R * std::sin(step), A * std::sin(2 * step));
    const auto   across = spline.middle(1, a, b);
    const double seam   = across ? across->distance(dealii::Point<3>(R, 0, 0)) / a.distance(b) : 1;
    check("twisted loop: the middle of an edge across the spline's seam is next to the seam point", seam < 0.05,
          seam, "< 0.05 of the edge");
  }

  /// An OBJ's wire is its polyline: a flat film on a 12-gon (written here)
  /// remeshed at 0.4 mean edges keeps every wire vertex on the polygon's
  /// sides (the circle rule would bow them out onto the circumcircle).
  void obj_polyline_wire()
  {
    const std::string obj = std::filesystem::temp_directory_path().string() + "/lamella-polygon-" +
                            std::to_string(::getpid()) + ".obj";
    const unsigned int n = 12;
    const double       R = 0.03;
    std::vector<dealii::Point<3>> corner;
    {
      std::ofstream out(obj);
      out << "v 0 0 0\n";
      for (unsigned int k = 0; k < n; ++k)
        {
          corner.emplace_back(R * std::cos(2 * M_PI * k / n), R * std::sin(2 * M_PI * k / n), 0);
          out << "v " << corner.back()[0] << " " << corner.back()[1] << " 0\n";
        }
      for (unsigned int k = 0; k < n; ++k)
        out << "f 1 " << k + 2 << " " << (k + 1) % n + 2 << "\n";
    }
    // (the corners as written: the polygon the film is held by)
    corner = read_mesh(obj).vertices;
    corner.erase(corner.begin());
    Simulation sim(source_dir + "/prm/catenoid.prm",
                   quiet({"Images/Interval=0", "Mesh/File/File name=" + obj, "Simulation/Stages=remesh, normal motion",
                          "Remeshing/Target edge length=0.4", "Simulation/End time=0.002"}));
    sim.run();
    std::filesystem::remove(obj);
    // Distance to the nearest side of the polygon.
    const auto [wire, off] = wire_vertices_off(sim.state().mesh, [&](const dealii::Point<3> &p) {
      double nearest = 1;
      for (unsigned int k = 0; k < n; ++k)
        {
          const Tangent side = corner[(k + 1) % n] - corner[k], r = p - corner[k];
          const double  s    = std::clamp(r * side / side.norm_square(), 0., 1.);
          nearest            = std::min(nearest, (r - s * side).norm());
        }
      return nearest;
    });
    check("OBJ 12-gon remeshed at 0.4 mean edges: wire edges 12 -> " + std::to_string(wire) +
            ", every wire vertex on the polygon",
          off < 1e-15 && wire >= 2 * n, off, "< 1e-15 m");
  }

  /// Remeshing does not change where a film settles: the catenoid's neck
  /// and the cube frame's film area with the 'remesh' stage (every 5 steps)
  /// against without, after the same time.
  void remeshed_equilibria()
  {
    const auto area = [](const FilmState &state) {
      double sum = 0;
      for (const double a : state.fem->cell_areas())
        sum += a;
      return sum;
    };
    for (const std::string name : {"catenoid", "cube_frame"})
      {
        std::array<double, 2> measure{};
        std::array<unsigned int, 2> edits{};
        for (const bool remeshed : {false, true})
          {
            std::vector<std::string> o = {"Images/Interval=0"};
            if (remeshed)
              o.insert(o.end(), {"Simulation/Stages=remesh, normal motion", "Remeshing/Interval=5"});
            Simulation sim(source_dir + "/prm/" + name + ".prm", quiet(o));
            sim.observe_steps([&](const FilmState &state) { edits[remeshed] += state.report.remesh_edits; });
            sim.run();
            measure[remeshed] = name == "catenoid" ? neck_radius(sim.state().mesh) : area(sim.state());
            if (name == "catenoid" && remeshed)
              {
                // Its rings are curved wires: split where the target asks for
                // edges shorter than theirs, their new vertices go on the
                // circles (a chord's middle would be inside).
                Simulation fine(source_dir + "/prm/catenoid.prm",
                                quiet({"Images/Interval=0", "Simulation/Stages=remesh, normal motion",
                                       "Remeshing/Target edge length=0.4", "Simulation/End time=0.01"}));
                fine.run();
                const SurfaceMesh  &mesh = fine.state().mesh;
                const EdgeIncidence edges(mesh);
                double              off = 0;
                for (unsigned int e = 0; e < edges.n_edges(); ++e)
                  if (edges.valence(e) == 1)
                    for (const unsigned int v : edges.vertices[e])
                      off = std::max(off, std::abs(std::hypot(mesh.vertices[v][0], mesh.vertices[v][1]) / 0.05 - 1));
                unsigned int ring = 0;
                for (unsigned int e = 0; e < edges.n_edges(); ++e)
                  ring += edges.valence(e) == 1;
                check("catenoid remeshed at 0.4 mean edges: " + std::to_string(ring) +
                        " ring edges, every ring vertex on its circle",
                      off < 1e-12 && ring > sim.state().mesh.n_vertices() / 1000, off, "< 1e-12 relative");
                twisted_loop_wire();
                obj_polyline_wire();
              }
          }
        const double difference = std::abs(measure[1] / measure[0] - 1);
        std::cout << "  " << name << ": " << (name == "catenoid" ? "neck " : "area ") << measure[0] << " without, "
                  << measure[1] << " with remeshing (" << edits[1] << " edits)\n";
        check(name + ": remeshed (" + std::to_string(edits[1]) + " edits) against not, " +
                (name == "catenoid" ? "neck radius" : "film area"),
              difference <= 1e-3 && edits[1] > 0, difference, "<= 1e-3 relative");
      }
  }

  /// Four bubbles in a planar arrangement squeezed (prm/four_bubbles_t1.prm,
  /// coarser and faster): the middle film's borders with the outside air
  /// shorten until they collapse (T1, the border-removing direction), which
  /// leaves points where six borders meet; the vertex pop turns one into
  /// the new film between bubbles 3 and 4 (the T1's other half), and none
  /// pops straight back (the hysteresis: without it the border re-forms
  /// and collapses every step). The new film grows until the four bubbles
  /// touch pairwise (in 3D the planar four-bubble cluster becomes the
  /// tetrahedral one, every pair sharing a film) and the cluster comes to
  /// rest: the set of films changes exactly once, Plateau's laws hold again,
  /// the films meet at 120 degrees (the motion only knows the forces), the
  /// new film's area settles, and the bubbles keep their air and the
  /// cluster its liquid throughout.
  void four_bubbles_border_collapse()
  {
    Simulation sim(source_dir + "/prm/four_bubbles_t1.prm",
                   quiet({"Images/Interval=0", "Mesh/Bubble cluster/Mesh size=0.005", "Simulation/End time=1.3",
                          "Normal motion/Volume change time=0.6"}));
    const PlateauCounts before = count_plateau(sim.state().mesh);
    const auto          films  = [](const SurfaceMesh &mesh) {
      std::set<std::pair<int, int>> pairs;
      for (const auto &r : mesh.regions)
        pairs.insert(std::minmax(r[0], r[1]));
      return pairs;
    };
    const auto area_between = [](const SurfaceMesh &mesh, int a, int b) {
      double area = 0;
      for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
        if (std::minmax(mesh.regions[t][0], mesh.regions[t][1]) == std::minmax(a, b))
          {
            const auto &v = mesh.triangles[t];
            area += 0.5 * dealii::cross_product_3d(mesh.vertices[v[1]] - mesh.vertices[v[0]],
                                                   mesh.vertices[v[2]] - mesh.vertices[v[0]])
                            .norm();
          }
      return area;
    };
    auto         film_set = films(sim.state().mesh);
    unsigned int t1 = 0, first = 0, film_set_changes = 0, most_six = 0;
    double       area_at_1_2 = 0;
    sim.observe_steps([&](const FilmState &state) {
      t1 += state.report.t1_events;
      if (state.report.t1_events && !first)
        first = state.step;
      if (const auto now = films(state.mesh); now != film_set)
        {
          ++film_set_changes;
          film_set = now;
        }
      most_six = std::max(most_six, count_plateau(state.mesh).junctions_other);
      if (state.step == 600)
        area_at_1_2 = area_between(state.mesh, 3, 4);
    });
    const RunSummary    s     = sim.run();
    const SurfaceMesh  &mesh  = sim.state().mesh;
    const PlateauCounts after = count_plateau(mesh);
    const double        area  = area_between(mesh, 3, 4);
    double              diameter = 0;
    std::vector<unsigned int> on_new_film;
    for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
      if (std::minmax(mesh.regions[t][0], mesh.regions[t][1]) == std::minmax(3, 4))
        on_new_film.insert(on_new_film.end(), mesh.triangles[t].begin(), mesh.triangles[t].end());
    for (const unsigned int i : on_new_film)
      for (const unsigned int j : on_new_film)
        diameter = std::max(diameter, mesh.vertices[i].distance(mesh.vertices[j]));
    const auto angles = plateau_angles(mesh);
    std::cout << "  first T1 at step " << first << ", T1 events " << t1 << ", film sets " << film_set_changes
              << "; new film 3|4: area " << area * 1e4 << " cm^2 (" << area_at_1_2 * 1e4 << " at 1.2 s), across "
              << diameter * 100 << " cm; films off 120 deg by "
              << PlateauAngles::mean_deviation(angles.film_angles, film_angle_ideal) << " on average (worst "
              << PlateauAngles::worst_deviation(angles.film_angles, film_angle_ideal) << "), borders off 109.47 by "
              << PlateauAngles::mean_deviation(angles.border_angles, border_angle_ideal) << "\n";
    check("four bubbles: Plateau's laws at the start (4 junctions of four borders)",
          before.junctions_four == 4 && before.junctions_other == 0 && before.borders_other == 0, before.junctions_four, "4");
    check("four bubbles: the middle film's outer borders collapse (T1 events)", t1 > 0 && first > 100, first,
          "a T1 after step 100");
    check("four bubbles: points where six borders meet on the way", most_six >= 1, most_six, ">= 1");
    check("four bubbles: exactly one T1 (the set of films changes once: 3|4 appears)",
          film_set_changes == 1 && film_set.count({3, 4}) == 1, film_set_changes, "1");
    check("four bubbles: no T1 flips back and forth", t1 <= 6, t1, "<= 6");
    check("four bubbles: Plateau's laws at rest", after.borders_other == 0 && after.junctions_other == 0,
          after.junctions_other, "0");
    check("four bubbles: the new film at rest (area within 1e-3 over the last 0.1 s)",
          std::abs(area / area_at_1_2 - 1) < 1e-3, std::abs(area / area_at_1_2 - 1), "< 1e-3");
    check("four bubbles: films at 120 degrees at rest (chords: within the h / 2R of the mesh)",
          PlateauAngles::mean_deviation(angles.film_angles, film_angle_ideal) < 3,
          PlateauAngles::mean_deviation(angles.film_angles, film_angle_ideal), "< 3 deg");
    check("four bubbles: air volumes through the T1", s.final.volume_drift < 1e-10, s.final.volume_drift, "< 1e-10");
    check("four bubbles: liquid through the T1", s.final.mass_drift < 1e-13, s.final.mass_drift, "< 1e-13");
  }

  /// Runs @p sim to its end: "" then, else the diagnosis it stopped with.
  std::string run_to_end(Simulation &sim, RunSummary &summary)
  {
    try
      {
        summary = sim.run();
      }
    catch (const std::exception &e)
      {
        return e.what();
      }
    return "";
  }

  /// The largest relative difference of a bubble's air volume from its
  /// target.
  double air_volume_drift(const FilmState &state)
  {
    const auto volume = region_volumes(state.mesh);
    double     drift  = 0;
    for (unsigned int r = 1; r < volume.size() && r < state.air_volume_target.size(); ++r)
      if (state.air_volume_target[r] > 0)
        drift = std::max(drift, std::abs(volume[r] / state.air_volume_target[r] - 1));
    return drift;
  }

  /// The authors' 10bubbles.obj with its labels (../shared/meshes), moving:
  /// remesh + normal motion holding slivers, with @p more; exits 77
  /// (skipped) where the mesh is missing.
  std::vector<std::string> ten_bubbles_moving(std::vector<std::string> more)
  {
    const std::string obj = shared_mesh("10bubbles.obj"), labels = shared_mesh("10bubbles_flabel.txt");
    if (obj.empty() || labels.empty())
      std::exit(77);
    more.insert(more.begin(), {"Mesh/File/File name=" + obj, "Mesh/File/Face labels=" + labels,
                               "Simulation/Stages=remesh, normal motion", "Normal motion/Minimum quality=0.005",
                               "Normal motion/Hold slivers=true"});
    return quiet(more);
  }

  /// The authors' 10bubbles.obj moving (remesh + normal motion, dt 1 ms):
  /// its films meet almost tangentially and start at 2.8 m/s, so without
  /// the clearance two films cross in the second step (the remesh's check
  /// stops the run). With it the surface never intersects (checked after
  /// every step, exact predicates), vertices are held where films come
  /// near, and the air volumes stay exact although the held vertices take
  /// no part in their correction. 100 steps, with the slivers held (at
  /// step 13 a triangle falls below the 0.005 asked here otherwise).
  void ten_bubbles_clearance()
  {
    Simulation   sim(source_dir + "/benchmarks/ten_bubbles.prm", ten_bubbles_moving({"Simulation/End time=0.1"}));
    unsigned int crossing_steps = 0, held = 0, late_t1 = 0, retries = 0, off_plateau = 0, off_later = 0, off_end = 0;
    double       drift          = 0;
    sim.observe_steps([&](const FilmState &state) {
      crossing_steps += !intersecting_triangles(state.mesh, 1).empty();
      if (state.step >= 2)
        {
          const PlateauCounts counts = count_plateau(state.mesh);
          const unsigned int  off    = counts.borders_other + counts.junctions_other;
          (state.step <= 30 ? off_plateau : off_later) = std::max(state.step <= 30 ? off_plateau : off_later, off);
          off_end = off;
        }
      held += state.report.clearance_limited;
      drift = std::max(drift, air_volume_drift(state));
      if (state.step > 15 && state.step <= 30)
        late_t1 += state.report.t1_events;
      if (state.step <= 30)
        retries += state.report.remesh_retries;
    });
    RunSummary        summary;
    const std::string stopped = run_to_end(sim, summary);
    std::cout << "  steps " << sim.state().step << ", vertex steps held " << held << ", T1 events in steps 16-30 "
              << late_t1 << ", remeshes made again careful " << retries << "\n";
    std::cout << "  points off Plateau's laws in steps 31-100: at most " << off_later << ", at step 100: " << off_end
              << "\n";
    check("10bubbles moving: 100 steps without a stop", stopped.empty() && sim.state().step == 100,
          stopped.empty() ? std::to_string(sim.state().step) + " steps" : stopped);
    check("10bubbles moving: no step leaves intersecting films", crossing_steps == 0, crossing_steps, "0");
    check("10bubbles moving: vertices held by the clearance", held > 0, held, "> 0");
    check("10bubbles moving: air volumes with held vertices", drift < 1e-10, drift, "< 1e-10");
    // A film zipped and popped back the same way, or a border collapsed and
    // pulled out again, is no T1: before those were refused, 4 per step.
    check("10bubbles moving: no T1 made and undone at every step", late_t1 <= 15, late_t1, "<= 15 in 15 steps");
    // The fast remesh intersected at the same narrow gap every step: after
    // one retry the next ten remeshes are careful at once.
    check("10bubbles moving: fast remeshes retried", retries <= 4, retries, "<= 4 in 30 steps");
    // The input's 43 edges of four films and 58 junction points off four
    // borders, all resolved from step 2 on (the last six: wedges of the
    // outside air meeting at a point, retracted).
    check("10bubbles moving: Plateau's laws in steps 2-30 (borders of three films, junctions of four borders)",
          off_plateau == 0, off_plateau, "0 off in any step");
    // A point the T1 hysteresis holds off Plateau's shape (from step 40:
    // the outside air meeting itself about three bubbles) is pulled apart
    // once its vanished border is forgotten (50 remeshes).
    check("10bubbles moving: Plateau's laws at step 100", off_end == 0, off_end, "0");
  }

  /// 10bubbles.obj remeshed only when its triangles ask (Interval = 0): the
  /// slivers the motion holds, which no remesh mends, do not call for a
  /// remesh at every step (they did: the rule of the worst triangle), and
  /// the T1s still bring it to Plateau's laws.
  void ten_bubbles_when_needed()
  {
    Simulation   sim(source_dir + "/benchmarks/ten_bubbles.prm",
                     ten_bubbles_moving({"Remeshing/Interval=0", "Simulation/End time=0.06"}));
    unsigned int remeshes = 0, crossing_steps = 0, off_end = 0;
    sim.observe_steps([&](const FilmState &state) {
      remeshes += state.report.remeshes;
      crossing_steps += !intersecting_triangles(state.mesh, 1).empty();
      const PlateauCounts counts = count_plateau(state.mesh);
      off_end                    = counts.borders_other + counts.junctions_other;
    });
    RunSummary        summary;
    const std::string stopped = run_to_end(sim, summary);
    std::cout << "  steps " << sim.state().step << ", remeshes " << remeshes << ", off Plateau's laws at the end "
              << off_end << "\n";
    check("10bubbles remeshed when needed: 60 steps without a stop", stopped.empty() && sim.state().step == 60,
          stopped.empty() ? std::to_string(sim.state().step) + " steps" : stopped);
    check("10bubbles remeshed when needed: no step leaves intersecting films", crossing_steps == 0, crossing_steps, "0");
    check("10bubbles remeshed when needed: held slivers do not remesh every step", remeshes <= 45, remeshes,
          "<= 45 in 60 steps");
    check("10bubbles remeshed when needed: Plateau's laws at step 60", off_end == 0, off_end, "0");
  }

  /// prm/ten_bubbles_relax.prm, 60 ms: the gmsh cluster, whose borders are
  /// far shorter than its mesh and whose junction points crowd, relaxes
  /// under surface tension with remeshing and T1 (zips, pinched channels,
  /// pops): it runs on (before the T1 of corners and channels it stopped
  /// on mesh quality at step 5), keeps Plateau's counts, its air volumes
  /// and liquid, intersects nowhere, and moves towards 120 degrees.
  void ten_bubbles_relax()
  {
    Simulation sim(source_dir + "/prm/ten_bubbles_relax.prm",
                   quiet({"Simulation/End time=0.06", "Images/Interval=0", "Output/Interval=0"}));
    const auto   start = plateau_angles(sim.state().mesh);
    // The gmsh mesh as generated (sim's has had the input remesh).
    const SurfaceMesh input =
      Simulation(source_dir + "/prm/ten_bubbles_relax.prm",
                 quiet({"Remeshing/Improve input mesh=false", "Images/Interval=0", "Output/Interval=0"}))
        .state()
        .mesh;
    unsigned int t1 = 0, held = 0;
    double       drift = 0;
    sim.observe_steps([&](const FilmState &state) {
      t1 += state.report.t1_events;
      held += state.report.slivers_held;
      drift = std::max(drift, air_volume_drift(state));
    });
    RunSummary        summary;
    const std::string stopped = run_to_end(sim, summary);
    const auto          end    = plateau_angles(sim.state().mesh);
    const PlateauCounts counts = count_plateau(sim.state().mesh);
    const double mean_start = PlateauAngles::mean_deviation(start.film_angles, film_angle_ideal),
                 mean_end   = PlateauAngles::mean_deviation(end.film_angles, film_angle_ideal);
    std::cout << "  steps " << sim.state().step << ", T1 events " << t1 << ", vertex steps held at slivers " << held
              << "; films off 120 deg by " << mean_start << " -> " << mean_end << " deg on average (worst "
              << PlateauAngles::worst_deviation(end.film_angles, film_angle_ideal) << "), borders off 109.47 deg by "
              << PlateauAngles::mean_deviation(start.border_angles, border_angle_ideal) << " -> "
              << PlateauAngles::mean_deviation(end.border_angles, border_angle_ideal) << "\n";
    {
      // Histograms of the film angles (bins of 5 degrees) and of the
      // triangles' shape quality (bins of 0.05), start and end, for
      // doc/remeshing.md.
      std::array<unsigned int, 36> angle_in{}, angle_out{};
      for (const double a : start.film_angles)
        ++angle_in[std::min(35, int(a / 5))];
      for (const double a : end.film_angles)
        ++angle_out[std::min(35, int(a / 5))];
      std::ofstream angles(results_file("ten_bubbles_relax_angles.csv"));
      angles << "angle_from_deg,start_angles,end_angles\n";
      for (unsigned int b = 0; b < 36; ++b)
        angles << 5 * b << "," << angle_in[b] << "," << angle_out[b] << "\n";
      std::array<unsigned int, 20> quality_in{}, quality_out{};
      for (unsigned int t = 0; t < input.n_triangles(); ++t)
        ++quality_in[std::min(19, int(20 * triangle_quality(input, t)))];
      for (unsigned int t = 0; t < sim.state().mesh.n_triangles(); ++t)
        ++quality_out[std::min(19, int(20 * triangle_quality(sim.state().mesh, t)))];
      std::ofstream quality(results_file("ten_bubbles_relax_quality.csv"));
      quality << "quality_from,input_triangles,relaxed_triangles\n";
      for (unsigned int b = 0; b < 20; ++b)
        quality << 0.05 * b << "," << quality_in[b] << "," << quality_out[b] << "\n";
    }
    check("ten bubbles relaxing: 60 steps without a stop", stopped.empty() && sim.state().step == 60,
          stopped.empty() ? std::to_string(sim.state().step) + " steps" : stopped);
    check("ten bubbles relaxing: T1 events on the way", t1 >= 10, t1, ">= 10");
    check("ten bubbles relaxing: three films on every border, four borders at every junction",
          counts.borders_other == 0 && counts.junctions_other == 0,
          std::to_string(counts.borders_other) + " borders, " + std::to_string(counts.junctions_other) + " junctions off");
    check("ten bubbles relaxing: air volumes", drift < 1e-10, drift, "< 1e-10");
    check("ten bubbles relaxing: liquid per component", summary.final.mass_drift < 1e-13, summary.final.mass_drift,
          "< 1e-13");
    check("ten bubbles relaxing: no intersecting films", intersecting_triangles(sim.state().mesh).empty(),
          intersecting_triangles(sim.state().mesh).size(), "0");
    check("ten bubbles relaxing: films nearer 120 degrees (mean deviation down by a third)",
          mean_end < 2. / 3 * mean_start, mean_end, "< 2/3 of " + std::to_string(mean_start));
  }

  /// The same scene with twenty bubbles (10k vertices): its input remesh
  /// leaves a few slivers below the Minimum quality that no edit mends;
  /// with Hold slivers they are held instead of crushed (also after the
  /// clearance has moved the others) and the run goes on (it stopped at
  /// step 2), its air volumes and liquid kept, no film through another.
  /// A sliver that a step does not make worse (at step 31: across a film
  /// that narrows to 50 um between two borders, whose zip would pop back)
  /// does not stop it.
  void twenty_bubbles_steps()
  {
    Simulation sim(source_dir + "/prm/ten_bubbles_relax.prm",
                   quiet({"Mesh/Bubble cluster/Number of bubbles=20", "Simulation/End time=0.04", "Images/Interval=0",
                          "Output/Interval=0"}));
    unsigned int held = 0;
    sim.observe_steps([&](const FilmState &state) { held += state.report.slivers_held; });
    RunSummary        summary;
    const std::string stopped = run_to_end(sim, summary);
    std::cout << "  " << sim.state().mesh.n_vertices() << " vertices, steps " << sim.state().step
              << ", vertex steps held at slivers " << held << "\n";
    check("twenty bubbles: 40 steps without a stop", stopped.empty() && sim.state().step == 40,
          stopped.empty() ? std::to_string(sim.state().step) + " steps" : stopped);
    check("twenty bubbles: slivers held", held > 0, held, "> 0");
    check("twenty bubbles: air volumes", summary.final.volume_drift < 1e-10, summary.final.volume_drift, "< 1e-10");
    check("twenty bubbles: liquid per component", summary.final.mass_drift < 1e-13, summary.final.mass_drift, "< 1e-13");
    check("twenty bubbles: no intersecting films", intersecting_triangles(sim.state().mesh).empty(),
          intersecting_triangles(sim.state().mesh).size(), "0");
  }

  /// A vertex on a Plateau border moves in the plane normal to the border
  /// (its normal space has dimension 2: the films' tension may pull it
  /// along the border, but the border is no film and moving it along
  /// itself is a tangential, not a normal, motion); a film vertex along its
  /// normal (1). On the double bubble's ring, five steps without tangential
  /// relaxation: every border vertex's displacement has no component along
  /// the border (the chord between its two border neighbours, found here
  /// from the edges with three films), while the ring does move and its
  /// vertices move in more than one direction of that plane.
  void border_normal_space()
  {
    Simulation sim(source_dir + "/prm/double_bubble_relax.prm",
                   quiet({"Normal motion/Tangential relaxation=0", "Simulation/End time=0.01", "Images/Interval=0"}));
    const SurfaceMesh &mesh = sim.state().mesh;
    std::map<std::pair<unsigned int, unsigned int>, unsigned int> films_on_edge;
    for (const auto &t : mesh.triangles)
      for (unsigned int k = 0; k < 3; ++k)
        ++films_on_edge[std::minmax(t[k], t[(k + 1) % 3])];
    std::vector<std::vector<unsigned int>> neighbours(mesh.n_vertices());
    for (const auto &[edge, films] : films_on_edge)
      if (films >= 3)
        {
          neighbours[edge.first].push_back(edge.second);
          neighbours[edge.second].push_back(edge.first);
        }
    std::vector<unsigned int> border;
    for (unsigned int i = 0; i < mesh.n_vertices(); ++i)
      if (neighbours[i].size() == 2)
        border.push_back(i);
    std::vector<dealii::Point<3>> before = mesh.vertices;
    double along = 0, largest = 0, axial = 0, radial = 0;
    sim.observe_steps([&](const FilmState &s) {
      for (const unsigned int i : border)
        {
          Tangent t = before[neighbours[i][1]] - before[neighbours[i][0]];
          t /= t.norm();
          const Tangent d = s.mesh.vertices[i] - before[i];
          along           = std::max(along, std::abs(d * t) / d.norm());
          largest         = std::max(largest, d.norm());
          // The ring's axis is x: its vertices move both along it and radially.
          axial  = std::max(axial, std::abs(d[0]));
          radial = std::max(radial, std::hypot(d[1], d[2]));
        }
      before = s.mesh.vertices;
    });
    sim.run();
    check("double bubble ring (" + std::to_string(border.size()) +
            " border vertices, 5 steps): displacement along the border, relative",
          border.size() > 20 && largest > 0 && along < 1e-10, along, "< 1e-10");
    check("the ring moves in its normal plane (largest step, axial and radial parts)",
          largest > 1e-7 && axial > 0.1 * largest && radial > 0.1 * largest,
          text(largest) + " m (" + text(axial) + " axial, " + text(radial) + " radial)");
  }

  /// The volume correction is a pressure impulse: a step that must change
  /// a bubble's air volume moves vertex i by (lambda / m_i) P_i grad_i V,
  /// m_i = rho h_i A_i its film mass, so a thin film gives way more than a
  /// thick one (as it would to the air pressure). A bubble at rest with no
  /// tension, 500 nm above its equator and 2000 nm below, told to grow by
  /// 1e-5 of its volume in one step: the only motion is the correction.
  /// Here, from the mesh alone, grad_i V = (1/3) sum of |T| n_T over the
  /// triangles at i and A_i = sum |T| / 3: the displacement is along
  /// grad_i V with one lambda = m_i (d_i . g_i) / |g_i|^2 for all vertices,
  /// the thin half moving 4 x as far as the thick one.
  void volume_correction_weights()
  {
    const std::string              scene = source_dir + "/prm/oscillating_bubble.prm";
    const std::vector<std::string> base  = {"Physics/Surface tension=0", "Mesh/Displacement=0; 0; 0",
                                           "Mesh/Icosphere/Refinement level=3",
                                           "Initial conditions/Thickness=z > 0 ? 500 : 2000", "Images/Interval=0"};
    double V0 = 0;
    {
      Simulation probe(scene, quiet(base));
      V0 = enclosed_volumes(probe.state().mesh)[1];
    }
    auto o = base;
    // The target grows linearly over 10 steps: 1e-5 of the volume in the first.
    o.insert(o.end(), {"Normal motion/Bubble volumes=1: " + number(V0 * (1 + 1e-4)),
                       "Normal motion/Volume change time=1e-4", "Simulation/End time=1e-5"});
    Simulation sim(scene, quiet(o));
    const FilmState &s0   = sim.state();
    const auto       x0   = s0.mesh.vertices;
    const Vector     h0   = s0.thickness;
    const double     rho  = s0.material.density;
    std::vector<Tangent> g(x0.size());
    std::vector<double>  area(x0.size(), 0.);
    for (const auto &t : s0.mesh.triangles)
      {
        const Tangent twice = dealii::cross_product_3d(x0[t[1]] - x0[t[0]], x0[t[2]] - x0[t[0]]);
        for (const unsigned int i : t)
          {
            g[i] += twice / 6;
            area[i] += twice.norm() / 6;
          }
      }
    sim.run();
    const double V1 = enclosed_volumes(sim.state().mesh)[1];
    double       lo = 1e300, hi = -1e300, off = 0;
    std::array<double, 2> give{}, count{}; // thin, thick half
    for (unsigned int i = 0; i < x0.size(); ++i)
      {
        const Tangent d      = sim.state().mesh.vertices[i] - x0[i];
        const double  lambda = rho * h0[i] * area[i] * (d * g[i]) / g[i].norm_square();
        lo                   = std::min(lo, lambda);
        hi                   = std::max(hi, lambda);
        off                  = std::max(off, (d - (d * g[i]) / g[i].norm_square() * g[i]).norm() / d.norm());
        // Per unit of grad_i V / A_i (which varies a little over the mesh).
        const unsigned int half = h0[i] < 1e-6 ? 0 : 1;
        give[half] += d.norm() * area[i] / g[i].norm();
        ++count[half];
      }
    const double ratio = (give[0] / count[0]) / (give[1] / count[1]);
    std::cout << "  air volume grew by " << V1 / V0 - 1 << "; lambda " << lo << " .. " << hi << "\n";
    check("the bubble grew by its target (1e-5)", std::abs((V1 / V0 - 1) / 1e-5 - 1) < 1e-8, V1 / V0 - 1, "1e-5");
    check("displacement along grad V (relative part across it)", off < 1e-6, off, "< 1e-6");
    check("one lambda for all vertices: displacement = (lambda / m_i) grad_i V (spread, relative)",
          (hi - lo) / hi < 1e-6, (hi - lo) / hi, "< 1e-6");
    check("the thin half gives way 4 x as far as the thick one (mean, per unit of grad_i V / A_i)",
          std::abs(ratio - 4) < 1e-6, ratio, "4");
  }

  /// @p steps slides of the mesh by tangential relaxation alone (no motion
  /// of the film), as normal motion applies them; @p observe after each.
  void slide(FilmState &state, double fraction, unsigned int steps, bool remap = true,
             const std::function<void(const FilmState &)> &observe = {})
  {
    const VertexStars stars(state.mesh);
    for (unsigned int k = 0; k < steps; ++k)
      {
        const NormalSpaces spaces(state);
        const auto         d = tangential_relaxation(state, spaces, fraction);
        if (remap)
          move_surface(state, state.mesh.vertices, &d, nullptr, 0, &stars);
        else
          {
            // The slide taken as a motion of the film (the defect this
            // guards): h scaled by the slid areas, not re-sampled.
            auto x = state.mesh.vertices;
            for (unsigned int i = 0; i < x.size(); ++i)
              x[i] += d[i];
            move_surface(state, x);
          }
        if (observe)
          observe(state);
      }
  }

  double relative_spread(const Vector &h)
  {
    const auto [lo, hi] = std::minmax_element(h.begin(), h.end());
    return (*hi - *lo) / *lo;
  }

  /// Tangential relaxation moves the mesh along the film, not the film:
  /// the thickness is re-sampled, never stretched. A uniform h stays
  /// uniform under any relaxation, on a flat film, a sphere and three
  /// films at a Plateau border (whose vertices slide along it); a linear h
  /// on a flat film stays the same linear function at the slid vertices;
  /// a smooth bump is re-sampled to second order; liquid per component is
  /// exact. Then the same through the stage, as a user runs it: a flat
  /// jiggled film and a bubble at rest keep their thickness.
  void relaxation_slide()
  {
    const double h0 = 500e-9;
    // Jiggled flat rectangle (irregular triangles for relaxation to even out).
    std::mt19937 random(5);
    std::uniform_real_distribution<double> u(-0.35, 0.35);
    const unsigned int n = 16;
    SurfaceMesh flat = rectangle({0, 0, 0}, Tangent{{0.1, 0, 0}}, Tangent{{0, 0.1, 0}}, n, n, {{1, 1, 1, 1}});
    for (unsigned int j = 1; j < n; ++j)
      for (unsigned int i = 1; i < n; ++i)
        {
          flat.vertices[j * (n + 1) + i][0] += u(random) * 0.1 / n;
          flat.vertices[j * (n + 1) + i][1] += u(random) * 0.1 / n;
        }
    SurfaceMesh sphere = icosphere({0, 0, 0}, 0.02, 8);
    for (auto &x : sphere.vertices)
      {
        for (unsigned int d = 0; d < 3; ++d)
          x[d] += u(random) * 0.02 / 40;
        x = dealii::Point<3>(0.02 * (x / x.norm()));
      }
    SurfaceMesh fan = film_fan({0, 0, 0}, Tangent{{0, 0, 0.05}}, {0, 2.0, 4.2}, 0.04, 8, 10);
    for (auto &x : fan.vertices)
      if (x[2] > 1e-9 && x[2] < 0.05 - 1e-9)
        x[2] += u(random) * 0.05 / 25; // border and films: uneven spacing along the border
    validate_and_orient(flat, "jiggled square");
    validate_and_orient(sphere, "jiggled sphere");
    validate_and_orient(fan, "three films");
    for (const auto &[name, mesh] : std::vector<std::pair<std::string, const SurfaceMesh *>>{
           {"flat film", &flat}, {"sphere", &sphere}, {"three films at a border", &fan}})
      for (const double fraction : {0.05, 0.5, 1.0})
        {
          FilmState state = film_at_rest(*mesh, [&](const dealii::Point<3> &) { return h0; });
          // A uniform flow on the flat film: the slid mesh samples the same.
          const Tangent u0{{0.01, -0.02, 0}};
          if (mesh == &flat)
            state.velocity.assign(flat.n_triangles(), u0);
          double    moved = 0;
          const auto start = state.mesh.vertices;
          slide(state, fraction, 200);
          if (mesh == &flat)
            {
              double du = 0;
              for (const auto &v : state.velocity)
                du = std::max(du, (v - u0).norm() / u0.norm());
              check("flat film, uniform velocity, relaxation " + text(fraction) + ": largest relative change", du <= 1e-12,
                    du, "<= 1e-12");
            }
          for (unsigned int i = 0; i < start.size(); ++i)
            moved = std::max(moved, (state.mesh.vertices[i] - start[i]).norm());
          check(name + ", uniform h, relaxation " + text(fraction) + ", 200 slides (vertices moved up to " +
                  text(moved * 1e3) + " mm): relative spread of h",
                relative_spread(state.thickness) <= 1e-12 && moved > 1e-4, relative_spread(state.thickness),
                "<= 1e-12 (before the fix: 439.7..541.0 nm on the flat film at 0.05)");
        }

    // Linear h on the flat film, and a smooth bump: the re-sampled field
    // against the exact one at the slid vertices, with the remap and
    // without it (h left at the values of where the vertices were).
    const auto linear = [&](const dealii::Point<3> &x) { return h0 * (1 + 2 * x[0] + 3 * x[1]); };
    const auto bump   = [&](const dealii::Point<3> &x) {
      return h0 * (1 + 0.5 * std::exp(-((x[0] - 0.05) * (x[0] - 0.05) + (x[1] - 0.05) * (x[1] - 0.05)) / 4e-4));
    };
    const auto error = [](const FilmState &s, const std::function<double(const dealii::Point<3> &)> &f) {
      double e = 0;
      for (unsigned int i = 0; i < s.mesh.n_vertices(); ++i)
        e = std::max(e, std::abs(s.thickness[i] - f(s.mesh.vertices[i])) / f(s.mesh.vertices[i]));
      return e;
    };
    for (const bool remap : {true, false})
      {
        FilmState state = film_at_rest(flat, linear);
        double    worst = 0;
        slide(state, 0.5, 200, remap, [&](const FilmState &s) { worst = std::max(worst, error(s, linear)); });
        if (remap)
          check("flat film, linear h, relaxation 0.5, 200 slides: max relative error at the slid vertices", worst <= 1e-13,
                worst, "<= 1e-13 (P1 re-sampling of a linear field is exact; measured 3e-14)");
        else
          check("the same taken as a stretch of the film (no re-sampling) is caught", worst > 1e-3, worst,
                "> 1e-3");
      }
    {
      // The bump on meshes of 16, 32, 64 cells per side, each slid 20 times
      // with relaxation 0.5: the re-sampling error falls at second order.
      std::vector<double> cells, errors;
      for (const unsigned int m : {16u, 32u, 64u})
        {
          SurfaceMesh mesh = rectangle({0, 0, 0}, Tangent{{0.1, 0, 0}}, Tangent{{0, 0.1, 0}}, m, m, {{1, 1, 1, 1}});
          std::mt19937 r(7);
          for (unsigned int j = 1; j < m; ++j)
            for (unsigned int i = 1; i < m; ++i)
              {
                mesh.vertices[j * (m + 1) + i][0] += u(r) * 0.1 / m;
                mesh.vertices[j * (m + 1) + i][1] += u(r) * 0.1 / m;
              }
          validate_and_orient(mesh, "jiggled square");
          FilmState state = film_at_rest(mesh, bump);
          const double mass0 = state.fem->lumped_mass() * state.thickness;
          double       worst = 0, mass = 0;
          slide(state, 0.5, 20, true, [&](const FilmState &s) {
            worst = std::max(worst, error(s, bump));
            mass  = std::max(mass, std::abs(s.fem->lumped_mass() * s.thickness - mass0) / mass0);
          });
          cells.push_back(m);
          errors.push_back(worst);
          check("bump, " + std::to_string(m) + "^2 cells: liquid after every slide", mass <= 1e-13, mass, "<= 1e-13 (round-off)");
        }
      const auto p = convergence_table("Thickness re-sampled by 20 slides (relaxation 0.5) of a Gaussian bump, "
                                       "jiggled square",
                                       "motion_relaxation_remap.csv", "cells", cells, errors);
      check("bump re-sampled at second order (order on the finest pair)", p.back() > 1.7, p.back(), "> 1.7");
    }

    // Through the stage, as a user runs it: the flat jiggled film written
    // as an OBJ (its boundary is the wire) at rest, normal motion with
    // relaxation; and a bubble at rest, with relaxation and without.
    const std::string obj = results_file("relaxation_flat.obj");
    {
      std::ofstream out(obj);
      out.precision(17);
      for (const auto &x : flat.vertices)
        out << "v " << x[0] << " " << x[1] << " " << x[2] << "\n";
      for (const auto &t : flat.triangles)
        out << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
    }
    const auto thickness_range = [&](const std::string &scene, std::vector<std::string> o) {
      o.push_back("Images/Interval=0");
      Simulation sim(scene, quiet(o));
      sim.run();
      const auto [lo, hi] = std::minmax_element(sim.state().thickness.begin(), sim.state().thickness.end());
      return std::pair<double, double>(*lo * 1e9, *hi * 1e9);
    };
    const std::vector<std::string> flat_scene = {
      "Mesh/Source=file", "Mesh/File/File name=" + obj, "Mesh/Displacement=0; 0; 0", "Initial conditions/Thickness=500",
      "Simulation/Stages=normal motion",
      "Physics/Gravity=0, 0, 0",
      "Simulation/Time step=1e-4", "Simulation/End time=0.02", "Normal motion/Tangential relaxation=0.05"};
    const auto [flat_lo, flat_hi] = thickness_range(source_dir + "/prm/oscillating_bubble.prm", flat_scene);
    check("stage: jiggled flat film at rest, relaxation 0.05, 200 steps: h range [nm] " + text(flat_lo) + ".." +
            text(flat_hi),
          std::abs(flat_lo - 500) < 5e-10 && std::abs(flat_hi - 500) < 5e-10, flat_hi - flat_lo,
          "500..500 to 1e-12 (before: 439.7..541.0)");
    std::vector<std::pair<double, double>> bubble;
    for (const std::string fraction : {"0", "0.05"})
      bubble.push_back(thickness_range(source_dir + "/prm/oscillating_bubble.prm",
                                       {"Mesh/Displacement=0; 0; 0", "Initial conditions/Thickness=500",
                                        "Mesh/Icosphere/Refinement level=3",
                                        "Simulation/End time=0.002", "Normal motion/Tangential relaxation=" + fraction}));
    check("stage: bubble at rest (level 3, 200 steps), h range with relaxation 0.05 [" + text(bubble[1].first) + ", " +
            text(bubble[1].second) + "] nm against 0 [" + text(bubble[0].first) + ", " + text(bubble[0].second) + "]",
          std::abs(bubble[1].first - bubble[0].first) < 0.05 && std::abs(bubble[1].second - bubble[0].second) < 0.05,
          std::max(std::abs(bubble[1].first - bubble[0].first), std::abs(bubble[1].second - bubble[0].second)),
          "< 0.05 nm apart (before the fix: 474..553)");
  }

  /// Film mass on a fine moving mesh that relaxes (the catenoid, 4.9k
  /// vertices, 400 steps; the relaxation puts each component's liquid back
  /// every step): the drift stays at the round-off of the steps, not of
  /// the sums over the vertices, which random-walked to 2.5e-13 in 1000
  /// steps on 10k vertices when the liquid was summed in double.
  void mass_round_off()
  {
    Simulation sim(source_dir + "/prm/catenoid.prm",
                   quiet({"Mesh/File/Mesh size factor=0.5", "Simulation/End time=0.8", "Images/Interval=0"}));
    // Summed here independently of the code (extended precision).
    const auto liquid = [](const FilmState &s) {
      long double m = 0;
      for (unsigned int i = 0; i < s.mesh.n_vertices(); ++i)
        m += static_cast<long double>(s.thickness[i]) * s.fem->lumped_mass()[i];
      return m;
    };
    const long double m0    = liquid(sim.state());
    double            drift = 0;
    sim.observe_steps([&](const FilmState &s) { drift = std::max(drift, double(std::abs(liquid(s) - m0) / m0)); });
    sim.run();
    check("catenoid, " + std::to_string(sim.state().mesh.n_vertices()) + " vertices, relaxation 0.05, " +
            std::to_string(sim.state().step) + " steps: largest relative film mass drift",
          drift <= 1e-14, drift, "<= 1e-14 (measured 2e-15; 4e-14 with the liquid summed in double)");
  }

  /// Linear solver/Method = auto on a moving surface: factored while the
  /// matrix stays, CG with Jacobi once it changes (a factorisation redone
  /// every step cost 13 ms of an 18 ms flow step on the authors' moving
  /// 10bubbles, lamella-foam-benchmark); the solutions agree with the
  /// direct solver's to the CG tolerance, alone and in a moving run.
  void auto_solver()
  {
    SurfaceMesh mesh = icosphere({0, 0, 0}, 0.02, 8);
    SurfaceFEM  fem(mesh);
    dealii::SparseMatrix<double> A(fem.sparsity_pattern());
    A.copy_from(fem.mass_matrix());
    A.add(1e-6, fem.stiffness_matrix());
    Vector b(fem.n_dofs()), x(fem.n_dofs()), y(fem.n_dofs());
    for (unsigned int i = 0; i < b.size(); ++i)
      b[i] = std::cos(3 * mesh.vertices[i][0] / 0.02) * fem.lumped_mass()[i];
    SPDSolver solver;
    LinearSolverSettings settings; // Method = auto
    solver.initialize(A, settings);
    const std::string first = solver.method();
    solver.solve(b, x);
    A.add(1e-7, fem.stiffness_matrix()); // the values changed, as on a moving surface
    solver.initialize(A, settings);
    const std::string second = solver.method();
    solver.solve(b, y);
    SPDSolver exact;
    settings.method = "direct";
    exact.initialize(A, settings);
    Vector z(fem.n_dofs());
    exact.solve(b, z);
    z -= y;
    check("auto: 'direct' while the matrix stays, then 'cg' (" + first + ", " + second + ")",
          first == "direct" && second == "cg", first + " then " + second);
    check("auto: the CG solution against the direct one (relative)", z.linfty_norm() <= 1e-8 * y.linfty_norm(),
          z.linfty_norm() / y.linfty_norm(), "<= 1e-8");

    // A moving run (the deforming sphere, flow + motion, level 3, 50 steps).
    std::vector<Vector> h;
    for (const std::string method : {"auto", "direct"})
      {
        Simulation sim(source_dir + "/prm/deforming_sphere.prm",
                       quiet({"Mesh/Icosphere/Refinement level=3", "Simulation/End time=0.1", "Images/Interval=0",
                              "Linear solver/Method=" + method}));
        sim.run();
        h.push_back(sim.state().thickness);
      }
    Vector d = h[0];
    d -= h[1];
    check("deforming sphere, 50 steps: thickness with auto against direct (relative)",
          d.linfty_norm() <= 1e-8 * h[1].linfty_norm(), d.linfty_norm() / h[1].linfty_norm(), "<= 1e-8");

    // With remeshing every remesh builds the flow anew: auto is CG from the
    // start there (a factorisation per remesh was 200 of 670 ms a step on
    // giantBubble); the swirl remeshed every step, level 4, 5 steps.
    std::vector<Vector> remeshed;
    unsigned int        fewest = std::numeric_limits<unsigned int>::max();
    for (const std::string method : {"auto", "direct"})
      {
        Simulation sim(source_dir + "/prm/sphere_swirl.prm",
                       quiet({"Mesh/Icosphere/Refinement level=4", "Simulation/Stages=remesh, film flow",
                              "Simulation/End time=0.05", "Images/Interval=0", "Linear solver/Method=" + method}));
        if (method == "auto")
          sim.observe_steps([&](const FilmState &state) { fewest = std::min(fewest, state.report.solver_iterations); });
        sim.run();
        remeshed.push_back(sim.state().thickness);
      }
    check("swirl remeshed every step: auto solves by CG at every step", fewest > 1, fewest, "> 1 iteration");
    Vector r = remeshed[0];
    r -= remeshed[1];
    check("swirl remeshed every step: thickness with auto against direct (relative)",
          r.linfty_norm() <= 1e-8 * remeshed[1].linfty_norm(), r.linfty_norm() / remeshed[1].linfty_norm(), "<= 1e-8");
  }

  /// A film whose vertex areas collapse (a bubble deflated to 3e-4 of its
  /// volume in 10 ms) thickens beyond the blow-up detector's range: the
  /// diagnosis names the vertex's lumped area, its triangles' shape
  /// quality and the normal speed there, not only the thickness.
  void collapse_diagnosis()
  {
    std::string diagnosis;
    try
      {
        Simulation sim(source_dir + "/prm/oscillating_bubble.prm",
                       quiet({"Mesh/Displacement=0; 0; 0", "Initial conditions/Thickness=500",
                              "Mesh/Icosphere/Refinement level=2", "Normal motion/Integrator=semi-implicit",
                              "Normal motion/Bubble volumes=1: 1e-8", "Normal motion/Volume change time=0.01",
                              "Simulation/End time=0.02", "Images/Interval=0"}));
        sim.run();
      }
    catch (const NumericalBreakdown &e)
      {
        diagnosis = e.what();
      }
    std::cout << "  " << diagnosis << "\n";
    const bool named = diagnosis.find("thickness left its physical range") != std::string::npos &&
                       diagnosis.find("lumped area") != std::string::npos &&
                       diagnosis.find("shape quality of its triangles") != std::string::npos &&
                       diagnosis.find("normal speed") != std::string::npos;
    check("a collapsing film's blow-up names the vertex's area, its triangles' quality and its speed", named,
          named ? "named" : "missing: '" + diagnosis + "'");
  }

  /// The film's weight: a free bubble falls at g (tension and air pressure
  /// exert no net force on it); with Normal motion/Weight = false it stays.
  void weight()
  {
    for (const bool on : {true, false})
      {
        Simulation sim(source_dir + "/prm/oscillating_bubble.prm",
                       quiet({"Physics/Gravity=0, 0, -9.81", "Normal motion/Weight=" + std::string(on ? "true" : "false"),
                              "Mesh/Displacement=0; 0; 0", "Initial conditions/Thickness=500",
                              "Mesh/Icosphere/Refinement level=4",
                              "Simulation/End time=0.002", "Images/Interval=0"}));
        // The enclosed air's centroid: vertices move along their normals
        // only, so the vertices' own centroid is no measure of the fall.
        const auto centroid_z = [](const FilmState &s) {
          double z = 0, volume = 0;
          for (const auto &t : s.mesh.triangles)
            {
              const auto  &a = s.mesh.vertices[t[0]], &b = s.mesh.vertices[t[1]], &c = s.mesh.vertices[t[2]];
              const double v = dealii::cross_product_3d(b - dealii::Point<3>(), c - dealii::Point<3>()) *
                               (a - dealii::Point<3>()) / 6;
              z += v * (a[2] + b[2] + c[2]) / 4;
              volume += v;
            }
          return z / volume;
        };
        const double z0 = centroid_z(sim.state());
        sim.run();
        const double t = sim.state().time, fall = z0 - centroid_z(sim.state()), exact = on ? 0.5 * 9.81 * t * t : 0;
        // Symplectic Euler: the fall after n steps is g dt^2 n(n+1)/2.
        const double n = std::round(t / sim.time_step()), discrete = on ? 9.81 * std::pow(sim.time_step(), 2) * n * (n + 1) / 2 : 0;
        check(std::string("Weight = ") + (on ? "true: falls g dt^2 n(n+1)/2 (0.5 g t^2 = " + number(exact) + " m)" : "false: stays"),
              std::abs(fall - discrete) < 5e-3 * std::max(discrete, 1e-8), fall,
              number(discrete) + " m +- 0.5 % (normal-only vertex motion translates a polyhedron to O(h^2): "
                                 "0.64 % off on level 3, 0.16 % on level 4)");
      }
  }
} // namespace

int main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, dealii::numbers::invalid_unsigned_int);
  return run_cases(argc, argv, {{"catenoid", catenoid}, {"oscillation", oscillation},
                                {"stability_limit", stability_limit}, {"volume_and_mass", volume_and_mass},
                                {"stability_map", stability_map}, {"double_bubble", double_bubble},
                                {"border_normal_space", border_normal_space},
                                {"volume_correction_weights", volume_correction_weights}, {"weight", weight},
                                {"relaxation_slide", relaxation_slide}, {"collapse_diagnosis", collapse_diagnosis},
                                {"mass_round_off", mass_round_off}, {"auto_solver", auto_solver},
                                {"double_bubble_merge", double_bubble_merge},
                                {"remeshed_equilibria", remeshed_equilibria},
                                {"four_bubbles_border_collapse", four_bubbles_border_collapse},
                                {"ten_bubbles_clearance", ten_bubbles_clearance},
                                {"ten_bubbles_when_needed", ten_bubbles_when_needed},
                                {"ten_bubbles_relax", ten_bubbles_relax},
                                {"twenty_bubbles_steps", twenty_bubbles_steps}});
}
