// Verification on foams (non-manifold films): semi-Lagrangian traces
// branching at Plateau borders (paper eq. 29) against cases with exact
// answers, film mass per connected component over long runs, draining
// through a border to the exponential profile, and filling from a junction.

#include <deal.II/base/mpi.h>

#include <lamella/advection/semi_lagrangian.h>
#include <lamella/app/simulation.h>
#include <lamella/base/errors.h>
#include <lamella/mesh/generators.h>
#include <lamella/mesh/junction_graph.h>
#include <lamella/physics/film_forces.h>

#include "test_support.h"

#include <algorithm>
#include <array>
#include <cmath>

using namespace lamella;
using namespace lamella::testing;

namespace
{
  const std::string source_dir = LAMELLA_SOURCE_DIR;
  const double      width      = 0.1;

  /// Three 10 cm films at a vertical border along z, 120 degrees apart;
  /// film k points along (cos a_k, sin a_k, 0), a_k = 2 pi k / 3.
  struct Fan
  {
    SurfaceMesh                 mesh;
    std::unique_ptr<SurfaceFEM> fem;
    std::vector<unsigned int>   film; ///< per triangle
    std::vector<Tangent>        out;  ///< per film: the direction away from the border

    /// @p alternate: the rows of squares along the border alternately half
    /// and one and a half cells high (border edges of unequal lengths).
    explicit Fan(unsigned int n, bool alternate = false)
    {
      const std::vector<double> angles = {0, 2 * M_PI / 3, 4 * M_PI / 3};
      mesh = film_fan({0, 0, 0}, Tangent{{0, 0, width}}, angles, width, n, n);
      if (alternate)
        for (auto &x : mesh.vertices)
          {
            const long j = std::lround(x[2] / width * n);
            x[2]         = width / n * (j % 2 ? j - 0.5 : j);
          }
      validate_and_orient(mesh, "fan");
      fem  = std::make_unique<SurfaceFEM>(mesh);
      film = fem->junctions()->film_of_triangle;
      for (const double a : angles)
        out.push_back(Tangent{{std::cos(a), std::sin(a), 0}});
    }

    /// Distance of a point from the border.
    static double distance(const dealii::Point<3> &p) { return std::hypot(p[0], p[1]); }

    /// The film a vertex lies in (-1 on the border).
    int film_of_vertex(unsigned int v) const
    {
      const auto &p = mesh.vertices[v];
      if (distance(p) < 1e-12)
        return -1;
      for (unsigned int k = 0; k < 3; ++k)
        if (std::abs(p[0] * out[k][1] - p[1] * out[k][0]) < 1e-12 && p[0] * out[k][0] + p[1] * out[k][1] > 0)
          return k;
      return -1;
    }

    /// P0 velocity: speed s_k away from the border in film k (negative:
    /// towards it), plus @p along the border.
    std::vector<Tangent> velocity(const std::array<double, 3> &speed, double along = 0) const
    {
      std::vector<Tangent> u(mesh.n_triangles());
      for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
        u[t] = speed[film[t]] * out[film[t]] + Tangent{{0, 0, along}};
      return u;
    }

    /// Liquid volume of film k: the P1 field integrated over its triangles.
    double film_volume(const Vector &h, unsigned int k) const
    {
      double sum = 0;
      for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
        if (film[t] == k)
          {
            const auto &v = mesh.triangles[t];
            sum += fem->cell_areas()[t] * (h[v[0]] + h[v[1]] + h[v[2]]) / 3;
          }
      return sum;
    }
  };

  /// A constant stays constant through junctions, for scalars and (on a
  /// field that is constant in each film) for vectors: each trace's path
  /// weights sum to one.
  void junction_constant()
  {
    const Fan   fan(12);
    // Two films flowing in, one out, and a flow along the border.
    const auto  u  = fan.velocity({{-0.02, -0.007, 0.027}}, 0.006);
    const double dt = 0.3;
    for (const auto scheme : {AdvectionScheme::semi_lagrangian, AdvectionScheme::bfecc})
      {
        const std::string       name = scheme == AdvectionScheme::bfecc ? "BFECC" : "semi-Lagrangian";
        SemiLagrangianAdvection advection(*fan.fem);
        advection.prepare(u, dt, scheme);
        Vector ones(fan.fem->n_dofs()), advected;
        ones = 1;
        advection.advect(ones, advected);
        advected.add(-1, ones);
        check(name + ": a constant through junctions stays constant", advected.linfty_norm() < 1e-14,
              advected.linfty_norm(), "< 1e-14");
        const auto &stats = advection.statistics();
        double      worst = 0;
        for (const auto *traces : {&advection.vertex_back_traces(), &advection.cell_back_traces()})
          for (unsigned int i = 0; i + 1 < traces->path_begin.size(); ++i)
            if (traces->branched(i))
              {
                double sum = 0;
                for (unsigned int p = traces->path_begin[i]; p < traces->path_begin[i + 1]; ++p)
                  sum += traces->paths[p].weight;
                worst = std::max(worst, std::abs(sum - 1));
              }
        check(name + ": traces branched at the border (" + std::to_string(stats.branched) + "), weights sum to one",
              stats.branched > 0 && worst < 1e-14, worst, "< 1e-14");
      }
  }

  /// A border vertex takes the films flowing into the border by their
  /// share of the flux through the border edges at it, each edge weighted
  /// by its length (the flux through the half-edges next to the vertex).
  /// Border edges alternately 0.5 and 1.5 cells long, the inflow films'
  /// speeds alternating by row (A: U on short rows, 2U on long ones; B the
  /// other way): film A's share at a vertex is (L_b a_b + L_a a_a) / (the
  /// same summed over A and B), 7/12 or 5/12, where equal weights give 1/2.
  /// With h = 1 in A and 4 in B and the traces landing two cells out,
  /// h = 1 + 3 (B's share) at the vertex.
  void junction_border_weights(const Fan &fan, unsigned int n)
  {
    const double cell = width / n, U = 0.01;
    // Row parity of a triangle from its lowest vertex: short rows start at
    // an even multiple of the cell.
    const auto short_row = [&](unsigned int t) {
      double z = 1e300;
      for (const unsigned int v : fan.mesh.triangles[t])
        z = std::min(z, fan.mesh.vertices[v][2]);
      return std::fmod(z / cell + 0.25, 2.) < 0.5;
    };
    const auto speed = [&](unsigned int film, bool is_short) {
      return film == 2 ? 3 * U : ((film == 0) == is_short ? U : 2 * U);
    };
    std::vector<Tangent> u(fan.mesh.n_triangles());
    for (unsigned int t = 0; t < u.size(); ++t)
      u[t] = (fan.film[t] == 2 ? 1. : -1.) * speed(fan.film[t], short_row(t)) * fan.out[fan.film[t]];
    const double dt = 2 * cell / U;
    SemiLagrangianAdvection advection(*fan.fem);
    advection.prepare(u, dt, AdvectionScheme::semi_lagrangian);
    Vector h(fan.fem->n_dofs()), advected;
    for (unsigned int v = 0; v < h.size(); ++v)
      h[v] = fan.film_of_vertex(v) == 0 ? 1 : (fan.film_of_vertex(v) == 1 ? 4 : 0);
    advection.advect(h, advected);

    std::vector<double> z; // the border's vertices, bottom to top
    for (unsigned int v = 0; v < h.size(); ++v)
      if (Fan::distance(fan.mesh.vertices[v]) < 1e-12)
        z.push_back(fan.mesh.vertices[v][2]);
    std::sort(z.begin(), z.end());
    double       worst = 0, spread = 0;
    unsigned int count = 0;
    for (unsigned int v = 0; v < h.size(); ++v)
      {
        const auto &p = fan.mesh.vertices[v];
        if (Fan::distance(p) > 1e-12)
          continue;
        const unsigned int j = std::lower_bound(z.begin(), z.end(), p[2] - 1e-12) - z.begin();
        if (j < 2 || j + 2 >= z.size())
          continue; // the wires' corners
        const double below = z[j] - z[j - 1], above = z[j + 1] - z[j];
        const bool   below_short = below < cell;
        std::array<double, 2> flux{};
        for (const unsigned int film : {0u, 1u})
          flux[film] = below * speed(film, below_short) + above * speed(film, !below_short);
        const double expected = (flux[0] * 1 + flux[1] * 4) / (flux[0] + flux[1]);
        worst  = std::max(worst, std::abs(advected[v] - expected));
        spread = std::max(spread, std::abs(expected - 2.5));
        ++count;
      }
    check("border vertices on unequal border edges (" + std::to_string(count) +
            "): h = A's share + 4 x B's, shares by the length-weighted flux (" + text(2.5 - spread) + " or " +
            text(2.5 + spread) + "; 2.5 with equal weights)",
          count > 0 && spread > 0.2 && worst < 1e-12, worst, "< 1e-12");
  }

  /// Two films flowing into the border (speeds 2U and U), one out of it
  /// (3U): a back-trace from the outflow film that crosses the border
  /// splits 2/3 : 1/3 (eq. 29), so a vertex there takes 2/3 h_A + 1/3 h_B,
  /// and a triangle the flux-weighted mean of the two inflow vectors,
  /// rotated into its own plane: 5/3 U away from the border.
  void junction_split()
  {
    const unsigned int n = 10;
    const Fan          fan(n);
    const double       U = 0.01, cell = width / n;
    const auto         u  = fan.velocity({{-2 * U, -U, 3 * U}});
    const double       dt = 2.5 * cell / (3 * U);
    SemiLagrangianAdvection advection(*fan.fem);
    advection.prepare(u, dt, AdvectionScheme::semi_lagrangian);

    Vector h(fan.fem->n_dofs());
    for (unsigned int v = 0; v < h.size(); ++v)
      h[v] = fan.film_of_vertex(v) == 0 ? 1 : (fan.film_of_vertex(v) == 1 ? 4 : 0);
    Vector advected;
    advection.advect(h, advected);
    double       worst = 0;
    unsigned int count = 0;
    for (unsigned int v = 0; v < h.size(); ++v)
      {
        const auto &p = fan.mesh.vertices[v];
        // One cell out in the outflow film, away from the wires: the trace
        // lands 1.5 cells into both inflow films, where h is constant.
        if (fan.film_of_vertex(v) == 2 && std::abs(Fan::distance(p) - cell) < 1e-9 && p[2] > 1.5 * cell &&
            p[2] < width - 1.5 * cell)
          {
            worst = std::max(worst, std::abs(advected[v] - 2));
            ++count;
          }
      }
    check("outflow film, one cell from the border: h = 2/3 h_A + 1/3 h_B = 2 (" + std::to_string(count) +
            " vertices)",
          count > 0 && worst < 1e-13, worst, "< 1e-13");

    std::vector<Tangent> advected_u;
    advection.advect(u, advected_u);
    double       vector_error = 0;
    unsigned int branched     = 0;
    for (unsigned int t = 0; t < fan.mesh.n_triangles(); ++t)
      if (fan.film[t] == 2 && advection.cell_back_traces().branched(t))
        {
          const auto &v = fan.mesh.triangles[t];
          double      z = 0, r = 0;
          for (const unsigned int i : v)
            {
              z += fan.mesh.vertices[i][2] / 3;
              r += Fan::distance(fan.mesh.vertices[i]) / 3;
            }
          if (z < 1.5 * cell || z > width - 1.5 * cell)
            continue;
          ++branched;
          vector_error = std::max(vector_error, (advected_u[t] - (5. / 3 * U) * fan.out[2]).norm() / U);
        }
    check("outflow film: branched P0 vectors = 5/3 U away from the border, in its plane (" +
            std::to_string(branched) + " triangles)",
          branched > 0 && vector_error < 1e-12, vector_error, "< 1e-12 (relative)");
    junction_border_weights(Fan(n, true), n);
  }

  /// A blob carried by one film into a border where the flow leaves into
  /// two films at speeds U/3 and 2U/3: it crosses into both, and each
  /// takes the share of its speed, 1/3 and 2/3 of the blob's liquid.
  void junction_blob()
  {
    const unsigned int n = 60;
    const Fan          fan(n);
    const double       U = 0.01;
    const auto         u  = fan.velocity({{-U, U / 3, 2 * U / 3}});
    const double       dt = (width / n) / U;
    SemiLagrangianAdvection advection(*fan.fem);
    advection.prepare(u, dt, AdvectionScheme::bfecc);

    Vector h(fan.fem->n_dofs());
    for (unsigned int v = 0; v < h.size(); ++v)
      if (fan.film_of_vertex(v) == 0)
        {
          const auto  &p = fan.mesh.vertices[v];
          const double s = (Fan::distance(p) - 0.3 * width) / (0.15 * width);
          h[v]           = s * s < 1 ? std::pow(std::cos(0.5 * M_PI * s), 2) : 0;
        }
    const double blob = fan.film_volume(h, 0);
    // Until the blob has left film A: its far edge at 0.45 width, plus two cells.
    const unsigned int steps = std::ceil((0.45 * width + 2 * width / n) / (U * dt));
    Vector             next;
    for (unsigned int k = 0; k < steps; ++k)
      {
        advection.advect(h, next);
        h.swap(next);
      }
    const double a = fan.film_volume(h, 0) / blob, b = fan.film_volume(h, 1) / blob,
                 c = fan.film_volume(h, 2) / blob;
    std::cout << "  after " << steps << " steps: liquid in A " << a << ", B " << b << ", C " << c
              << " of the blob's\n";
    check("the blob has left film A", std::abs(a) < 0.01, a, "< 1 %");
    check("film B (speed U/3) takes 1/3 of the blob", std::abs(b - 1. / 3) < 0.02, b, "1/3 +- 0.02");
    check("film C (speed 2U/3) takes 2/3 of the blob", std::abs(c - 2. / 3) < 0.02, c, "2/3 +- 0.02");
  }

  /// Film mass per connected component over 1000 steps on the cluster and
  /// the three-film frame. The coupled scheme conserves mass by its form
  /// and puts back its round-off every step, so asserted is that put-back,
  /// before it is applied (test_flow.mass runs it switched off); the split
  /// scheme's correction (of semi-Lagrangian h, not conservative) is
  /// bounded per step.
  void foam_mass()
  {
    const std::string cluster = source_dir + "/prm/bubble_cluster.prm";
    const std::string films   = source_dir + "/prm/three_films.prm";
    const auto        run     = [](const std::string &scene, const std::vector<std::string> &o) {
      Simulation sim(scene, quiet(o));
      return run_watching_mass(sim);
    };
    const auto coupled_checks = [](const std::string &name, const MassRecord &m) {
      check(name + ", coupled: largest mass put-back of a step, before it is applied", m.steps == 1000 &&
              m.fixup < 1e-13, m.fixup, "< 1e-13 (round-off)");
      check(name + ", coupled: relative mass drift (worst component) over 1000 steps", m.drift <= 1e-13, m.drift,
            "<= 1e-13");
    };
    const auto split_checks = [](const std::string &name, const MassRecord &m) {
      // (Round-off here too: the draining flow barely moves the traces.)
      check(name + ", split: largest correction of a step (the advection's mass error)", m.steps == 1000 &&
              m.fixup < 1e-12, m.fixup, "< 1e-12");
      check(name + ", split + correction: relative mass drift over 1000 steps", m.drift <= 1e-12, m.drift, "<= 1e-12");
    };
    const std::vector<std::string> coarse = {"Mesh/Bubble cluster/Mesh size=0.008"};
    auto coupled = coarse;
    coupled.insert(coupled.end(), {"Simulation/Time step=0.003", "Simulation/End time=3"});
    coupled_checks("cluster", run(cluster, coupled));
    auto split = coarse;
    // The split scheme's explicit wave step needs c dt below the smallest
    // triangles: a slower wave (sigma_f = 10 N/m) for a usable dt.
    split.insert(split.end(), {"Film flow/Scheme=split", "Physics/Flow tension=10", "Simulation/Time step=0.0005",
                               "Simulation/End time=0.5"});
    split_checks("cluster", run(cluster, split));
    coupled_checks("three films",
                   run(films, {"Mesh/Global refinements=1", "Simulation/Time step=0.003", "Simulation/End time=3"}));
    split_checks("three films", run(films, {"Mesh/Global refinements=1", "Film flow/Scheme=split",
                                            "Physics/Flow tension=10", "Simulation/Time step=0.0005",
                                            "Simulation/End time=0.5"}));
  }

  /// Three films of different sizes at one border drain to one profile
  /// h0 exp(-z/l) (l = c^2/g): the scene's frame displaced so that film 0
  /// is a 10 x 10 cm square, film 1 a 5 x 10 cm rectangle and film 2 a
  /// trapezoid 10 cm wide at the bottom and 4 cm at the top. Alone, each
  /// film would drain from the uniform start to its own h0 (the trapezoid,
  /// wide where the liquid collects, to a smaller one); sharing the border
  /// they share h0, so liquid must cross it: the trapezoid gains 13 % of its
  /// liquid and the others lose 6 %. Asserted at second order in the mesh
  /// size (8^2 .. 64^2 squares per film): each film's profile; and each
  /// film's liquid against the exact share, from the widths alone. (Drag
  /// 15/s: the slowest mode, liquid moving across the films, decays at
  /// gamma/2; at 40/s it is overdamped and 2 % of the exchange is left.)
  void three_films_equilibrium()
  {
    const std::string films = source_dir + "/prm/three_films.prm";
    // Film k: width W_k (1 - a_k z/L), 0 <= z <= L; film 0 along +y, 1 at
    // x < 0, 2 at x > 0 (which film a point is in, from its side).
    const double                L = 0.1, g = 9.81, H = 500e-9;
    const std::array<double, 3> W = {{0.1, 0.05, 0.1}}, a = {{0, 0, 0.6}};
    // The frame's films scaled away from the border: film 1 by 1/2, film 2
    // by 1 - 0.6 z/L (the same expression for x and y, @ the coordinate).
    const std::string           shape = "x < -1e-9 ? -0.5*@ : (x > 1e-9 ? -6*z*@ : 0)";
    const auto with = [&](const std::string &v) {
      std::string e = shape;
      for (std::size_t p; (p = e.find('@')) != std::string::npos;)
        e.replace(p, 1, v);
      return e;
    };
    const std::string displacement = "Mesh/Displacement=" + with("x") + "; " + with("y") + "; 0";
    const auto film_of = [](const dealii::Point<3> &centroid) {
      return centroid[0] < -1e-9 ? 1 : (centroid[0] > 1e-9 ? 2 : 0);
    };

    // The exact equilibrium: h0 from the total liquid H sum_k A_k, film k's
    // liquid h0 E_k, with A_k = int w_k dz and E_k = int w_k exp(-z/l) dz.
    double c2 = 0;
    {
      Simulation probe(films, quiet({"Mesh/Global refinements=0", "Simulation/End time=0.005"}));
      c2 = probe.state().material.wave_speed_squared();
    }
    const double l = c2 / g, q = std::exp(-L / l);
    std::array<double, 3> A{}, E{};
    double                sum_A = 0, sum_E = 0;
    for (unsigned int k = 0; k < 3; ++k)
      {
        A[k] = W[k] * L * (1 - a[k] / 2);
        E[k] = W[k] * (l * (1 - q) - (a[k] / L) * (l * l - l * (L + l) * q));
        sum_A += A[k];
        sum_E += E[k];
      }
    const double          h0 = H * sum_A / sum_E;
    std::array<double, 3> exact_gain{};
    for (unsigned int k = 0; k < 3; ++k)
      exact_gain[k] = h0 * E[k] / (H * A[k]) - 1;
    std::cout << "  exact: h0 = " << 1e9 * h0 << " nm; liquid gained by film 0, 1, 2: " << exact_gain[0] << ", "
              << exact_gain[1] << ", " << exact_gain[2] << " of its own\n";

    std::vector<double> n, error;
    std::map<std::string, std::vector<double>> per_film;
    for (const unsigned int r : {0u, 1u, 2u, 3u})
      {
        Simulation sim(films, quiet({"Mesh/Global refinements=" + std::to_string(r), displacement,
                                     "Analytic solution/Thickness=" + number(1e9 * h0) + "*exp(-z/" + number(l) + ")",
                                     "Film flow/Damping rate=15", "Simulation/End time=2",
                                     "Simulation/Time step=0.005"}));
        const RunSummary s = sim.run();
        n.push_back(8 << r);
        error.push_back(s.final.l2_error_nm);
        // Film by film: the RMS error and the liquid.
        const auto           &state = sim.state();
        std::array<double, 3> sum{}, area{}, liquid{};
        for (unsigned int t = 0; t < state.mesh.n_triangles(); ++t)
          {
            const auto  &v = state.mesh.triangles[t];
            const auto  &x = state.mesh.vertices;
            const int    k = film_of(dealii::Point<3>((x[v[0]] + x[v[1]] + x[v[2]]) / 3.));
            const double at = state.fem->cell_areas()[t];
            for (const unsigned int i : v)
              {
                const double d = state.thickness[i] - h0 * std::exp(-x[i][2] / l);
                sum[k] += at / 3 * d * d;
                area[k] += at / 3;
                liquid[k] += at / 3 * state.thickness[i];
              }
          }
        for (unsigned int k = 0; k < 3; ++k)
          {
            const std::string film = "film_" + std::to_string(k);
            per_film[film + "_nm"].push_back(1e9 * std::sqrt(sum[k] / area[k]));
            per_film[film + "_area_error"].push_back(area[k] / A[k] - 1);
            // The error in the liquid gained, relative to the exact gain.
            per_film[film + "_gain_error"].push_back((liquid[k] / (H * A[k]) - 1) / exact_gain[k] - 1);
          }
      }
    const auto p = convergence_table("Three films of different sizes at a border draining to h0 exp(-z/l) (l = 3 cm): "
                                     "RMS error [nm], per film the RMS error, the area and the liquid gained "
                                     "(relative to the exact)",
                                     "foam_three_films_equilibrium.csv", "cells_per_side", n, error, per_film);
    check("three films: equilibrium order (16->32)", p[2] >= 1.8, p[2], ">= 1.8");
    check("three films: equilibrium order (32->64)", p[3] >= 1.8, p[3], ">= 1.8");
    for (unsigned int k = 0; k < 3; ++k)
      {
        const std::string film = "film_" + std::to_string(k);
        const auto       &e    = per_film[film + "_nm"];
        const auto        o    = orders(n, e);
        check(film + ": profile order (32->64)", o[3] >= 1.8, o[3], ">= 1.8");
        check(film + ": area as the widths give it", std::abs(per_film[film + "_area_error"][3]) < 1e-12,
              per_film[film + "_area_error"][3], "< 1e-12");
        // (Superconvergent: 2e-4 on 8x8, 1e-6 on 64x64, where the last of
        // the transient is left after 2 s.)
        const auto  &gain  = per_film[film + "_gain_error"];
        const double worst = std::max(std::max(std::abs(gain[0]), std::abs(gain[1])),
                                      std::max(std::abs(gain[2]), std::abs(gain[3])));
        check(film + ": liquid gained through the border (exact " + text(exact_gain[k]) +
                " of its own): error relative to the gain, worst over the meshes",
              worst < 1e-3, worst, "< 1e-3 (1: nothing crossed)");
      }
  }

  /// A thin film between two thicker ones, no gravity: the coupled scheme
  /// fills it from the border, the only way in; liquid is exchanged, none
  /// created, and early on the change in the thin film is confined to
  /// within the distance a thickness wave has travelled from the border.
  void fill_from_junction()
  {
    const std::string films = source_dir + "/prm/three_films.prm";
    const auto        run   = [&](double end) {
      auto sim = std::make_unique<Simulation>(
        films, quiet({"Mesh/Global refinements=2", "Physics/Gravity=0, 0, 0", "Film flow/Damping rate=5",
                      "Initial conditions/Thickness=y > 1e-9 ? 300 : 700", "Analytic solution/Thickness=",
                      "Simulation/Time step=0.001", "Simulation/End time=" + number(end)}));
      sim->run();
      return sim;
    };
    Simulation   start(films, quiet({"Mesh/Global refinements=2", "Initial conditions/Thickness=y > 1e-9 ? 300 : 700",
                                     "Simulation/End time=0.001"}));
    const auto  &s0   = start.state();
    const auto  &film = s0.fem->junctions()->film_of_triangle;
    // Film 0 is the one along +y (the thin one).
    unsigned int thin = 0;
    for (unsigned int t = 0; t < s0.mesh.n_triangles(); ++t)
      if (s0.mesh.vertices[s0.mesh.triangles[t][0]][1] + s0.mesh.vertices[s0.mesh.triangles[t][1]][1] +
            s0.mesh.vertices[s0.mesh.triangles[t][2]][1] >
          1e-6)
        thin = film[t];
    const auto volumes = [&](const FilmState &s) {
      std::array<double, 3> v{};
      for (unsigned int t = 0; t < s.mesh.n_triangles(); ++t)
        {
          const auto &tri = s.mesh.triangles[t];
          v[film[t]] += s.fem->cell_areas()[t] * (s.thickness[tri[0]] + s.thickness[tri[1]] + s.thickness[tri[2]]) / 3;
        }
      return v;
    };
    const auto   before = volumes(s0);
    const double c      = std::sqrt(s0.material.wave_speed_squared());
    const double t_early = 0.03, t_late = 1;
    const auto   early = run(t_early), late = run(t_late);
    const auto   after = volumes(late->state());
    const double gained = after[thin] - before[thin];
    double       lost = 0, total0 = 0, total1 = 0;
    for (unsigned int k = 0; k < 3; ++k)
      {
        if (k != thin)
          lost += before[k] - after[k];
        total0 += before[k];
        total1 += after[k];
      }
    std::cout << "  thin film: " << before[thin] * 1e9 << " -> " << after[thin] * 1e9
              << " (volume, nm m^2); the others lost " << lost * 1e9 << "\n";
    check("the thin film fills (gains > 10 % of its liquid in 1 s)", gained > 0.1 * before[thin], gained / before[thin],
          "> 0.1");
    check("what it gains the thick films lose, nothing created", std::abs(gained - lost) < 1e-12 * total0 &&
            std::abs(total1 - total0) < 1e-13 * total0,
          std::abs(total1 - total0) / total0, "< 1e-13");
    // Early on: the change in the thin film against the distance from the border.
    double near = 0, far = 0;
    for (unsigned int v = 0; v < s0.mesh.n_vertices(); ++v)
      {
        const auto &p = s0.mesh.vertices[v];
        if (!(p[1] > 1e-9))
          continue;
        const double change = std::abs(early->state().thickness[v] - s0.thickness[v]);
        const double d      = std::hypot(p[0], p[1]);
        if (d < c * t_early)
          near = std::max(near, change);
        if (d > 2.5 * c * t_early)
          far = std::max(far, change);
      }
    check("filling starts at the border: change beyond 2.5 c t below 1 % of that within c t", far < 0.01 * near,
          far / near, "< 0.01");
  }

  /// Thickness continuity through the borders of the cluster scene: at
  /// equilibrium each film's flux c^2 grad h - h g_t vanishes, so at a
  /// border the films' conormal fluxes, taken from the P0 gradients of the
  /// triangles on it, must balance. Their net (the jump in the thickness
  /// gradient across the border, in flux form), relative to the gravity
  /// flux there, converges to zero as the cluster is refined.
  void continuity()
  {
    const std::string cluster = source_dir + "/prm/bubble_cluster.prm";
    std::vector<double> n, jump, spread;
    for (const unsigned int r : {0u, 1u, 2u})
      {
        Simulation sim(cluster, quiet({"Mesh/Bubble cluster/Mesh size=0.008", "Mesh/Global refinements=" + std::to_string(r),
                                       "Film flow/Damping rate=20", "Simulation/End time=1",
                                       "Simulation/Time step=0.005"}));
        sim.run();
        const auto &s   = sim.state();
        const auto &fem = *s.fem;
        const double c2 = s.material.wave_speed_squared();
        const Tangent g{{0, 0, -9.81}};
        std::vector<Tangent> grad;
        fem.gradient(s.thickness, grad);
        double net2 = 0, scale2 = 0;
        for (const auto &b : fem.junctions()->border_edges)
          {
            const auto  &x  = s.mesh.vertices;
            const double he = 0.5 * (s.thickness[b.vertices[0]] + s.thickness[b.vertices[1]]);
            Tangent      e  = x[b.vertices[1]] - x[b.vertices[0]];
            e /= e.norm();
            double net = 0, scale = 0;
            for (const unsigned int t : b.triangles)
              {
                const Tangent &normal = fem.cell_normals()[t];
                Tangent        nu     = dealii::cross_product_3d(e, normal); // in-plane, perpendicular to the edge
                const auto    &v      = s.mesh.triangles[t];
                const unsigned int o  = v[0] != b.vertices[0] && v[0] != b.vertices[1] ? v[0] : (v[1] != b.vertices[0] && v[1] != b.vertices[1] ? v[1] : v[2]);
                if (nu * (x[o] - x[b.vertices[0]]) > 0)
                  nu = -nu; // out of the triangle, through the edge
                const Tangent gt = g - (g * normal) * normal;
                net += (c2 * grad[t] - he * gt) * nu;
                scale += std::abs(he * (gt * nu));
              }
            net2 += net * net;
            scale2 += scale * scale;
          }
        n.push_back(1 << r);
        jump.push_back(std::sqrt(net2 / scale2));
        spread.push_back(s.fem->junctions()->border_edges.size());
      }
    const auto p = convergence_table("Cluster at equilibrium: net conormal flux through the borders (RMS over border "
                                     "edges) relative to the gravity flux",
                                     "foam_border_flux_jump.csv", "refinement_factor", n, jump,
                                     {{"border_edges", spread}}, "relative_jump");
    check("gradient jump across the borders converges (order, finest pair)", p.back() > 0.8, p.back(), "> 0.8");
    check("gradient jump below 5 % of the gravity flux on the finest mesh", jump.back() < 0.05, jump.back(), "< 0.05");
  }

  /// Thickness waves (eq. 24) across a border, against exact standing modes
  /// of the three-film frame, with the distance r from the border: the
  /// symmetric mode cos(pi r/W) in every film, and the mode sin(pi r/2W)
  /// with amplitudes (1, -1, 0) in the three films, which needs the
  /// junction's flux balance (the sum of the films' slopes at the border is
  /// zero) to stand. Crank-Nicolson, half a period, second order in space.
  void foam_waves()
  {
    const std::string films = source_dir + "/prm/three_films.prm";
    const std::string r     = "sqrt(x^2+y^2)";
    struct Mode
    {
      std::string name, shape;
      double      k; ///< wave number [1/m]
    };
    const std::vector<Mode> modes = {
      {"symmetric mode cos(pi r/W)", "cos(pi*" + r + "/0.1)", M_PI / 0.1},
      {"mode sin(pi r/2W) x (1, -1, 0)", "sin(pi*" + r + "/0.2)*(y > 1e-9 ? 1 : (x < -1e-9 ? -1 : 0))", M_PI / 0.2}};
    for (const auto &mode : modes)
      {
        std::vector<double> n, error;
        for (const unsigned int refinement : {0u, 1u, 2u})
          {
            const double c    = 1, omega = c * mode.k, half_period = M_PI / omega;
            const unsigned int steps = 100 << refinement;
            Simulation sim(films, quiet({"Simulation/Stages=thickness waves", "Physics/Flow tension=1000",
                                         "Mesh/Global refinements=" + std::to_string(refinement),
                                         "Thickness waves/Integrator=crank nicolson",
                                         "Thickness waves/Mass matrix=consistent",
                                         "Initial conditions/Thickness=500+5*" + mode.shape,
                                         "Analytic solution/Thickness=500+5*" + mode.shape + "*cos(" +
                                           number(omega) + "*t)",
                                         "Simulation/Time step=" + number(half_period / steps),
                                         "Simulation/End time=" + number(half_period)}));
            n.push_back(8 << refinement);
            error.push_back(sim.run().final.l2_error_nm);
          }
        const auto p = convergence_table("Three films, thickness waves, " + mode.name +
                                           ": RMS error after half a period [nm] (amplitude 5 nm)",
                                         "foam_waves_" + std::string(mode.name.substr(0, 4)) + ".csv", "cells_per_side",
                                         n, error);
        check(mode.name + ": order (16->32)", p.back() > 1.8, p.back(), "> 1.8");
        check(mode.name + ": error on 32x32 below 1 % of the amplitude", error.back() < 0.05, error.back(), "< 0.05 nm");
      }
  }

  /// Every linear solver gives the same film on a foam (they solve the
  /// same condensed system).
  void foam_solvers()
  {
    const std::string films = source_dir + "/prm/three_films.prm";
    std::map<std::string, Vector> h;
    for (const std::string method : {"direct", "cg", "amg"})
      {
        Simulation sim(films, quiet({"Mesh/Global refinements=1", "Linear solver/Method=" + method,
                                     "Simulation/End time=0.5"}));
        sim.run();
        h[method] = sim.state().thickness;
      }
    for (const std::string method : {"cg", "amg"})
      {
        Vector d = h[method];
        d -= h["direct"];
        const double relative = d.linfty_norm() / h["direct"].linfty_norm();
        check(method + " matches the direct solve on the three-film foam (100 steps)", relative < 1e-9, relative,
              "< 1e-9");
      }
  }
} // namespace

int main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, dealii::numbers::invalid_unsigned_int);
  return run_cases(argc, argv,
                   {{"junction_constant", junction_constant},
                    {"junction_split", junction_split},
                    {"junction_blob", junction_blob},
                    {"foam_mass", foam_mass},
                    {"three_films_equilibrium", three_films_equilibrium},
                    {"fill_from_junction", fill_from_junction},
                    {"continuity", continuity},
                    {"foam_waves", foam_waves},
                    {"foam_solvers", foam_solvers}});
}
