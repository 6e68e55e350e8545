// Verification of remeshing (issue 17): edits that sample the film instead
// of smearing it, liquid kept per component through thousands of edits,
// Plateau's laws restored on the authors' 10bubbles foam by T1 pops.

#include <deal.II/base/mpi.h>

#include <lamella/mesh/generators.h>
#include <lamella/mesh/junction_graph.h>
#include <lamella/mesh/surface_mesh.h>
#include <lamella/mesh/readers.h>
#include <lamella/mesh/region_labels.h>
#include <lamella/physics/film_forces.h>
#include <lamella/physics/surface_motion.h>
#include <lamella/remesh/intersections.h>
#include <lamella/remesh/local_mesh.h>
#include <lamella/remesh/remesher.h>

#include "film_fixtures.h"
#include "test_support.h"

#include <chrono>
#include <fstream>
#include <map>
#include <random>
#include <set>

using namespace lamella;
using namespace lamella::testing;

namespace
{
  const std::string source_dir = LAMELLA_SOURCE_DIR;

  /// What validate_and_orient() says of @p mesh ("" if it takes it).
  std::string invalidity(const SurfaceMesh &mesh)
  {
    try
      {
        SurfaceMesh copy = mesh;
        validate_and_orient(copy, "remeshed");
        return "";
      }
    catch (const std::exception &e)
      {
        return e.what();
      }
  }

  SurfaceMesh jiggled_square(unsigned int n, unsigned int seed)
  {
    std::mt19937                           random(seed);
    std::uniform_real_distribution<double> u(-0.3, 0.3);
    SurfaceMesh flat = rectangle({0, 0, 0}, Tangent{{0.1, 0, 0}}, Tangent{{0, 0.1, 0}}, n, n, {{1, 1, 1, 1}});
    for (unsigned int j = 1; j < n; ++j)
      for (unsigned int i = 1; i < n; ++i)
        for (unsigned int d = 0; d < 2; ++d)
          flat.vertices[j * (n + 1) + i][d] += u(random) * 0.1 / n;
    validate_and_orient(flat, "jiggled square");
    return flat;
  }

  /// Random splits, collapses and flips on a LocalMesh; returns how many took.
  unsigned int random_edits(LocalMesh &mesh, unsigned int attempts, std::mt19937 &random, double mean_edge)
  {
    unsigned int done = 0;
    for (unsigned int k = 0; k < attempts; ++k)
      {
        std::uniform_int_distribution<unsigned int> pick(0, mesh.n_triangles() - 1);
        const unsigned int                          t = pick(random);
        if (!mesh.alive(t))
          continue;
        const unsigned int e = random() % 3, a = mesh.triangles[t][e], b = mesh.triangles[t][(e + 1) % 3];
        switch (random() % 3)
          {
            case 0:
              done += mesh.split(a, b) != dealii::numbers::invalid_unsigned_int;
              break;
            case 1:
              done += mesh.collapse(a, b, 0.1, 3 * mean_edge);
              break;
            default:
              done += mesh.flip(a, b, 0.9);
          }
      }
    return done;
  }

  /// The edits sample the old P1 field at the new vertices: a linear
  /// thickness on a flat film stays exactly linear (before any liquid
  /// put-back), a uniform velocity uniform, and the result is a valid
  /// labelled mesh.
  void transfer_sampling()
  {
    const auto linear = [](const dealii::Point<3> &p) { return 500e-9 * (1 + 2 * p[0] - 3 * p[1]); };
    FilmState  state  = film_at_rest(jiggled_square(12, 3), linear);
    const Tangent u0{{0.01, -0.02, 0}};
    state.velocity.assign(state.mesh.n_triangles(), u0);
    std::mt19937 random(17);
    LocalMesh    mesh(state);
    const double mean = mean_edge_length(state.mesh);
    const unsigned int done = random_edits(mesh, 6000, random, mean);
    mesh.write(state);
    double error = 0, speed = 0;
    for (unsigned int i = 0; i < state.mesh.n_vertices(); ++i)
      error = std::max(error, std::abs(state.thickness[i] / linear(state.mesh.vertices[i]) - 1));
    for (const auto &u : state.velocity)
      speed = std::max(speed, (u - u0).norm() / u0.norm());
    check("random edits that took (of 6000 attempts)", done > 1500, done, "> 1500");
    check("linear h on a flat film: sampled exactly at the new vertices", error < 1e-13, error, "< 1e-13 relative");
    check("uniform velocity stays uniform", speed < 1e-14, speed, "< 1e-14 relative");
    const std::string problem = invalidity(state.mesh);
    check("the edited mesh is valid (validate_and_orient)", problem.empty(), problem.empty() ? "valid" : problem);
  }

  /// Over 10^4 edits (remeshes at random targets between 0.5 and 1.6 mean
  /// edges, the vertices jiggled in between), each component's liquid is
  /// kept to 1e-13, h stays positive and within the start's range up to
  /// the put-back factors, which stay small (the sampling itself moves
  /// little liquid); a uniform film stays uniform.
  void liquid_through_edits()
  {
    const double h0   = 500e-9;
    const auto   bump = [&](const dealii::Point<3> &p) { return h0 * (1 + 0.5 * std::sin(200 * p[0]) * std::cos(150 * p[2])); };
    // A sphere and three films on a border (a foam's structure, with wires).
    const SurfaceMesh sphere = icosphere({0, 0, 0}, 0.02, 12);
    SurfaceMesh       fan    = film_fan({0, 0, 0}, Tangent{{0, 0, 0.05}}, {0, 2.0, 4.2}, 0.04, 8, 10);
    validate_and_orient(fan, "three films");
    for (const auto &[name, mesh, field] :
         std::vector<std::tuple<std::string, const SurfaceMesh *, bool>>{
           {"sphere, bump", &sphere, true}, {"sphere, uniform", &sphere, false}, {"three films, bump", &fan, true}})
      {
        FilmState state = film_at_rest(*mesh, [&](const dealii::Point<3> &p) { return field ? bump(p) : h0; });
        const double h_min = *std::min_element(state.thickness.begin(), state.thickness.end());
        const double h_max = *std::max_element(state.thickness.begin(), state.thickness.end());
        unsigned int n = 0;
        const auto   start_component = vertex_components(state.mesh, n);
        const auto   start           = component_masses(state, start_component, n);
        std::mt19937 random(23);
        std::uniform_real_distribution<double> target(0.5, 1.6), jiggle(-0.15, 0.15);
        const double   mean = mean_edge_length(state.mesh);
        unsigned int   edits = 0, remeshes = 0;
        double         drift = 0, correction = 0, low = 1, high = 1, spread = 0;
        while (edits < 10000 && remeshes < 200)
          {
            RemeshSettings s;
            s.target_length      = target(random) * mean;
            s.passes             = 1;
            const RemeshReport r = remesh(state, s);
            edits += r.splits + r.collapses + r.flips;
            ++remeshes;
            correction   = std::max(correction, r.liquid_correction);
            unsigned int m = 0;
            const auto   component = vertex_components(state.mesh, m);
            const auto   liquid    = component_masses(state, component, m);
            for (unsigned int c = 0; c < m; ++c)
              drift = std::max(drift, std::abs(liquid[c] / start[c] - 1));
            low    = std::min(low, *std::min_element(state.thickness.begin(), state.thickness.end()) / h_min);
            high   = std::max(high, *std::max_element(state.thickness.begin(), state.thickness.end()) / h_max);
            spread = std::max(spread, (*std::max_element(state.thickness.begin(), state.thickness.end()) -
                                       *std::min_element(state.thickness.begin(), state.thickness.end())) / h0);
            // Jiggle film vertices in their plane between remeshes (a
            // slide, which re-samples), as the motion would.
            const NormalSpaces   spaces(state);
            std::vector<Tangent> slide(state.mesh.n_vertices());
            const double         step = 0.5 * s.target_length;
            for (unsigned int i = 0; i < slide.size(); ++i)
              if (spaces.dimension[i] == 1)
                {
                  const Tangent d{{jiggle(random) * step, jiggle(random) * step, jiggle(random) * step}};
                  slide[i] = d - spaces.project(i, d);
                }
            const auto at = state.mesh.vertices;
            move_surface(state, at, &slide);
          }
        check(name + ": edits made", edits >= 10000, edits, ">= 10^4 (in " + std::to_string(remeshes) + " remeshes)");
        if (mesh == &fan)
          {
            // Straight wires are split, on their input polyline.
            const EdgeIncidence before(*mesh), after(state.mesh);
            double              off = 0;
            unsigned int        on_wires = 0, wires_before = 0;
            for (unsigned int e = 0; e < before.n_edges(); ++e)
              wires_before += before.valence(e) == 1;
            for (unsigned int e = 0; e < after.n_edges(); ++e)
              if (after.valence(e) == 1)
                {
                  ++on_wires;
                  for (const unsigned int v : after.vertices[e])
                    {
                      const dealii::Point<3> &p    = state.mesh.vertices[v];
                      double                  best = 1;
                      for (unsigned int f = 0; f < before.n_edges(); ++f)
                        if (before.valence(f) == 1)
                          {
                            const dealii::Point<3> &a = mesh->vertices[before.vertices[f][0]],
                                                   &b = mesh->vertices[before.vertices[f][1]];
                            const double s = std::clamp((p - a) * (b - a) / (b - a).norm_square(), 0., 1.);
                            best           = std::min(best, p.distance(a + s * (b - a)));
                          }
                      off = std::max(off, best);
                    }
                }
            check(name + ": wire edges split on the straight wires (" + std::to_string(wires_before) + " -> " +
                    std::to_string(on_wires) + "), every wire vertex on the input polyline",
                  on_wires > wires_before && off < 1e-15, off, "< 1e-15 m");
          }
        check(name + ": liquid per component through every edit", drift < 1e-13, drift, "< 1e-13 relative");
        check(name + ": largest put-back factor - 1 (liquid the edits moved)", correction < 2e-2, correction, "< 2e-2");
        if (field)
          {
            check(name + ": h stays positive, min / start min", low > 0.97, low, "> 0.97");
            check(name + ": max / start max (no new extremum beyond the put-back)", high < 1.03, high, "< 1.03");
          }
        else
          check(name + ": a uniform film stays uniform (spread / h0)", spread < 1e-12, spread, "< 1e-12");
      }
  }

  /// The P0 velocity follows its triangle through the edits and is turned
  /// into the new triangle's plane with its speed kept: a solid-body
  /// rotation on a sphere stays tangent (to round-off) and close to the
  /// rotation at each new centroid (an O(h) error: a triangle keeps its
  /// parent's value).
  void velocity_transfer()
  {
    const Tangent omega{{0, 0, 2}};
    FilmState     state = film_at_rest(icosphere({0, 0, 0}, 0.02, 12), [](const dealii::Point<3> &) { return 500e-9; });
    const auto    rotation = [&](unsigned int t) {
      const auto  &v = state.mesh.triangles[t];
      const Tangent c = (state.mesh.vertices[v[0]] + state.mesh.vertices[v[1]] + state.mesh.vertices[v[2]]) / 3.;
      const Tangent n = state.fem->cell_normals()[t];
      Tangent       u = dealii::cross_product_3d(omega, c);
      return u - (u * n) * n;
    };
    for (unsigned int t = 0; t < state.mesh.n_triangles(); ++t)
      state.velocity[t] = rotation(t);
    std::mt19937                           random(31);
    std::uniform_real_distribution<double> target(0.6, 1.5);
    const double                           mean = mean_edge_length(state.mesh);
    for (unsigned int k = 0; k < 8; ++k)
      {
        RemeshSettings s;
        s.target_length = target(random) * mean;
        s.passes        = 1;
        s.smoothing     = 0; // the smoothing's slide turns the velocity too
        remesh(state, s);
      }
    double normal = 0, error = 0;
    for (unsigned int t = 0; t < state.mesh.n_triangles(); ++t)
      {
        const Tangent &u = state.velocity[t];
        normal           = std::max(normal, std::abs(u * state.fem->cell_normals()[t]) / u.norm());
        error            = std::max(error, (u - rotation(t)).norm() / (omega.norm() * 0.02));
      }
    check("rotation on a remeshed sphere: velocity in its triangle's plane", normal < 1e-12, normal, "< 1e-12 of |u|");
    check("rotation on a remeshed sphere: against the rotation at the new centroids", error < 0.15, error,
          "< 0.15 of omega R (a triangle keeps its parent's value)");
  }

  /// T1 pop of a straight edge where four films meet, at 0, 0.5, pi and
  /// pi + 0.5 rad about it (regions 1..4 in the gaps after each): the two
  /// pairs 0.5 rad apart pull hardest, so they become the two new borders
  /// and the new film separates the wide gaps, regions 2 and 4.
  void t1_pairing()
  {
    SurfaceMesh mesh = film_fan({0, 0, 0}, Tangent{{0, 0, 0.05}}, {0, 0.5, M_PI, M_PI + 0.5}, 0.04, 6, 8);
    // Film k's normal turns clockwise about the border: behind it is the
    // gap after it (counter-clockwise), in front the gap before it.
    const unsigned int per_film = mesh.n_triangles() / 4;
    for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
      {
        const int k     = t / per_film;
        mesh.regions[t] = {{k + 1, (k + 3) % 4 + 1}};
      }
    // (Not validate_and_orient: it wants closed regions, and these films
    // end on wires. The generator orients every film consistently.)
    FilmState      state = film_at_rest(mesh, [](const dealii::Point<3> &) { return 500e-9; });
    RemeshSettings s;
    s.target_length  = mean_edge_length(state.mesh);
    s.passes         = 0;
    s.smoothing      = 0;
    s.t1             = true;
    s.pop_separation = 0.002;
    const RemeshReport  r      = remesh(state, s);
    const PlateauCounts counts = count_plateau(state.mesh);
    std::set<std::array<int, 2>> new_film;
    for (unsigned int t = mesh.n_triangles(); t < state.mesh.n_triangles(); ++t)
      new_film.insert(std::array<int, 2>{{std::min(state.mesh.regions[t][0], state.mesh.regions[t][1]),
                                          std::max(state.mesh.regions[t][0], state.mesh.regions[t][1])}});
    check("four films on one edge: one chain popped", r.pops == 1, r.pops, "1");
    check("four films on one edge: no edge of four films left", counts.borders_other == 0, counts.borders_other, "0");
    const bool wide = new_film.size() == 1 && *new_film.begin() == std::array<int, 2>{{2, 4}};
    check("four films on one edge: the new film separates the wide gaps (regions 2 and 4)", wide,
          new_film.empty() ? std::string("none") :
                             std::to_string((*new_film.begin())[0]) + " | " + std::to_string((*new_film.begin())[1]));
    // The regions agree in the films' order about every edge.
    const LocalMesh popped(state);
    unsigned int    disagree = 0;
    for (unsigned int t = 0; t < popped.n_triangles(); ++t)
      for (unsigned int k = 0; k < 3; ++k)
        disagree += !popped.regions_agree(popped.triangles[t][k], popped.triangles[t][(k + 1) % 3]);
    check("four films on one edge: labels agree with the order about every edge", disagree == 0, disagree, "0");
  }

  /// The T1 operations alone (no split, collapse, flip or smoothing
  /// passes) at target length @p L, with the scenes' T1 fractions of it.
  RemeshSettings t1_only(double L)
  {
    RemeshSettings s;
    s.target_length  = L;
    s.passes         = 0;
    s.smoothing      = 0;
    s.t1             = true;
    s.t1_length      = 0.2 * L;
    s.pop_separation = 0.25 * L;
    return s;
  }

  /// Four tetrahedral bubbles about a pocket: a regular tetrahedron's
  /// cones from its centre are the bubbles (six films, four borders from
  /// the centre), and about the centre a tetrahedron @p pocket times as
  /// large is a pocket labelled @p inside (0: the outside air) in place of
  /// the junction point.
  SurfaceMesh pocket_cluster(double pocket, int inside)
  {
    SurfaceMesh mesh;
    const std::array<dealii::Point<3>, 4> P{{{0.01, 0.01, 0.01}, {0.01, -0.01, -0.01}, {-0.01, 0.01, -0.01}, {-0.01, -0.01, 0.01}}};
    for (const auto &p : P)
      mesh.vertices.push_back(p);
    for (const auto &p : P)
      mesh.vertices.push_back(pocket * p);
    // Bubble k + 1 is the cone over the face opposite P_k; its triangle
    // oriented so that its normal points into region front (at @p towards).
    const auto add = [&](std::array<unsigned int, 3> v, int behind, int front, const dealii::Point<3> &towards) {
      const auto &a = mesh.vertices[v[0]], &b = mesh.vertices[v[1]], &c = mesh.vertices[v[2]];
      if (dealii::cross_product_3d(b - a, c - a) * (towards - (a + b + c) / 3.) < 0)
        std::swap(v[1], v[2]);
      mesh.triangles.push_back(v);
      mesh.regions.push_back({{behind, front}});
    };
    for (unsigned int k = 0; k < 4; ++k)
      {
        const unsigned int i = (k + 1) % 4, j = (k + 2) % 4, l = (k + 3) % 4;
        add({{i, j, l}}, int(k) + 1, 0, 2. * P[i] + 2. * P[j] + 2. * P[l]); // the cluster's outside
        add({{4 + i, 4 + j, 4 + l}}, inside, int(k) + 1, P[i] + P[j] + P[l]); // the pocket's
      }
    for (unsigned int i = 0; i < 4; ++i)
      for (unsigned int j = i + 1; j < 4; ++j)
        {
          // Film (i, j) between the two bubbles whose cones hold P_i and P_j.
          unsigned int k = 0;
          while (k == i || k == j)
            ++k;
          unsigned int l = 6 - i - j - k;
          const dealii::Point<3> in_l = (P[i] + P[j] + P[k]) / 3.; // bubble l + 1 holds P_i, P_j, P_k
          add({{i, j, 4 + j}}, int(k) + 1, int(l) + 1, in_l);
          add({{i, 4 + j, 4 + i}}, int(k) + 1, int(l) + 1, in_l);
        }
    validate_and_orient(mesh, "pocket cluster");
    return mesh;
  }

  /// T1 where a pocket of the outside air vanishes: four bubbles about a
  /// small tetrahedral pocket of outside air (as T1s close it in among the
  /// bubbles of a cluster, where nothing holds it up) meet at one junction
  /// point at its middle, with Plateau's counts and the liquid kept; a
  /// pocket of a bubble (its air volume holds it) or one wider than the
  /// target length stays.
  void pocket_closure()
  {
    for (const auto &[pocket, inside] : std::vector<std::pair<double, int>>{{0.05, 0}, {0.05, 5}, {0.5, 0}})
      {
        FilmState      state = film_at_rest(pocket_cluster(pocket, inside), [](const dealii::Point<3> &p) {
          return 500e-9 * (1 + 10 * p[2]);
        });
        unsigned int   m          = 0;
        const auto     start      = vertex_components(state.mesh, m);
        const auto     before     = component_masses(state, start, m);
        const RemeshReport  r      = remesh(state, t1_only(0.3 * 0.02 * std::sqrt(2.)));
        const PlateauCounts counts = count_plateau(state.mesh);
        unsigned int        facing_outside = 0;
        for (const auto &regions : state.mesh.regions)
          facing_outside += (regions[0] == 0) != (regions[1] == 0);
        const std::string what = inside == 0 ? std::string(pocket < 0.1 ? "small" : "wide") + " pocket of outside air"
                                             : "pocket of a bubble";
        if (inside == 0 && pocket < 0.1)
          {
            double at = 1;
            for (unsigned int v = 0; v < state.mesh.n_vertices(); ++v)
              at = std::min(at, state.mesh.vertices[v].norm());
            const auto end   = vertex_components(state.mesh, m);
            const auto after = component_masses(state, end, m);
            check(what + ": closed (one T1), only the cluster's 4 outer triangles face the outside",
                  r.pockets == 1 && facing_outside == 4 && state.mesh.n_triangles() == 10, r.pockets, "1");
            check(what + ": one junction point at its middle", at < 1e-15, at, "< 1e-15 m");
            check(what + ": Plateau's counts (5 junction points of four borders, borders of three films)",
                  counts.junctions_four == 5 && counts.junctions_other == 0 && counts.borders_other == 0,
                  counts.junctions_four, "5");
            check(what + ": liquid kept", m == 1 && std::abs(after[0] / before[0] - 1) < 1e-13,
                  std::abs(after[0] / before[0] - 1), "< 1e-13");
          }
        else
          check(what + ": stays", r.pockets == 0 && state.mesh.n_triangles() == 20, r.pockets, "0");
      }
  }

  /// Three wedges of the outside air reaching in between two bubbles to
  /// one point (as T1s left them on 10bubbles.obj): bubble 1 above the
  /// plane z = 0, bubble 2 below, their film in the plane except in three
  /// wedges of 20 degrees (at 0, 120 and 240 degrees) where a tent of two
  /// films (1|0 above, 2|0 below) holds the outside air. The point has six
  /// borders and no Plateau shape; the wedges retract from it onto tips of
  /// their own, and the film 1|2 closes over the point.
  void wedge_retraction()
  {
    SurfaceMesh mesh;
    mesh.vertices.push_back({0, 0, 0});
    const double r = 0.01, lift = 0.002;
    const auto   ray = [&](double degrees, double z) {
      mesh.vertices.push_back({r * std::cos(degrees * M_PI / 180), r * std::sin(degrees * M_PI / 180), z});
      return mesh.vertices.size() - 1;
    };
    const auto add = [&](unsigned int a, unsigned int b, int behind, int front, const Tangent &towards) {
      std::array<unsigned int, 3> v{{0, a, b}};
      if (dealii::cross_product_3d(mesh.vertices[a], mesh.vertices[b]) * towards < 0)
        std::swap(v[1], v[2]);
      mesh.triangles.push_back(v);
      mesh.regions.push_back({{behind, front}});
    };
    const Tangent                            up({0, 0, 1});
    std::vector<std::array<unsigned int, 2>> to_next; // the plane film's last triangle before each next wedge
    for (const double start : {0., 120., 240.})
      {
        // The wedge's two borders, its tent, then the plane film to the next wedge.
        const unsigned int a = ray(start, 0), b = ray(start + 20, 0);
        const unsigned int top = ray(start + 10, lift), bottom = ray(start + 10, -lift);
        add(a, top, 0, 1, up);
        add(top, b, 0, 1, up);
        add(a, bottom, 0, 2, -up);
        add(bottom, b, 0, 2, -up);
        unsigned int last = b;
        for (const double at : {start + 45, start + 70, start + 95})
          {
            const unsigned int next = ray(at, 0);
            add(last, next, 2, 1, up);
            last = next;
          }
        to_next.push_back({{last, start == 240 ? 1u : static_cast<unsigned int>(mesh.vertices.size())}});
      }
    for (const auto &[last, next] : to_next)
      add(last, next, 2, 1, up);
    FilmState          state = film_at_rest(mesh, [](const dealii::Point<3> &) { return 500e-9; });
    const unsigned int before = count_plateau(state.mesh).junctions_other;
    const RemeshReport report = remesh(state, t1_only(0.005));
    // Every vertex off the wires with three or more border edges, and
    // where each wedge's two borders now meet.
    const JunctionGraph                  g(state.mesh);
    std::map<unsigned int, unsigned int> borders;
    for (const auto &e : g.border_edges)
      for (const unsigned int v : e.vertices)
        ++borders[v];
    unsigned int off_plateau = 0, tips = 0;
    for (const auto &[v, n] : borders)
      {
        off_plateau += n > 2 && state.mesh.vertices[v].norm() < 0.9 * r;
        tips += n == 2 && state.mesh.vertices[v].norm() < 0.9 * r;
      }
    const LocalMesh after(state);
    unsigned int    disagree = 0;
    for (unsigned int t = 0; t < after.n_triangles(); ++t)
      for (unsigned int k = 0; k < 3; ++k)
        disagree += !after.regions_agree(after.triangles[t][k], after.triangles[t][(k + 1) % 3]);
    // (two: the point itself is then the third wedge's tip)
    check("three wedges at a point of six borders: two retract (2 T1), no point of three or more borders left",
          before == 1 && report.pops == 2 && off_plateau == 0, report.pops,
          "2, and 0 such points (" + std::to_string(off_plateau) + ")");
    check("three wedges: each on its own tip (three points where a wedge's two borders meet)", tips == 3, tips, "3");
    check("three wedges: labels agree with the order about every edge", disagree == 0, disagree, "0");
  }

  /// Adaptivity by the thickness: a sphere whose film thickens tenfold
  /// across a band round its equator (h = 500 nm (1 + 0.9 tanh(z / w)),
  /// w = R / 10) and is nearly uniform elsewhere. With Thickness variation
  /// 0.1 the edges in the band end up finer than at the poles (curvature
  /// taken out by a wide Curvature angle), each component's liquid kept.
  void thickness_adaptivity()
  {
    const double R = 0.02, w = 0.1 * R;
    FilmState    state = film_at_rest(icosphere({0, 0, 0}, R, 3), [&](const dealii::Point<3> &p) {
      return 500e-9 * (1 + 0.9 * std::tanh(p[2] / w));
    });
    unsigned int   n = 0;
    const auto     parts = vertex_components(state.mesh, n);
    const auto     start = component_masses(state, parts, n);
    RemeshSettings s;
    s.target_length      = mean_edge_length(state.mesh);
    s.passes             = 6;
    s.adaptive           = true;
    s.curvature_angle    = 100;
    s.thickness_variation = 0.1;
    s.min_length         = 0.2 * s.target_length;
    s.max_length         = 1.5 * s.target_length;
    remesh(state, s);
    // Mean edge length in the band |z| < w and near the poles |z| > R / 2.
    const EdgeIncidence edges(state.mesh);
    double              band = 0, poles = 0;
    unsigned int        n_band = 0, n_poles = 0;
    for (const auto &e : edges.vertices)
      {
        const auto  &a = state.mesh.vertices[e[0]], &b = state.mesh.vertices[e[1]];
        const double z = std::abs(0.5 * (a[2] + b[2])), l = a.distance(b);
        if (z < w)
          band += l, ++n_band;
        else if (z > 0.5 * R)
          poles += l, ++n_poles;
      }
    band /= n_band;
    poles /= n_poles;
    unsigned int m         = 0;
    const auto   new_parts = vertex_components(state.mesh, m);
    const auto   now       = component_masses(state, new_parts, m);
    std::cout << "  mean edge in the band " << band / s.target_length << " L, near the poles "
              << poles / s.target_length << " L (" << state.mesh.n_vertices() << " vertices)\n";
    check("thickness adaptivity: edges across the thickness band finer than near the poles", band < 0.5 * poles,
          band / poles, "< 0.5");
    check("thickness adaptivity: the band's edges at most 0.6 L", band < 0.6 * s.target_length,
          band / s.target_length, "< 0.6 L");
    check("thickness adaptivity: liquid kept", m == 1 && std::abs(now[0] / start[0] - 1) < 1e-13,
          std::abs(now[0] / start[0] - 1), "< 1e-13");
  }

  /// The authors' 10bubbles.obj (read from ../shared/meshes, never copied):
  /// 43 edges where four films meet and triangles of quality 0.0175. The
  /// input remesh with T1 pops must leave three films on every border edge,
  /// lift the worst quality and keep each component's liquid.
  void ten_bubbles_plateau()
  {
    std::string folder = source_dir + "/../shared/meshes";
    if (!std::filesystem::exists(folder + "/10bubbles.obj"))
      folder = "/work/shared/meshes";
    if (!std::filesystem::exists(folder + "/10bubbles.obj"))
      {
        std::cout << "SKIP: 10bubbles.obj not found beside the checkout (../shared/meshes)\n";
        std::exit(77);
      }
    SurfaceMesh mesh = read_obj(folder + "/10bubbles.obj");
    mesh.regions     = read_face_labels(folder + "/10bubbles_flabel.txt", mesh.n_triangles());
    validate_and_orient(mesh, "10bubbles.obj");
    FilmState state = film_at_rest(mesh, [](const dealii::Point<3> &) { return 500e-9; });
    const PlateauCounts before = count_plateau(state.mesh);
    const double        q0     = worst_quality(state.mesh);
    const auto          V0     = region_volumes(state.mesh);
    unsigned int        n      = 0;
    const auto          parts  = vertex_components(state.mesh, n);
    const auto          start  = component_masses(state, parts, n);
    RemeshSettings      s;
    s.target_length = mean_edge_length(state.mesh);
    s.passes         = 4;
    s.t1             = true;
    s.t1_length      = 0.2 * s.target_length;
    s.pop_separation = 0.25 * s.target_length;
    s.check_intersections = true;
    const auto         clock = std::chrono::steady_clock::now();
    const RemeshReport r     = remesh(state, s);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock).count();
    const PlateauCounts after = count_plateau(state.mesh);
    std::cout << "10bubbles: " << r.pops << " T1 pops, " << r.splits << " splits, " << r.collapses << " collapses, "
              << r.flips << " flips, " << r.zips << " zips in " << seconds << " s (edit " << r.seconds_edit << ", rebuild "
              << r.seconds_rebuild << ", transfer " << r.seconds_transfer << ", check " << r.seconds_check
              << (r.retried ? ", made again with every edit checked" : "") << "); border edges without three films "
              << before.borders_other << " -> " << after.borders_other << ", junctions without four borders "
              << before.junctions_other << " -> " << after.junctions_other << "\n";
    check("10bubbles input: border edges without three films", before.borders_other == 43, before.borders_other, "43");
    // Two of the 43 stay: a pair of nearly tangent films whose pop would
    // make them pass through each other either way (doc/remeshing.md).
    check("10bubbles after the input remesh: border edges without three films", after.borders_other <= 2,
          after.borders_other, "<= 2 (of 43)");
    // The chains' ends where five regions meet are pulled apart by the
    // vertex pop (9 stay without it), wedges of the outside air that meet
    // at a point retract (6 stay without that); the two left are mended in
    // the next remesh (test_motion.ten_bubbles_clearance).
    check("10bubbles after the input remesh: junction points without four borders", after.junctions_other <= 2,
          after.junctions_other, "<= 2 (of " + std::to_string(before.junctions_other) + ")");
    const auto below = [](const SurfaceMesh &m) {
      unsigned int n = 0;
      for (unsigned int t = 0; t < m.n_triangles(); ++t)
        n += triangle_quality(m, t) < 0.05;
      return n;
    };
    {
      // The quality histogram before and after (doc/remeshing.md).
      std::array<unsigned int, 20> in{}, out{};
      for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
        ++in[std::min(19, int(20 * triangle_quality(mesh, t)))];
      for (unsigned int t = 0; t < state.mesh.n_triangles(); ++t)
        ++out[std::min(19, int(20 * triangle_quality(state.mesh, t)))];
      std::ofstream csv(results_file("remesh_quality_histogram.csv"));
      csv << "quality_from,input_triangles,remeshed_triangles\n";
      for (unsigned int b = 0; b < 20; ++b)
        csv << 0.05 * b << "," << in[b] << "," << out[b] << "\n";
    }
    std::cout << "10bubbles: worst quality " << q0 << " -> " << r.worst_quality_after << ", triangles below 0.05: "
              << below(mesh) << " -> " << below(state.mesh) << "\n";
    // (6: the input remesh's zips whose pops are refused are undone with
    // the rest of that T1, which leaves their slivers; 4 when they stayed)
    check("10bubbles: triangles below quality 0.05 (from " + std::to_string(below(mesh)) + ")",
          below(state.mesh) <= 6, below(state.mesh), "<= 6");
    const auto pairs = intersecting_triangles(state.mesh);
    check("10bubbles: no intersecting triangles after the remesh and its pops", pairs.empty(), pairs.size(),
          "0 (" + describe_intersections(state.mesh, pairs) + ")");
    unsigned int m = 0;
    const auto   parts_after = vertex_components(state.mesh, m);
    const auto   liquid      = component_masses(state, parts_after, m);
    check("10bubbles: one component before and after", n == 1 && m == 1, m, "1");
    check("10bubbles: liquid kept", std::abs(liquid[0] / start[0] - 1) < 1e-13, std::abs(liquid[0] / start[0] - 1),
          "< 1e-13");
    const auto V = region_volumes(state.mesh);
    double     change = 0;
    for (unsigned int b = 1; b < V0.size(); ++b)
      change = std::max(change, std::abs(V[b] / V0[b] - 1));
    check("10bubbles: air volumes before the motion restores them (the remesh's change)", change < 5e-2, change,
          "< 5e-2 (restored by the air-volume correction in the same step)");
    const std::string problem = invalidity(state.mesh);
    check("10bubbles: the remeshed foam is a valid labelled mesh", problem.empty(), problem.empty() ? "valid" : problem);
  }

} // namespace

int main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  return run_cases(argc, argv, {{"transfer_sampling", transfer_sampling},
                                {"liquid_through_edits", liquid_through_edits},
                                {"velocity_transfer", velocity_transfer},
                                {"t1_pairing", t1_pairing}, {"pocket_closure", pocket_closure}, {"wedge_retraction", wedge_retraction},
                                {"ten_bubbles_plateau", ten_bubbles_plateau},
                                {"thickness_adaptivity", thickness_adaptivity}});
}
