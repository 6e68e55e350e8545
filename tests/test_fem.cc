// Exact identities and convergence of the P1/P0 surface operators
// (MODEL.md section 1), and the mesh readers and generators they run on.

#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/sparse_direct.h>

#include <lamella/base/errors.h>
#include <lamella/fem/surface_fem.h>
#include <lamella/mesh/generators.h>
#include <lamella/mesh/junction_graph.h>
#include <lamella/mesh/readers.h>
#include <lamella/mesh/region_labels.h>

#include "test_support.h"

#include <fstream>
#include <functional>
#include <random>
#include <set>

using namespace lamella;
using namespace lamella::testing;

namespace
{
  std::mt19937 random_engine(2020);

  Vector random_field(unsigned int n)
  {
    std::uniform_real_distribution<double> u(-1, 1);
    Vector v(n);
    for (auto &x : v)
      x = u(random_engine);
    return v;
  }

  /// A plane rectangle with interior vertices moved randomly (irregular
  /// triangles, still valid), tilted out of the coordinate planes.
  SurfaceMesh jiggled_rectangle(unsigned int n)
  {
    SurfaceMesh mesh = rectangle({0, 0, 0}, Tangent{{0.1, 0.02, 0}}, Tangent{{0, 0.03, 0.09}}, n, n, {{1, 2, 3, 4}});
    std::uniform_real_distribution<double> u(-0.3, 0.3);
    const dealii::Tensor<1, 3> a{{0.1 / n, 0.02 / n, 0}}, b{{0, 0.03 / n, 0.09 / n}};
    for (unsigned int j = 1; j < n; ++j)
      for (unsigned int i = 1; i < n; ++i)
        mesh.vertices[j * (n + 1) + i] += u(random_engine) * a + u(random_engine) * b;
    validate_and_orient(mesh, "jiggled rectangle");
    return mesh;
  }

  SurfaceMesh sphere(unsigned int frequency, double radius = 1)
  {
    SurfaceMesh mesh = icosphere({0, 0, 0}, radius, frequency);
    validate_and_orient(mesh, "icosphere");
    return mesh;
  }

  void exact_identities(const std::string &name, const SurfaceMesh &mesh)
  {
    const SurfaceFEM fem(mesh);
    const Vector     h = random_field(fem.n_dofs());

    // D G = -K, exactly (to round-off).
    std::vector<Tangent> grad;
    fem.gradient(h, grad);
    Vector DGh, Kh(fem.n_dofs());
    fem.divergence(grad, DGh);
    fem.stiffness_matrix().vmult(Kh, h);
    DGh += Kh;
    check(name + ": |D G h + K h| / |K h|", DGh.linfty_norm() <= 1e-12 * Kh.linfty_norm(),
          DGh.linfty_norm() / Kh.linfty_norm(), "<= 1e-12");

    // 1^T D w = 0 for any tangent field: flux updates conserve mass.
    std::vector<Tangent> w(fem.n_cells());
    std::uniform_real_distribution<double> u(-1, 1);
    for (unsigned int t = 0; t < fem.n_cells(); ++t)
      {
        Tangent r{{u(random_engine), u(random_engine), u(random_engine)}};
        w[t] = r - (r * fem.cell_normals()[t]) * fem.cell_normals()[t];
      }
    Vector Dw;
    fem.divergence(w, Dw);
    double total = 0, absolute = 0;
    for (const double d : Dw)
      {
        total += d;
        absolute += std::abs(d);
      }
    check(name + ": |1^T D w| / sum |D w|", std::abs(total) <= 1e-13 * absolute,
          std::abs(total) / absolute, "<= 1e-13");

    // K 1 = 0 and K symmetric.
    Vector ones(fem.n_dofs()), K1(fem.n_dofs());
    ones = 1;
    fem.stiffness_matrix().vmult(K1, ones);
    check(name + ": |K 1| / |K h|", K1.linfty_norm() <= 1e-12 * Kh.linfty_norm(),
          K1.linfty_norm() / Kh.linfty_norm(), "<= 1e-12");
    double asymmetry = 0;
    for (unsigned int i = 0; i < fem.n_dofs(); ++i)
      for (auto it = fem.stiffness_matrix().begin(i); it != fem.stiffness_matrix().end(i); ++it)
        asymmetry = std::max(asymmetry, std::abs(it->value() - fem.stiffness_matrix().el(it->column(), i)));
    check(name + ": max |K_ij - K_ji|", asymmetry <= 1e-12 * Kh.linfty_norm(), asymmetry, "~0");

    // Areas exact for the mesh, lumped mass = one third of the triangles
    // around each vertex, 1^T M 1 = area.
    double area = 0;
    Vector third(fem.n_dofs());
    for (const auto &tri : mesh.triangles)
      {
        const auto &p = mesh.vertices;
        const double a =
          0.5 * dealii::cross_product_3d(p[tri[1]] - p[tri[0]], p[tri[2]] - p[tri[0]]).norm();
        area += a;
        for (const unsigned int v : tri)
          third[v] += a / 3;
      }
    check(name + ": |sum |T| - cross-product area| / area",
          std::abs(fem.total_area() - area) <= 1e-13 * area,
          std::abs(fem.total_area() - area) / area, "<= 1e-13");
    third -= fem.lumped_mass();
    check(name + ": |lumped mass - area/3 per triangle| / area", third.linfty_norm() <= 1e-14 * area,
          third.linfty_norm() / area, "<= 1e-14");
    check(name + ": |1^T M 1 - area| / area",
          std::abs(fem.mass_matrix().matrix_norm_square(ones) - area) <= 1e-13 * area,
          std::abs(fem.mass_matrix().matrix_norm_square(ones) - area) / area, "<= 1e-13");
  }

  void identities()
  {
    exact_identities("icosphere f=8", sphere(8));
    exact_identities("jiggled tilted rectangle 12x12", jiggled_rectangle(12));
  }

  /// Enclosed volume: exact for the polyhedron (signed tetrahedra), and
  /// second order towards the sphere.
  void volumes()
  {
    std::vector<double> n, err;
    for (const unsigned int f : {4u, 8u, 16u, 32u})
      {
        const SurfaceMesh mesh = sphere(f, 0.05);
        const SurfaceFEM  fem(mesh);
        double            tetrahedra = 0;
        for (const auto &tri : mesh.triangles)
          tetrahedra += dealii::cross_product_3d(mesh.vertices[tri[0]], mesh.vertices[tri[1]]) *
                        mesh.vertices[tri[2]] / 6;
        check("icosphere f=" + std::to_string(f) + ": volume vs signed tetrahedra",
              std::abs(fem.enclosed_volume() - tetrahedra) <= 1e-13 * tetrahedra,
              std::abs(fem.enclosed_volume() - tetrahedra) / tetrahedra, "<= 1e-13");
        n.push_back(f);
        err.push_back(std::abs(fem.enclosed_volume() - 4. / 3 * M_PI * std::pow(0.05, 3)) /
                      (4. / 3 * M_PI * std::pow(0.05, 3)));
      }
    const auto p = convergence_table("Polyhedron volume vs sphere volume (relative)",
                                     "volume_sphere.csv", "frequency", n, err);
    check("sphere volume order", p.back() > 1.9, p.back(), "> 1.9");
  }

  /// Weak Laplace-Beltrami of the coordinates, M kappa = -K x, against the
  /// mean-curvature normal -2 x / R^2 of the sphere, relative to |2/R|:
  /// the L2 error of kappa (consistent or lumped M), and the H^-1 norm of
  /// the weak residual r = -K x - M kappa_exact, sqrt(r^T (K+M)^-1 r).
  struct CurvatureErrors
  {
    double l2_consistent, l2_lumped, weak;
  };

  CurvatureErrors curvature_errors(const SurfaceMesh &mesh, double radius)
  {
    const SurfaceFEM fem(mesh);
    dealii::SparseDirectUMFPACK mass, h1;
    mass.initialize(fem.mass_matrix());
    dealii::SparseMatrix<double> k_plus_m(fem.sparsity_pattern());
    k_plus_m.copy_from(fem.stiffness_matrix());
    k_plus_m.add(1. / (radius * radius), fem.mass_matrix());
    h1.initialize(k_plus_m);

    double consistent = 0, lumped = 0, weak = 0;
    for (unsigned int d = 0; d < 3; ++d)
      {
        Vector x(fem.n_dofs()), minus_Kx(fem.n_dofs()), kappa(fem.n_dofs()), exact(fem.n_dofs());
        for (unsigned int i = 0; i < fem.n_dofs(); ++i)
          {
            x[i]     = mesh.vertices[i][d];
            exact[i] = -2 * x[i] / (radius * radius);
          }
        fem.stiffness_matrix().vmult(minus_Kx, x);
        minus_Kx *= -1;

        mass.vmult(kappa, minus_Kx);
        kappa -= exact;
        consistent += fem.mass_matrix().matrix_norm_square(kappa);

        for (unsigned int i = 0; i < fem.n_dofs(); ++i)
          kappa[i] = minus_Kx[i] / fem.lumped_mass()[i] - exact[i];
        lumped += fem.mass_matrix().matrix_norm_square(kappa);

        Vector residual(minus_Kx), solved(fem.n_dofs());
        fem.mass_matrix().vmult(solved, exact);
        residual -= solved;
        h1.vmult(solved, residual);
        weak += residual * solved;
      }
    const double scale = std::sqrt(fem.total_area()) * 2 / radius;
    return {std::sqrt(consistent) / scale, std::sqrt(lumped) / scale, std::sqrt(weak) / scale};
  }

  void mean_curvature()
  {
    std::vector<double> n, consistent, lumped, weak;
    for (const unsigned int f : {4u, 8u, 16u, 32u, 64u})
      {
        const auto e = curvature_errors(sphere(f, 0.05), 0.05);
        n.push_back(f);
        consistent.push_back(e.l2_consistent);
        lumped.push_back(e.l2_lumped);
        weak.push_back(e.weak);
      }
    // Measured: the curvature vector itself converges at first order in
    // L2 (both masses); its weak form (tested against H^1 functions)
    // converges at second order.
    auto p = convergence_table("Mean-curvature normal M^-1 K x on an icosphere, relative L2 error (consistent mass)",
                               "curvature_sphere_consistent.csv", "frequency", n, consistent);
    check("mean curvature L2 order (consistent mass)", p.back() > 0.9, p.back(), "> 0.9");
    p = convergence_table("... lumped mass, relative L2 error", "curvature_sphere_lumped.csv",
                          "frequency", n, lumped);
    check("mean curvature L2 order (lumped mass)", p.back() > 0.9, p.back(), "> 0.9");
    p = convergence_table("... weak residual -K x - M kappa_exact in H^-1, relative",
                          "curvature_sphere_weak.csv", "frequency", n, weak);
    check("mean curvature weak (H^-1) order", p.back() > 1.8, p.back(), "> 1.8");
  }

  void generators()
  {
    for (const unsigned int f : {1u, 2u, 3u, 5u, 8u})
      {
        SurfaceMesh mesh = sphere(f, 2.0);
        double max_radius_error = 0;
        for (const auto &v : mesh.vertices)
          max_radius_error = std::max(max_radius_error, std::abs(v.norm() - 2.0));
        const bool ok = mesh.n_vertices() == 10 * f * f + 2 && mesh.n_triangles() == 20 * f * f &&
                        max_radius_error < 1e-14 && mesh.wire_edges.empty();
        check("icosphere f=" + std::to_string(f) + " has 10f^2+2 vertices on the sphere, closed",
              ok, mesh.n_vertices(), std::to_string(10 * f * f + 2));
      }
    SurfaceMesh rect = rectangle({1, 2, 3}, Tangent{{0, 0.1, 0}}, Tangent{{0, 0, 0.2}}, 4, 6, {{1, 2, 3, 4}});
    validate_and_orient(rect, "rectangle");
    std::map<int, unsigned int> per_id;
    for (const auto &w : rect.wire_edges)
      ++per_id[w.id];
    check("vertical rectangle 4x6: wire edges per side (1,2,3,4) = (4,6,4,6)",
          per_id[1] == 4 && per_id[2] == 6 && per_id[3] == 4 && per_id[4] == 6,
          rect.wire_edges.size(), "20");
    SurfaceFEM rect_fem(rect);
    check("vertical rectangle area", std::abs(rect_fem.total_area() - 0.02) < 1e-15,
          rect_fem.total_area(), "0.02");
    check("vertical rectangle normals are +-x",
          std::abs(std::abs(rect_fem.cell_normals()[0][0]) - 1) < 1e-14,
          rect_fem.cell_normals()[0][0], "+-1");
  }

  void readers()
  {
    // A tetrahedron with inconsistent face orientations, slash and negative
    // index forms: read, then oriented outward.
    const std::string obj = results_file("tetra.obj");
    std::ofstream(obj) << "# test\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 0 1\n"
                          "f 1 2 3\nf 1/1/1 2/2/1 4/4/1\nf -3//1 -2//1 -1//1\nf 1 3 4\n";
    SurfaceMesh tet = read_obj(obj);
    validate_and_orient(tet, obj);
    const SurfaceFEM fem(tet);
    check("OBJ tetrahedron: oriented outward, volume 1/6", std::abs(fem.enclosed_volume() - 1. / 6) < 1e-15,
          fem.enclosed_volume(), "1/6");

    const auto expect_error = [](const std::string &name, const std::function<void()> &f,
                                 const std::string &needle) {
      try
        {
          f();
          check(name, false, 0, "an InputError");
        }
      catch (const InputError &e)
        {
          const std::string what = e.what();
          std::cout << "  message: " << what << "\n";
          check(name, what.find(needle) != std::string::npos && what.find('\n') == std::string::npos,
                what.size(), "one line containing '" + needle + "'");
        }
    };
    const std::string bad = results_file("bad.obj");
    std::ofstream(bad) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n";
    expect_error("OBJ with an out-of-range index", [&] { read_obj(bad); }, "bad.obj:4");
    expect_error("missing mesh file", [&] { read_mesh("no/such/mesh.obj"); }, "no such mesh file");
    const std::string broken = results_file("broken.msh");
    std::ofstream(broken) << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n3\n1 0 0\n";
    expect_error("truncated .msh", [&] { read_mesh(broken); }, "broken.msh");
    SurfaceMesh fin;
    fin.vertices  = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
    fin.triangles = {{{0, 1, 2}}, {{0, 1, 3}}, {{0, 1, 4}}};
    expect_error("three triangles on one edge", [&] { validate_and_orient(fin, "fin"); },
                 "non-manifold");

    // Issue 16. A physical surface named like a label but malformed is
    // refused (it used to be dropped and the mesh labelled automatically);
    // a name of its own is no label.
    const std::string geo = results_file("label.geo");
    const auto        write_geo = [&](const std::string &name) {
      std::ofstream(geo) << "Point(1) = {0, 0, 0, 0.05}; Point(2) = {0.1, 0, 0, 0.05}; Point(3) = {0, 0.1, 0, 0.05};\n"
                            "Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 1};\n"
                            "Curve Loop(1) = {1, 2, 3}; Plane Surface(1) = {1};\n"
                            "Physical Surface(\""
                         << name << "\") = {1};\n";
    };
    for (const std::string name : {"regions 1", "regions a b", "regions 0 0 0", "0 0 0", "regions -1 0"})
      {
        write_geo(name);
        expect_error("gmsh physical surface '" + name + "' refused", [&] { read_gmsh(geo); },
                     "label.geo: physical surface 1 '" + name + "' is no region label");
      }
    write_geo("film");
    check("gmsh physical surface 'film' is no label", !read_gmsh(geo).labelled(), 1, "unlabelled");
    write_geo("regions 0 0");
    check("gmsh physical surface 'regions 0 0' labels", read_gmsh(geo).regions.at(0) == std::array<int, 2>{{0, 0}},
          0, "{0, 0}");

    // Two tetrahedra sharing the face z = 0 (bubble 1 above, 2 below),
    // after three vertices no face uses.
    const std::string twin = results_file("double.obj"), labels = results_file("double.txt");
    std::ofstream(twin) << "v 9 9 9\nv 8 8 8\nv 7 7 7\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 0 0 -1\n"
                           "f 4 6 5\nf 4 5 7\nf 4 7 6\nf 5 6 7\nf 4 8 5\nf 4 6 8\nf 5 8 6\n";
    const auto labelled_twin = [&](const std::string &label_text) {
      std::ofstream(labels) << label_text;
      SurfaceMesh mesh = read_obj(twin);
      mesh.regions     = read_face_labels(labels, mesh.n_triangles());
      validate_and_orient(mesh, "double.obj");
      return mesh;
    };
    const std::string good_labels = "3\n7\n1 2\n1 0\n1 0\n1 0\n2 0\n2 0\n2 0\n";
    check("labelled double tetrahedron: 5 vertices used of 8", labelled_twin(good_labels).n_vertices() == 5,
          labelled_twin(good_labels).n_vertices(), "5");
    expect_error("a face-label file longer than its header", [&] { labelled_twin(good_labels + "\n1 0\n"); },
                 "double.txt:11: more face labels than the 7 faces line 2 declares");
    check("blank lines after the labels are no labels", labelled_twin(good_labels + "\n \n").n_triangles() == 7, 0,
          "read");
    // Label errors name the vertices by the OBJ's numbers (4 and 5 here,
    // not 1 and 2 after the unused vertices are dropped).
    expect_error("a label error names the OBJ's vertices", [&] { labelled_twin("3\n7\n2 1\n1 0\n1 0\n1 0\n2 0\n2 0\n2 0\n"); },
                 "double.obj: at edge (4, 5) triangles");
    // Per-region arrays are indexed by label: 10^8 made each 10^8 long.
    expect_error("a bubble label of 10^8",
                 [&] { labelled_twin("100000001\n7\n1 100000000\n1 0\n1 0\n1 0\n100000000 0\n100000000 0\n100000000 0\n"); },
                 "double.obj: region labels must be 1..N for N bubbles, without gaps (here N = 2), but triangle 1 has "
                 "label 100000000 and no triangle has 2");

    // gmsh: .geo meshed by gmsh, physical curves become wire ids 1..4.
    SurfaceMesh frame = read_mesh(std::string(LAMELLA_SOURCE_DIR) + "/meshes/square_frame.geo");
    validate_and_orient(frame, "square_frame.geo");
    std::set<int> ids;
    double        wire_length = 0;
    for (const auto &w : frame.wire_edges)
      {
        ids.insert(w.id);
        wire_length += (frame.vertices[w.vertices[0]] - frame.vertices[w.vertices[1]]).norm();
      }
    check("gmsh square frame: wire ids {1,2,3,4}", ids == std::set<int>{1, 2, 3, 4}, ids.size(), "4");
    check("gmsh square frame: wire length 0.4 m", std::abs(wire_length - 0.4) < 1e-12, wire_length, "0.4");
    const SurfaceFEM frame_fem(frame);
    check("gmsh square frame: area 0.01 m^2", std::abs(frame_fem.total_area() - 0.01) < 1e-14,
          frame_fem.total_area(), "0.01");
  }

  // --- foams ------------------------------------------------------------------

  /// Two unit cubes side by side, [0,1]^3 (region 1) and [1,2]x[0,1]^2
  /// (region 2), each face two triangles, each face split @p n x @p n; the
  /// shared face x = 1 is the film between them, its rim a Plateau border.
  /// Labels come from where the points just behind and in front of each
  /// triangle lie.
  SurfaceMesh double_cube(unsigned int n)
  {
    SurfaceMesh mesh;
    const auto  add_face = [&](const dealii::Point<3> &o, const Tangent &u, const Tangent &v) {
      SurfaceMesh face = rectangle(o, u, v, n, n, {{0, 0, 0, 0}});
      const unsigned int first = mesh.n_vertices();
      mesh.vertices.insert(mesh.vertices.end(), face.vertices.begin(), face.vertices.end());
      for (auto tri : face.triangles)
        {
          for (auto &i : tri)
            i += first;
          mesh.triangles.push_back(tri);
        }
    };
    const Tangent ex{{1, 0, 0}}, ey{{0, 1, 0}}, ez{{0, 0, 1}};
    for (const double x0 : {0., 1.})
      {
        add_face({x0, 0, 0}, ey, ez);
        if (x0 == 1.)
          add_face({2, 0, 0}, ey, ez);
        add_face({x0, 0, 0}, ex, ez);
        add_face({x0, 1, 0}, ex, ez);
        add_face({x0, 0, 0}, ex, ey);
        add_face({x0, 0, 1}, ex, ey);
      }
    // Merge coincident vertices (faces were made one by one).
    std::map<std::array<long, 3>, unsigned int> key;
    std::vector<unsigned int>                   index(mesh.n_vertices());
    std::vector<dealii::Point<3>>               unique;
    for (unsigned int v = 0; v < mesh.n_vertices(); ++v)
      {
        const std::array<long, 3> k{{std::lround(1e6 * mesh.vertices[v][0]), std::lround(1e6 * mesh.vertices[v][1]),
                                     std::lround(1e6 * mesh.vertices[v][2])}};
        const auto it = key.emplace(k, unique.size());
        if (it.second)
          unique.push_back(mesh.vertices[v]);
        index[v] = it.first->second;
      }
    mesh.vertices = unique;
    for (auto &tri : mesh.triangles)
      for (auto &i : tri)
        i = index[i];
    const auto region = [](const dealii::Point<3> &p) {
      if (p[1] <= 0 || p[1] >= 1 || p[2] <= 0 || p[2] >= 1 || p[0] <= 0 || p[0] >= 2)
        return 0;
      return p[0] < 1 ? 1 : 2;
    };
    for (const auto &tri : mesh.triangles)
      {
        const auto   &x = mesh.vertices;
        Tangent       normal = dealii::cross_product_3d(x[tri[1]] - x[tri[0]], x[tri[2]] - x[tri[0]]);
        normal /= normal.norm();
        const dealii::Point<3> c = (x[tri[0]] + x[tri[1]] + x[tri[2]]) / 3.;
        mesh.regions.push_back({{region(c - 1e-3 * normal), region(c + 1e-3 * normal)}});
      }
    return mesh;
  }

  /// Moves every vertex randomly by up to @p amount (times the local size),
  /// keeping the mesh valid for the identities (they hold on any mesh).
  void jiggle(SurfaceMesh &mesh, double amount)
  {
    std::uniform_real_distribution<double> u(-amount, amount);
    for (auto &v : mesh.vertices)
      for (unsigned int d = 0; d < 3; ++d)
        v[d] += u(random_engine);
  }

  SurfaceMesh three_films(unsigned int n)
  {
    SurfaceMesh mesh = film_fan({0, 0, 0}, Tangent{{0, 0, 0.1}}, {0, 2 * M_PI / 3, 4 * M_PI / 3}, 0.1, n, n);
    validate_and_orient(mesh, "three films");
    return mesh;
  }

  /// The assembled K of a foam against (a) the cotangent Laplacian summed
  /// over every triangle at each edge, computed here from the angles, and
  /// (b) deal.II's own condensation of the sheets' stiffness with the
  /// copy = master constraints (AffineConstraints::distribute_local_to_global).
  void foam_laplacian(const std::string &name, const SurfaceMesh &mesh)
  {
    const SurfaceFEM fem(mesh);
    check(name + ": split into sheets with junction copies", fem.sheet_split() && fem.sheet_split()->n_copies() > 0,
          fem.sheet_split() ? fem.sheet_split()->n_copies() : 0, "> 0 copies");
    std::map<std::pair<unsigned int, unsigned int>, double> cot;
    for (const auto &tri : mesh.triangles)
      for (unsigned int k = 0; k < 3; ++k)
        {
          const unsigned int i = tri[(k + 1) % 3], j = tri[(k + 2) % 3];
          const Tangent      a = mesh.vertices[i] - mesh.vertices[tri[k]], b = mesh.vertices[j] - mesh.vertices[tri[k]];
          const double       w = 0.5 * (a * b) / dealii::cross_product_3d(a, b).norm();
          cot[{i, j}] -= w;
          cot[{j, i}] -= w;
          cot[{i, i}] += w;
          cot[{j, j}] += w;
        }
    double largest = 0, difference = 0;
    for (const auto &[ij, value] : cot)
      {
        largest    = std::max(largest, std::abs(value));
        difference = std::max(difference, std::abs(fem.stiffness_matrix().el(ij.first, ij.second) - value));
      }
    unsigned int entries = 0;
    for (unsigned int i = 0; i < fem.n_dofs(); ++i)
      for (auto it = fem.stiffness_matrix().begin(i); it != fem.stiffness_matrix().end(i); ++it)
        entries += std::abs(it->value()) > 0 || cot.count({i, it->column()});
    check(name + ": K = non-manifold cotangent Laplacian (sum over all films)",
          difference <= 1e-13 * largest && entries == cot.size(), difference / largest, "<= 1e-13");

    // deal.II's condensation on the sheets, restricted to the masters.
    const auto                    &dofs = fem.dof_handler();
    dealii::DynamicSparsityPattern dsp(dofs.n_dofs());
    dealii::DoFTools::make_sparsity_pattern(dofs, dsp, fem.constraints(), false);
    dealii::SparsityPattern sparsity;
    sparsity.copy_from(dsp);
    // (FEValues here; lamella assembles P1 in closed form.)
    dealii::SparseMatrix<double> condensed(sparsity), condensed_mass(sparsity);
    dealii::FEValues<2, 3>       fv(fem.mapping(), dofs.get_fe(), dealii::QGaussSimplex<2>(2),
                                    dealii::update_values | dealii::update_gradients | dealii::update_JxW_values);
    dealii::FullMatrix<double>                   local(3, 3), local_mass(3, 3);
    std::vector<dealii::types::global_dof_index> indices(3);
    for (const auto &cell : dofs.active_cell_iterators())
      {
        fv.reinit(cell);
        local      = 0;
        local_mass = 0;
        for (unsigned int q = 0; q < fv.n_quadrature_points; ++q)
          for (unsigned int i = 0; i < 3; ++i)
            for (unsigned int j = 0; j < 3; ++j)
              {
                local(i, j) += fv.shape_grad(i, q) * fv.shape_grad(j, q) * fv.JxW(q);
                local_mass(i, j) += fv.shape_value(i, q) * fv.shape_value(j, q) * fv.JxW(q);
              }
        cell->get_dof_indices(indices);
        fem.constraints().distribute_local_to_global(local, indices, condensed);
        fem.constraints().distribute_local_to_global(local_mass, indices, condensed_mass);
      }
    double block = 0, mass_block = 0, mass_scale = 0;
    for (unsigned int i = 0; i < fem.n_dofs(); ++i)
      {
        for (auto it = condensed.begin(i); it != condensed.end(i); ++it)
          if (it->column() < fem.n_dofs())
            block = std::max(block, std::abs(it->value() - fem.stiffness_matrix().el(i, it->column())));
        for (auto it = condensed_mass.begin(i); it != condensed_mass.end(i); ++it)
          if (it->column() < fem.n_dofs())
            {
              mass_block = std::max(mass_block, std::abs(it->value() - fem.mass_matrix().el(i, it->column())));
              mass_scale = std::max(mass_scale, std::abs(it->value()));
            }
      }
    check(name + ": K = deal.II's condensation of the sheets (copy = master)", block <= 1e-13 * largest,
          block / largest, "<= 1e-13");
    check(name + ": M = deal.II's condensation of the sheets", mass_block <= 1e-13 * mass_scale,
          mass_block / mass_scale, "<= 1e-13");
  }

  void foam_operators()
  {
    SurfaceMesh fan = three_films(6);
    jiggle(fan, 0.002);
    validate_and_orient(fan, "jiggled three films");
    foam_laplacian("three films at a border", fan);
    exact_identities("three films at a border", fan);

    SurfaceMesh cubes = double_cube(3);
    validate_and_orient(cubes, "double cube");
    jiggle(cubes, 0.02);
    foam_laplacian("double cube (closed bubbles)", cubes);
    exact_identities("double cube (closed bubbles)", cubes);

    // The junction graph of each.
    const JunctionGraph fan_graph(fan), cube_graph(cubes);
    check("three films: 3 films, 1 border of 6 edges, 2 junction vertices (border meets wire)",
          fan_graph.n_films() == 3 && fan_graph.n_borders == 1 && fan_graph.border_edges.size() == 6 &&
            fan_graph.junction_vertices.size() == 2,
          std::to_string(fan_graph.n_films()) + " films, " + std::to_string(fan_graph.n_borders) + " border(s), " +
            std::to_string(fan_graph.border_edges.size()) + " border edges, " +
            std::to_string(fan_graph.junction_vertices.size()) + " junction vertices");
    check("double cube: 3 films, 1 closed border of 12 edges, no junction vertex",
          cube_graph.n_films() == 3 && cube_graph.n_borders == 1 && cube_graph.border_edges.size() == 12 &&
            cube_graph.junction_vertices.empty(),
          std::to_string(cube_graph.n_films()) + " films, " + std::to_string(cube_graph.n_borders) + " border(s), " +
            std::to_string(cube_graph.border_edges.size()) + " border edges");
  }

  /// Per-bubble air volumes on a foam: exact for the polyhedra (the double
  /// cube's two unit cubes; on a jiggled, refined one, the same volumes as
  /// tetrahedra from each bubble's own centre).
  void foam_volumes()
  {
    SurfaceMesh cubes = double_cube(2);
    validate_and_orient(cubes, "double cube");
    for (auto &v : cubes.vertices)
      v += Tangent{{0.3, -1.7, 2.9}}; // volumes do not depend on the origin
    const auto exact = region_volumes(cubes);
    check("double cube: bubble volumes 1 and 1", std::abs(exact[1] - 1) < 1e-14 && std::abs(exact[2] - 1) < 1e-14,
          std::max(std::abs(exact[1] - 1), std::abs(exact[2] - 1)), "< 1e-14");

    jiggle(cubes, 0.05);
    refine_uniformly(cubes, 1);
    validate_and_orient(cubes, "refined jiggled double cube");
    const auto volume = region_volumes(cubes);
    double     worst  = 0;
    for (const int r : {1, 2})
      {
        dealii::Point<3> centre;
        unsigned int     count = 0;
        for (unsigned int t = 0; t < cubes.n_triangles(); ++t)
          if (cubes.regions[t][0] == r || cubes.regions[t][1] == r)
            for (const unsigned int v : cubes.triangles[t])
              {
                centre += cubes.vertices[v];
                ++count;
              }
        centre /= count;
        double tetrahedra = 0;
        for (unsigned int t = 0; t < cubes.n_triangles(); ++t)
          {
            const auto  &x = cubes.vertices;
            const auto  &v = cubes.triangles[t];
            const double det =
              dealii::cross_product_3d(x[v[0]] - centre, x[v[1]] - centre) * (x[v[2]] - centre) / 6;
            tetrahedra += (cubes.regions[t][0] == r ? det : 0) - (cubes.regions[t][1] == r ? det : 0);
          }
        worst = std::max(worst, std::abs(volume[r] - tetrahedra) / tetrahedra);
      }
    check("jiggled refined double cube: bubble volumes = tetrahedra from each bubble's centre", worst < 1e-13, worst,
          "< 1e-13");
  }

  /// A labelled mesh is checked against its geometry: every error is one
  /// line naming the triangle, edge or region.
  void foam_validation()
  {
    const auto expect_error = [](const std::string &name, const std::function<void()> &f, const std::string &needle) {
      try
        {
          f();
          check(name, false, "no error");
        }
      catch (const InputError &e)
        {
          const std::string what = e.what();
          std::cout << "  message: " << what << "\n";
          check(name, what.find(needle) != std::string::npos && what.find('\n') == std::string::npos,
                "one line containing '" + needle + "'");
        }
    };
    SurfaceMesh unlabelled = film_fan({0, 0, 0}, Tangent{{0, 0, 1}}, {0, 2, 4}, 1, 2, 2);
    unlabelled.regions.clear();
    expect_error("non-manifold edge without labels says how to supply them",
                 [&] { validate_and_orient(unlabelled, "fan"); }, "Face labels");

    SurfaceMesh cubes = double_cube(1);
    std::swap(cubes.regions[3][0], cubes.regions[3][1]);
    expect_error("labels that disagree with the orientation", [&] { validate_and_orient(cubes, "cubes"); },
                 "disagree");

    SurfaceMesh open = double_cube(1);
    open.triangles.erase(open.triangles.begin(), open.triangles.begin() + 2); // cube 1's face x = 0
    open.regions.erase(open.regions.begin(), open.regions.begin() + 2);
    expect_error("a bubble that is not closed", [&] { validate_and_orient(open, "open cubes"); }, "region 1 is not closed");

    SurfaceMesh twice = double_cube(1);
    twice.triangles.push_back(twice.triangles[5]);
    twice.regions.push_back(twice.regions[5]);
    expect_error("duplicate triangles", [&] { validate_and_orient(twice, "cubes"); }, "duplicates");

    SurfaceMesh inverted = double_cube(1);
    for (auto &r : inverted.regions)
      std::swap(r[0], r[1]);
    expect_error("labels inverted everywhere (negative volumes)", [&] { validate_and_orient(inverted, "cubes"); },
                 "disagree");

    // The face-label file of the authors' format, with an OBJ.
    const std::string obj = results_file("cubes.obj"), labels = results_file("cubes_flabel.txt");
    {
      const SurfaceMesh c = double_cube(1);
      std::ofstream     o(obj), l(labels);
      for (const auto &v : c.vertices)
        o << "v " << v[0] << " " << v[1] << " " << v[2] << "\n";
      for (const auto &t : c.triangles)
        o << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
      l << "3\n" << c.n_triangles() << "\n";
      for (const auto &r : c.regions)
        l << r[0] << " " << r[1] << "\n";
    }
    SurfaceMesh read = read_obj(obj);
    read.regions     = read_face_labels(labels, read.n_triangles());
    validate_and_orient(read, obj);
    const auto v = region_volumes(read);
    check("OBJ + face labels: two bubbles of volume 1", std::abs(v[1] - 1) < 1e-12 && std::abs(v[2] - 1) < 1e-12,
          v[1], "1");
    const std::string bad = results_file("bad_flabel.txt");
    std::ofstream(bad) << "3\n24\n1 0\n1 0\n1 x\n";
    expect_error("face-label file: malformed line", [&] { read_face_labels(bad, 24); }, "bad_flabel.txt:5");
    std::ofstream(bad) << "3\n23\n";
    expect_error("face-label file: wrong face count", [&] { read_face_labels(bad, 24); }, "bad_flabel.txt:2");
    std::ofstream(bad) << "3\n1\n1 7\n";
    expect_error("face-label file: region out of range", [&] { read_face_labels(bad, 1); }, "region 7");
    std::ofstream(bad) << "3\n2\n1 0\n";
    expect_error("face-label file: too short", [&] { read_face_labels(bad, 2); }, "ends");
  }
} // namespace

int main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  return run_cases(argc, argv,
                   {{"identities", identities},
                    {"volumes", volumes},
                    {"mean_curvature", mean_curvature},
                    {"generators", generators},
                    {"readers", readers},
                    {"foam_operators", foam_operators},
                    {"foam_volumes", foam_volumes},
                    {"foam_validation", foam_validation}});
}
