// Checks the remeshing runs on its result: the self-intersection checker
// (remesh/intersections.h) against meshes whose answer is known by
// construction: a closed sphere and a foam (none), two overlapping spheres,
// a fold and a pierced corner (some), and the borderline cases a wrong
// treatment of shared vertices and edges would get wrong (a sharp but
// valid edge, a near miss 1e-12 apart, coplanar overlap).

#include <lamella/mesh/generators.h>
#include <lamella/mesh/plateau_angles.h>
#include <lamella/mesh/readers.h>
#include <lamella/remesh/intersections.h>

#include "test_support.h"

#include <chrono>
#include <cstdlib>

using namespace lamella;
using namespace lamella::testing;

namespace
{
  using Pairs = std::vector<std::array<unsigned int, 2>>;

  /// A mesh of the given triangles, for the small hand-made cases.
  SurfaceMesh triangles(const std::vector<dealii::Point<3>> &points,
                        const std::vector<std::array<unsigned int, 3>> &tris)
  {
    SurfaceMesh mesh;
    mesh.vertices  = points;
    mesh.triangles = tris;
    return mesh;
  }

  /// @p b's triangles after @p a's (vertices renumbered), as one mesh.
  SurfaceMesh merged(SurfaceMesh a, const SurfaceMesh &b)
  {
    const unsigned int n = a.n_vertices();
    a.vertices.insert(a.vertices.end(), b.vertices.begin(), b.vertices.end());
    for (auto t : b.triangles)
      {
        for (auto &v : t)
          v += n;
        a.triangles.push_back(t);
      }
    return a;
  }

  unsigned int count(const SurfaceMesh &mesh) { return intersecting_triangles(mesh, 1000000).size(); }

  /// One check's wall time in ms, the best of @p repeats (a shared
  /// machine). Printed, not checked: sanitizer builds run these too.
  double check_ms(const SurfaceMesh &mesh, unsigned int &n_pairs, unsigned int repeats = 3)
  {
    double best = 1e300;
    for (unsigned int k = 0; k < repeats; ++k)
      {
        const auto start = std::chrono::steady_clock::now();
        n_pairs          = intersecting_triangles(mesh).size();
        best = std::min(best, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
      }
    return best;
  }


  void intersect_sphere()
  {
    const SurfaceMesh sphere = icosphere({0, 0, 0}, 1, 8);
    const Pairs       pairs  = intersecting_triangles(sphere);
    check("icosphere (1280 triangles): no intersecting pairs", pairs.empty(), pairs.size(), "0");
    check("icosphere: the description of no pairs is empty", describe_intersections(sphere, pairs).empty(),
          "'" + describe_intersections(sphere, pairs) + "'");

    // A vertex pushed through the sphere to beyond the far side: its star
    // pierces the triangles there (pairs sharing nothing).
    SurfaceMesh pierced = sphere;
    pierced.vertices[0] = dealii::Point<3>() - 1.2 * (pierced.vertices[0] - dealii::Point<3>());
    const unsigned int n = count(pierced);
    check("icosphere, a vertex pushed out through the far side: pairs found", n > 0, n, "> 0");

    // Speed: ~100k triangles (frequency 70: 98,000).
    const SurfaceMesh fine = icosphere({0, 0, 0}, 1, 70);
    unsigned int      n_fine;
    const double      ms = check_ms(fine, n_fine);
    check("icosphere, " + std::to_string(fine.n_triangles()) + " triangles: no pairs", n_fine == 0, n_fine, "0");
    std::printf("TIME one check, icosphere of %u triangles: %.1f ms (best of 3)\n", fine.n_triangles(), ms);
  }

  void intersect_two_spheres()
  {
    const SurfaceMesh a = icosphere({0, 0, 0}, 1, 8), b = icosphere({1.2, 0, 0}, 1, 8);
    const SurfaceMesh both  = merged(a, b);
    const Pairs       pairs = intersecting_triangles(both);
    const unsigned int n    = count(both);
    check("two overlapping spheres: intersecting pairs", n > 0, n, "> 0 (along the circle where they cross)");
    check("two overlapping spheres: at most max_pairs = 16 returned", pairs.size() == std::min(16u, n), pairs.size(),
          "min(16, all)");
    bool across = true;
    for (const auto &[t, s] : pairs)
      across = across && t < a.n_triangles() && s >= a.n_triangles();
    check("two overlapping spheres: every pair has one triangle of each sphere", across, across, "1");
    const std::string line = describe_intersections(both, pairs);
    const bool        named = !pairs.empty() &&
                       line.find("triangles " + std::to_string(pairs[0][0] + 1) + " and " +
                                 std::to_string(pairs[0][1] + 1) + " intersect near (") != std::string::npos;
    check("two overlapping spheres: the line names the first pair (from 1) and a point", named, line);
    // The point is where they meet: on the plane x = 0.6 of the crossing circle.
    const auto   open = line.find("near (");
    const double x    = open == std::string::npos ? NAN : std::atof(line.c_str() + open + 6);
    check("two overlapping spheres: the point named lies near the crossing plane x = 0.6", std::abs(x - 0.6) < 0.1, x,
          "0.6 +- 0.1 (triangles ~0.15 across)");

    // Against every pair of triangles tested one by one (the box search
    // and the threads that test its candidates left out).
    unsigned int brute = 0;
    const auto   points = [&](unsigned int t) {
      const auto &v = both.triangles[t];
      return std::array<dealii::Point<3>, 3>{{both.vertices[v[0]], both.vertices[v[1]], both.vertices[v[2]]}};
    };
    for (unsigned int t = 0; t < both.n_triangles(); ++t)
      for (unsigned int s = t + 1; s < both.n_triangles(); ++s)
        brute += triangles_meet(both.triangles[t], points(t), both.triangles[s], points(s));
    check("two overlapping spheres: all pairs found, as by testing every pair", n == brute, n, std::to_string(brute));

    const unsigned int apart = count(merged(a, icosphere({2.01, 0, 0}, 1, 8)));
    check("two spheres 0.01 apart: no pairs", apart == 0, apart, "0");

    // Parallel triangles, a near miss 1e-12 apart, and coplanar overlapping.
    const auto parallel = [](double gap) {
      return triangles({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.1, 0.1, gap}, {1.1, 0.1, gap}, {0.1, 1.1, gap}},
                       {{{0, 1, 2}}, {{3, 4, 5}}});
    };
    const unsigned int miss = count(parallel(1e-12)), touch = count(parallel(0));
    check("parallel triangles 1e-12 apart: no pair", miss == 0, miss, "0");
    check("coplanar overlapping triangles (0 apart): one pair", touch == 1, touch, "1");
  }

  void intersect_fold()
  {
    // A flat refined square: coplanar neighbours on either side of their
    // edges, none intersecting.
    SurfaceMesh square = rectangle({0, 0, 0}, dealii::Tensor<1, 3>({1., 0., 0.}),
                                   dealii::Tensor<1, 3>({0., 1., 0.}), 8, 8, {{1, 1, 1, 1}});
    unsigned int flat = count(square);
    check("flat 8x8 square: no pairs", flat == 0, flat, "0");
    // Its middle vertex pushed (in its plane) through a neighbour triangle:
    // its star folds over the triangles beyond.
    unsigned int middle = 0;
    for (unsigned int v = 0; v < square.n_vertices(); ++v)
      if (square.vertices[v].distance({0.5, 0.5, 0}) < square.vertices[middle].distance({0.5, 0.5, 0}))
        middle = v;
    square.vertices[middle] += dealii::Tensor<1, 3>({1.3 / 8, 0.4 / 8, 0.});
    const Pairs fold = intersecting_triangles(square);
    check("square with its middle vertex pushed through a neighbour: pairs found", !fold.empty(), fold.size(), "> 0");
    check("fold: described", !describe_intersections(square, fold).empty(), describe_intersections(square, fold));

    // Two triangles on an edge (0, 1): a sharp but valid angle, exactly
    // folded onto each other, and flat (opposite sides).
    const auto hinge = [](const dealii::Point<3> &far) {
      return triangles({{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, far}, {{{0, 1, 2}}, {{1, 0, 3}}});
    };
    const unsigned int sharp = count(hinge({0.5, 1, 1e-6})), folded = count(hinge({0.3, 0.5, 0})),
                       open_flat = count(hinge({0.5, -1, 0}));
    check("edge-sharing pair at a sharp valid angle (1e-6 rad): no pair", sharp == 0, sharp, "0");
    check("edge-sharing pair folded flat onto each other: one pair", folded == 1, folded, "1");
    check("edge-sharing pair flat, opposite sides: no pair", open_flat == 0, open_flat, "0");
    // Three on one edge, as at a Plateau border, two of them 1e-9 rad apart.
    const unsigned int border = count(triangles({{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -0.5, 0.8}, {0.5, 1, 1e-9}},
                                                {{{0, 1, 2}}, {{0, 1, 3}}, {{0, 1, 4}}}));
    check("three triangles on one edge, two 1e-9 rad apart: no pair", border == 0, border, "0");

    // Two triangles on one vertex (0): the far edge of one through the
    // other, and apart.
    const auto corner = [](const dealii::Point<3> &c, const dealii::Point<3> &d) {
      return triangles({{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, c, d}, {{{0, 1, 2}}, {{0, 3, 4}}});
    };
    const unsigned int pierce = count(corner({0.5, 0.5, -1}, {0.5, 0.5, 1})),
                       apart  = count(corner({-1, 0, 1}, {-1, 1, 1})),
                       inside = count(corner({0.5, 0.2, 0}, {0.2, 0.5, 0})),
                       beside = count(corner({-1, 0.1, 0}, {-0.1, -1, 0}));
    check("vertex-sharing pair, one's far edge through the other: one pair", pierce == 1, pierce, "1");
    check("vertex-sharing pair meeting only at the vertex: no pair", apart == 0, apart, "0");
    check("vertex-sharing coplanar pair, one inside the other: one pair", inside == 1, inside, "1");
    check("vertex-sharing coplanar pair side by side: no pair", beside == 0, beside, "0");

    // A zero-area triangle (vertex 2 on edge (0, 1)) beside a good one.
    const SurfaceMesh sliver = triangles({{0, 0, 0}, {1, 0, 0}, {0.5, 0, 0}, {0.5, 1, 0}}, {{{0, 1, 2}}, {{1, 3, 2}}});
    const Pairs       bad    = intersecting_triangles(sliver);
    const std::string said   = describe_intersections(sliver, bad);
    check("degenerate triangle: reported with its neighbour, named degenerate",
          bad.size() == 1 && said.find("triangle 1 is degenerate") != std::string::npos, said);
  }

  void intersect_foam()
  {
    // Films at one Plateau border, 120 degrees apart and (valid, sharp)
    // 0.01 rad apart; two films on top of each other are not.
    const auto fan = [](const std::vector<double> &angles) {
      return film_fan({0, 0, 0}, dealii::Tensor<1, 3>({0., 0., 0.1}), angles, 0.1, 4, 4);
    };
    const unsigned int y = count(fan({0, 2 * M_PI / 3, 4 * M_PI / 3})), sharp = count(fan({0, 0.01, M_PI}));
    const unsigned int doubled = count(fan({0, 0, M_PI}));
    check("three films at a border, 120 degrees apart: no pair", y == 0, y, "0");
    check("three films at a border, two 0.01 rad apart: no pair", sharp == 0, sharp, "0");
    check("two films on top of each other at a border: pairs found", doubled > 0, doubled, "> 0");

    // The authors' foam and bubble (benchmark meshes, when present).
    const std::string ten = shared_mesh("10bubbles.obj"), labels = shared_mesh("10bubbles_flabel.txt");
    if (!ten.empty() && !labels.empty())
      {
        SurfaceMesh foam = read_obj(ten);
        foam.regions     = read_face_labels(labels, foam.n_triangles());
        unsigned int n;
        const double ms = check_ms(foam, n);
        check("10bubbles.obj (" + std::to_string(foam.n_triangles()) + " triangles): intersecting pairs", n == 0, n,
              "0");
        std::printf("TIME one check, 10bubbles.obj: %.1f ms (best of 3)\n", ms);
        // Two films of the foam made to cross: one vertex moved through the
        // whole cluster's centre and beyond.
        foam.vertices[0] = dealii::Point<3>() + 2 * (dealii::Point<3>() - foam.vertices[0]);
        const unsigned int moved = count(foam);
        check("10bubbles.obj with a vertex moved across the cluster: pairs found", moved > 0, moved, "> 0");
      }
    const std::string giant = shared_mesh("giantBubble.obj");
    if (!giant.empty())
      {
        const SurfaceMesh bubble = read_obj(giant);
        unsigned int      n;
        const double      ms = check_ms(bubble, n);
        check("giantBubble.obj (" + std::to_string(bubble.n_triangles()) + " triangles): intersecting pairs", n == 0,
              n, "0");
        std::printf("TIME one check, giantBubble.obj: %.1f ms (best of 3)\n", ms);
      }
  }

  /// The motion's clearance (FilmClearance) where the answer is known: a
  /// triangle standing on its tip g above another's interior, of another
  /// film, moved down by g; the same as one film folded (turned 90
  /// degrees); and nothing where the moves cannot close the gap by a
  /// third, where both triangles move together, or where the two are
  /// parallel pieces of one film.
  void clearance_exact()
  {
    const double g     = 0.01;
    // A (vertices 0-2) first or B (3-5) first: the tip is then the first
    // or the second triangle's vertex of the pair.
    const auto scene = [&](int b_region, bool parallel, bool b_first = false) {
      SurfaceMesh mesh = triangles({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.25, 0.25, g},
                                    parallel ? dealii::Point<3>(1.25, 0.25, g) : dealii::Point<3>(-0.25, 0.25, 1 + g),
                                    parallel ? dealii::Point<3>(0.25, 1.25, g) : dealii::Point<3>(0.75, 0.25, 1 + g),
                                    {5, 5, 5}, {6, 5, 5}, {5, 6, 5}},
                                   {{{0, 1, 2}}, {{3, 4, 5}}, {{6, 7, 8}}});
      mesh.regions = {{{1, 0}}, {{b_region, 0}}, {{3, 0}}};
      if (b_first)
        {
          std::swap(mesh.triangles[0], mesh.triangles[1]);
          std::swap(mesh.regions[0], mesh.regions[1]);
        }
      return mesh;
    };
    // B (vertices 3-5) moved down by @p down, and everything by @p all.
    const auto clearance = [&](const SurfaceMesh &mesh, double down, double all) {
      std::vector<dealii::Tensor<1, 3>> move(9);
      for (unsigned int v = 0; v < 9; ++v)
        {
          move[v][0] = all;
          move[v][2] = v >= 3 && v < 6 ? -down : 0.;
        }
      FilmClearance gaps(mesh, move);
      return gaps.clearance(move);
    };
    const auto worst_error = [&](const std::vector<double> &c) {
      double e = 0;
      for (unsigned int v = 0; v < 6; ++v)
        e = std::max(e, std::abs(c[v] - g));
      return e;
    };
    const auto across = clearance(scene(2, false), g, 0);
    check("clearance, a tip g above another film: every vertex of both triangles at g", worst_error(across) < 1e-15,
          worst_error(across), "< 1e-15");
    check("clearance, the third film far away: not measured", std::isinf(across[6]), across[6], "inf");
    const auto fold = clearance(scene(1, false), g, 0);
    check("clearance, one film folded by 90 degrees: measured, g", worst_error(fold) < 1e-15, worst_error(fold),
          "< 1e-15");
    const auto swapped = clearance(scene(2, false, true), g, 0);
    check("clearance, the same with the triangles' order swapped", worst_error(swapped) < 1e-15,
          worst_error(swapped), "< 1e-15");
    const auto half = clearance(scene(2, false), 0.5 * g, 0);
    check("clearance, moves that close half the gap (more than a third): measured, g", worst_error(half) < 1e-15,
          worst_error(half), "< 1e-15");
    // Edges crossing: B's edge slants down over A's edge, nearest g / sqrt 2
    // above it, its ends and A's corners farther from the other triangle.
    SurfaceMesh crossing = triangles({{0, 0, 0}, {1, 0, 0}, {0.5, -1, 0}, {0.5, -0.5, g + 0.5}, {0.5, 0.5, g - 0.5},
                                      {0.5, -0.5, 1 + g}, {5, 5, 5}, {6, 5, 5}, {5, 6, 5}},
                                     {{{0, 1, 2}}, {{3, 4, 5}}, {{6, 7, 8}}});
    crossing.regions  = {{{1, 0}}, {{2, 0}}, {{3, 0}}};
    const auto edges  = clearance(crossing, g, 0);
    check("clearance, edges crossing g / sqrt 2 apart: every vertex of both at that",
          std::abs(edges[0] - g / std::sqrt(2.)) < 1e-15 && std::abs(edges[4] - g / std::sqrt(2.)) < 1e-15,
          edges[0] / g, "0.7071 g");
    const auto slow = clearance(scene(2, false), 0.3 * g, 0);
    check("clearance, moves that close less than a third of g: none", std::isinf(slow[3]), slow[3], "inf");
    const auto together = clearance(scene(2, false), 0, 10 * g);
    check("clearance, both films carried 10 g together: none", std::isinf(together[3]), together[3], "inf");
    const auto layered = clearance(scene(1, true), g, 0);
    check("clearance, two parallel pieces of one film: none (no fold)", std::isinf(layered[3]), layered[3], "inf");
  }

  /// Plateau's angles measured at a cone of six flat films from a point O
  /// to the edges of a tetrahedron about it (four borders O V_i, three films
  /// on each): 120 and 109.47 degrees exactly for the regular one; with V_1
  /// moved, each film angle against the spherical law of cosines of the
  /// trihedral at O (the dihedral at O V_i between the films to V_j and V_k
  /// is arccos((cos a - cos b cos c) / (sin b sin c)), a = angle V_j O V_k,
  /// b, c = angles V_i O V_j, V_i O V_k), each border angle against V_i O V_j.
  void plateau_angles_exact()
  {
    const auto cone = [](const std::array<dealii::Point<3>, 4> &corner) {
      SurfaceMesh mesh;
      mesh.vertices.push_back(dealii::Point<3>());
      for (const auto &p : corner)
        mesh.vertices.push_back(p);
      for (unsigned int i = 1; i <= 4; ++i)
        for (unsigned int j = i + 1; j <= 4; ++j)
          mesh.triangles.push_back({{0, i, j}});
      return mesh;
    };
    std::array<dealii::Point<3>, 4> corner = {
      {dealii::Point<3>(1, 1, 1), dealii::Point<3>(1, -1, -1), dealii::Point<3>(-1, 1, -1), dealii::Point<3>(-1, -1, 1)}};
    const auto regular = plateau_angles(cone(corner));
    check("Plateau angles, regular tetrahedral cone: 4 x 3 film angles", regular.film_angles.size() == 12,
          regular.film_angles.size(), "12");
    check("Plateau angles, regular cone: 6 border angles", regular.border_angles.size() == 6,
          regular.border_angles.size(), "6");
    const double film_error   = PlateauAngles::worst_deviation(regular.film_angles, film_angle_ideal),
                 border_error = PlateauAngles::worst_deviation(regular.border_angles, border_angle_ideal);
    check("Plateau angles, regular cone: 120 degrees between films", film_error < 1e-10, film_error, "< 1e-10 deg");
    check("Plateau angles, regular cone: 109.47 degrees between borders", border_error < 1e-10, border_error,
          "< 1e-10 deg");

    corner[0] = dealii::Point<3>(1.3, 0.4, 0.9);
    const auto moved = plateau_angles(cone(corner));
    const auto angle = [&](unsigned int i, unsigned int j) {
      const auto u = corner[i], v = corner[j];
      return std::acos(u * v / (u.norm() * v.norm()));
    };
    std::vector<double> expected_film, expected_border;
    for (unsigned int i = 0; i < 4; ++i)
      {
        std::vector<unsigned int> other;
        for (unsigned int j = 0; j < 4; ++j)
          if (j != i)
            other.push_back(j);
        for (unsigned int k = 0; k < 3; ++k)
          {
            const unsigned int j = other[k], l = other[(k + 1) % 3];
            const double a = angle(j, l), b = angle(i, j), c = angle(i, l);
            expected_film.push_back(std::acos((std::cos(a) - std::cos(b) * std::cos(c)) / (std::sin(b) * std::sin(c))) *
                                    180 / M_PI);
          }
        for (unsigned int j = i + 1; j < 4; ++j)
          expected_border.push_back(angle(i, j) * 180 / M_PI);
      }
    auto measured_film = moved.film_angles, measured_border = moved.border_angles;
    for (auto *v : {&expected_film, &expected_border, &measured_film, &measured_border})
      std::sort(v->begin(), v->end());
    double film_diff = 0, border_diff = 0;
    for (unsigned int k = 0; k < 12; ++k)
      film_diff = std::max(film_diff, std::abs(measured_film[k] - expected_film[k]));
    for (unsigned int k = 0; k < 6; ++k)
      border_diff = std::max(border_diff, std::abs(measured_border[k] - expected_border[k]));
    std::cout << "  moved cone: film angles " << measured_film.front() << " .. " << measured_film.back()
              << " deg, mean deviation " << PlateauAngles::mean_deviation(measured_film, film_angle_ideal) << "\n";
    check("Plateau angles, moved cone: film angles as the trihedral's dihedrals", film_diff < 1e-9, film_diff,
          "< 1e-9 deg");
    check("Plateau angles, moved cone: border angles", border_diff < 1e-9, border_diff, "< 1e-9 deg");
    check("Plateau angles, moved cone: off 120 degrees", PlateauAngles::mean_deviation(measured_film, film_angle_ideal) > 1,
          PlateauAngles::mean_deviation(measured_film, film_angle_ideal), "> 1 deg");
  }
} // namespace

int main(int argc, char **argv)
{
  return run_cases(argc, argv,
                   {{"intersect_sphere", intersect_sphere},
                    {"intersect_two_spheres", intersect_two_spheres},
                    {"intersect_fold", intersect_fold},
                    {"intersect_foam", intersect_foam},
                    {"clearance_exact", clearance_exact},
                    {"plateau_angles_exact", plateau_angles_exact}});
}
