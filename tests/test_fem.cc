// Exact identities and convergence of the P1/P0 surface operators
// (MODEL.md section 1), and the mesh readers and generators they run on.

#include <deal.II/base/mpi.h>
#include <deal.II/lac/sparse_direct.h>

#include <lamella/base/errors.h>
#include <lamella/fem/surface_fem.h>
#include <lamella/mesh/generators.h>
#include <lamella/mesh/readers.h>

#include "test_support.h"

#include <fstream>
#include <random>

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
    SurfaceMesh mesh = rectangle({0, 0, 0}, Tangent{{0.1, 0.02, 0}}, Tangent{{0, 0.03, 0.09}}, n, n, {1, 2, 3, 4});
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
    SurfaceMesh rect = rectangle({1, 2, 3}, Tangent{{0, 0.1, 0}}, Tangent{{0, 0, 0.2}}, 4, 6, {1, 2, 3, 4});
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
} // namespace

int main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  return run_cases(argc, argv,
                   {{"identities", identities},
                    {"volumes", volumes},
                    {"mean_curvature", mean_curvature},
                    {"generators", generators},
                    {"readers", readers}});
}
