// Verification of semi-Lagrangian advection on static surfaces (paper
// section 4.2, doc/advection.md): exact translation of linear fields and
// clamping at wires, the order of the departure-point integration,
// solid-body rotation of a scalar blob (SL and BFECC) and of a tangent
// vector field against the exact parallel-transport solution, robustness
// under huge time steps and sliver triangles, and the cost per step.

#include <deal.II/base/mpi.h>
#include <deal.II/base/multithread_info.h>

#include <lamella/advection/semi_lagrangian.h>
#include <lamella/fem/surface_fem.h>
#include <lamella/mesh/generators.h>

#include "test_support.h"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <memory>
#include <random>

using namespace lamella;
using namespace lamella::testing;

namespace
{
  using Location = SurfaceTracer::Location;

  /// A mesh and its FE space (which keeps a pointer to the mesh).
  struct Surface
  {
    SurfaceMesh                 mesh;
    std::unique_ptr<SurfaceFEM> fem;
  };

  std::unique_ptr<Surface> make(SurfaceMesh mesh, const std::string &what)
  {
    auto s  = std::make_unique<Surface>();
    s->mesh = std::move(mesh);
    validate_and_orient(s->mesh, what);
    s->fem = std::make_unique<SurfaceFEM>(s->mesh);
    return s;
  }

  std::unique_ptr<Surface> sphere(unsigned int frequency, double radius = 1)
  {
    return make(icosphere({0, 0, 0}, radius, frequency), "icosphere");
  }

  dealii::Point<3> centroid(const SurfaceMesh &mesh, unsigned int t)
  {
    const auto &v = mesh.triangles[t];
    return dealii::Point<3>((mesh.vertices[v[0]] + mesh.vertices[v[1]] + mesh.vertices[v[2]]) / 3.);
  }

  Tangent project(const Tangent &v, const Tangent &n) { return v - (v * n) * n; }

  /// P0 field f(centroid) projected into each triangle's plane.
  std::vector<Tangent> cell_field(const Surface &s, const std::function<Tangent(const dealii::Point<3> &)> &f)
  {
    std::vector<Tangent> w(s.mesh.n_triangles());
    for (unsigned int t = 0; t < w.size(); ++t)
      w[t] = project(f(centroid(s.mesh, t)), s.fem->cell_normals()[t]);
    return w;
  }

  /// sqrt(sum |T| |a_T - b_T|^2).
  double l2(const Surface &s, const std::vector<Tangent> &a, const std::vector<Tangent> &b)
  {
    double sum = 0;
    for (unsigned int t = 0; t < a.size(); ++t)
      sum += s.fem->cell_areas()[t] * (a[t] - b[t]).norm_square();
    return std::sqrt(sum);
  }

  double l2(const Surface &s, const Vector &e) { return std::sqrt(s.fem->mass_matrix().matrix_norm_square(e)); }

  /// Extra table columns: the tables print them with 4 decimals.
  std::vector<double> ratio(const std::vector<double> &a, const std::vector<double> &b)
  {
    std::vector<double> r(a.size());
    for (unsigned int k = 0; k < a.size(); ++k)
      r[k] = a[k] / b[k];
    return r;
  }
  std::vector<double> percent(std::vector<double> a)
  {
    for (double &x : a)
      x *= 100;
    return a;
  }

  bool valid(const Location &L, unsigned int n_triangles)
  {
    const auto &b = L.barycentric;
    return L.triangle < n_triangles && b[0] >= 0 && b[1] >= 0 && b[2] >= 0 &&
           std::abs(b[0] + b[1] + b[2] - 1) < 1e-14;
  }

  // ---------------------------------------------------------------------
  // 1. Translation on a flat, tilted rectangle.

  struct Rectangle
  {
    dealii::Point<3> origin{0.01, -0.02, 0.03};
    Tangent          u{{0.08, 0.06, 0}}, v{{0, 0, 0.08}}; // 10 cm x 8 cm, orthogonal, tilted
    double           lu = 0.1, lv = 0.08;
    unsigned int     nu = 40, nv = 32;

    std::unique_ptr<Surface> mesh() const
    {
      return make(rectangle(origin, u, v, nu, nv, {{1, 2, 3, 4}}), "rectangle");
    }
    // Plane coordinates in metres and back.
    std::array<double, 2> st(const dealii::Point<3> &x) const
    {
      return {{(x - origin) * u / lu, (x - origin) * v / lv}};
    }
    dealii::Point<3> at(double s, double t) const { return origin + (s / lu) * u + (t / lv) * v; }
  };

  void translation()
  {
    const Rectangle R;
    const auto      S = R.mesh();
    const double    h = R.lu / R.nu; // 2.5 mm cells
    SemiLagrangianAdvection advection(*S->fem);

    const auto linear = [&](const dealii::Point<3> &x) {
      const auto c = R.st(x);
      return 1 + 30 * c[0] - 20 * c[1];
    };
    Vector f(S->mesh.n_vertices());
    for (unsigned int i = 0; i < f.size(); ++i)
      f[i] = linear(S->mesh.vertices[i]);

    // Directions in plane coordinates: generic, along the grid's edges,
    // along the cell diagonals (edges too), and through vertices across
    // triangle interiors (1 cell across, 2 up); both senses.
    const std::vector<std::pair<std::string, std::array<double, 2>>> directions = {
      {"generic", {{0.83, 0.31}}},      {"along edges", {{1, 0}}},
      {"along diagonals", {{-h, -h}}},  {"through vertices", {{h, 2 * h}}},
      {"generic reversed", {{-0.6, 0.45}}}};
    for (const auto &[name, dir] : directions)
      {
        const double norm = std::hypot(dir[0], dir[1]);
        const double speed = 0.02; // m/s
        const double dt    = 2.7 * h / speed;
        const double su = speed * dir[0] / norm, sv = speed * dir[1] / norm;
        const Tangent U = (su / R.lu) * R.u + (sv / R.lv) * R.v;

        advection.prepare(std::vector<Tangent>(S->mesh.n_triangles(), U), dt,
                          AdvectionScheme::semi_lagrangian);
        Vector out;
        advection.advect(f, out);

        double interior_error = 0, clamp_error = 0, outside = 0, bfecc_error = 0;
        unsigned int n_interior = 0, n_clamped = 0, invalid = 0;
        for (unsigned int i = 0; i < f.size(); ++i)
          {
            const auto  &x = S->mesh.vertices[i];
            const auto   c = R.st(x);
            const double ds = -su * dt, dv = -sv * dt; // exact displacement
            const auto  &L = advection.vertex_departures()[i];
            invalid += !valid(L, S->mesh.n_triangles());
            const dealii::Point<3> p  = advection.tracer().position(L);
            const auto             pc = R.st(p);
            outside = std::max({outside, -pc[0], pc[0] - R.lu, -pc[1], pc[1] - R.lv,
                                std::abs((p - R.origin) * dealii::cross_product_3d(R.u, R.v)) /
                                  (R.lu * R.lv)});
            // Where the straight path back first meets the boundary.
            double sigma = 1;
            if (ds < 0)
              sigma = std::min(sigma, c[0] / -ds);
            if (ds > 0)
              sigma = std::min(sigma, (R.lu - c[0]) / ds);
            if (dv < 0)
              sigma = std::min(sigma, c[1] / -dv);
            if (dv > 0)
              sigma = std::min(sigma, (R.lv - c[1]) / dv);
            sigma = std::max(sigma, 0.);
            const dealii::Point<3> expected = R.at(c[0] + sigma * ds, c[1] + sigma * dv);
            if (sigma == 1)
              {
                ++n_interior;
                interior_error = std::max(interior_error, std::abs(out[i] - linear(expected)));
              }
            else
              {
                ++n_clamped;
                clamp_error = std::max(clamp_error, (p - expected).norm() / h);
              }
          }

        // BFECC is exact wherever no trace of its three passes is clamped.
        advection.prepare(std::vector<Tangent>(S->mesh.n_triangles(), U), dt, AdvectionScheme::bfecc);
        advection.advect(f, out);
        unsigned int n_far = 0;
        const double margin = 2 * speed * dt + 2 * h;
        for (unsigned int i = 0; i < f.size(); ++i)
          {
            const auto c = R.st(S->mesh.vertices[i]);
            if (c[0] > margin && c[0] < R.lu - margin && c[1] > margin && c[1] < R.lv - margin)
              {
                ++n_far;
                const dealii::Point<3> expected = R.at(c[0] - su * dt, c[1] - sv * dt);
                bfecc_error = std::max(bfecc_error, std::abs(out[i] - linear(expected)));
              }
          }

        // A uniform P0 vector field stays exactly uniform (both schemes).
        const Tangent        W = (0.3 / R.lu) * R.u - (0.7 / R.lv) * R.v;
        std::vector<Tangent> w(S->mesh.n_triangles(), W), w_out;
        double               vector_error = 0;
        for (const auto scheme : {AdvectionScheme::semi_lagrangian, AdvectionScheme::bfecc})
          {
            advection.prepare(std::vector<Tangent>(S->mesh.n_triangles(), U), dt, scheme);
            advection.advect(w, w_out);
            for (const auto &x : w_out)
              vector_error = std::max(vector_error, (x - W).norm() / W.norm());
          }

        std::printf("  %s: %u vertices with interior departure, %u clamped at wires, "
                    "%u checked for BFECC\n", name.c_str(), n_interior, n_clamped, n_far);
        check("translation " + name + ": SL of a linear field, max error (interior departures)",
              interior_error <= 1e-12 && n_interior > 100, interior_error, "<= 1e-12");
        check("translation " + name + ": clamped departures on the boundary crossing, max |p - p*| / h",
              clamp_error <= 1e-10 && n_clamped > 10, clamp_error, "<= 1e-10");
        check("translation " + name + ": departures inside the rectangle, max excursion [m]",
              outside <= 1e-14 && invalid == 0, outside, "<= 1e-14, valid barycentrics");
        check("translation " + name + ": BFECC of a linear field away from wires, max error",
              bfecc_error <= 1e-12 && n_far > 20, bfecc_error, "<= 1e-12");
        check("translation " + name + ": uniform P0 vector field, max relative error (SL, BFECC)",
              vector_error <= 1e-12, vector_error, "<= 1e-12");
      }
  }

  // ---------------------------------------------------------------------
  // 2. Order of the departure points.

  void trajectory()
  {
    // Plane rotation about the centre of a unit square: the reconstructed
    // velocity is exactly linear inside (centrally symmetric vertex rings),
    // so the departure error is the midpoint rule's, (Omega dt)^3 r / 6.
    {
      const auto S = make(rectangle({0, 0, 0}, Tangent{{1, 0, 0}}, Tangent{{0, 1, 0}}, 64, 64, {{1, 2, 3, 4}}),
                          "unit square");
      const dealii::Point<3> c(0.5, 0.5, 0);
      const Tangent          omega{{0, 0, 1}};
      const auto u = cell_field(*S, [&](const dealii::Point<3> &x) { return dealii::cross_product_3d(omega, x - c); });
      SemiLagrangianAdvection advection(*S->fem);
      std::vector<double>     dts, err, euler_like; // the last: error / theory
      for (const double dt : {0.4, 0.2, 0.1, 0.05, 0.025})
        {
          advection.prepare(u, dt, AdvectionScheme::semi_lagrangian);
          double e = 0;
          for (unsigned int i = 0; i < S->mesh.n_vertices(); ++i)
            {
              const Tangent r = S->mesh.vertices[i] - c;
              if (r.norm() > 0.3)
                continue;
              const Tangent exact = std::cos(dt) * r + std::sin(dt) * dealii::cross_product_3d(r, omega);
              e = std::max(e, (advection.tracer().position(advection.vertex_departures()[i]) - (c + exact)).norm());
            }
          dts.push_back(1 / dt);
          err.push_back(e);
          euler_like.push_back(e / (std::pow(dt, 3) * 0.3 / 6));
        }
      const auto p = convergence_table("Departure points, plane rotation (Omega = 1/s, r <= 0.3 m, 64x64): max error [m] vs 1/dt",
                                       "advection_trajectory_plane.csv", "1/dt", dts, err,
                                       {{"error/((Omega dt)^3 r/6)", euler_like}});
      check("plane rotation: departure error order in dt (local, midpoint rule)", p.back() > 2.9, p.back(), "> 2.9 (3)");
      check("plane rotation: departure error matches (Omega dt)^3 r/6 at dt = 0.1",
            std::abs(euler_like[2] - 1) < 0.05, euler_like[2], "1 +- 0.05");
    }

    // Sphere, one step at a fixed CFL: error of the departure point
    // (projected onto the sphere) relative to the step's displacement.
    {
      std::vector<double> n, err, rms_err;
      const Tangent       axis = Tangent{{1, 2, 3}} / std::sqrt(14.);
      for (const unsigned int f : {8u, 16u, 32u, 64u})
        {
          const auto   S  = sphere(f);
          const double dt = 0.4 / f; // Omega = 1: displacement <= 0.4/f ~ 0.4 h
          const auto   u  = cell_field(*S, [&](const dealii::Point<3> &x) { return dealii::cross_product_3d(axis, x); });
          SemiLagrangianAdvection advection(*S->fem);
          advection.prepare(u, dt, AdvectionScheme::semi_lagrangian);
          double e = 0, rms = 0;
          for (unsigned int i = 0; i < S->mesh.n_vertices(); ++i)
            {
              const Tangent x = S->mesh.vertices[i];
              const Tangent along = (x * axis) * axis, r = x - along;
              const Tangent exact = along + std::cos(dt) * r - std::sin(dt) * dealii::cross_product_3d(axis, r);
              Tangent       p     = advection.tracer().position(advection.vertex_departures()[i]);
              p /= p.norm();
              e = std::max(e, (p - exact).norm() / dt);
              rms += (p - exact).norm_square() / (dt * dt);
            }
          n.push_back(f);
          err.push_back(e);
          rms_err.push_back(std::sqrt(rms / S->mesh.n_vertices()));
        }
      const auto p = convergence_table("Departure points, sphere rotation (R = 1, Omega = 1), one step at CFL ~0.4: "
                                       "max error / (Omega R dt)",
                                       "advection_trajectory_sphere.csv", "frequency", n, err);
      const auto q = convergence_table("... RMS over the vertices", "advection_trajectory_sphere_rms.csv", "frequency",
                                       n, rms_err);
      check("sphere rotation: max relative departure error order in h (fixed CFL)", p.back() > 1.8, p.back(), "> 1.8 (2)");
      check("sphere rotation: RMS relative departure error order in h (fixed CFL)", q.back() > 1.8, q.back(), "> 1.8 (2)");
    }
  }

  // ---------------------------------------------------------------------
  // 3. Solid-body rotation of a scalar blob.

  const Tangent rotation_axis = Tangent{{1, 2, 3}} / std::sqrt(14.);

  std::vector<Tangent> rotation(const Surface &s, double omega)
  {
    return cell_field(s, [&](const dealii::Point<3> &x) { return omega * dealii::cross_product_3d(rotation_axis, x); });
  }

  void rotation_scalar()
  {
    // A Gaussian cap on the great circle the rotation moves fastest.
    Tangent c = dealii::cross_product_3d(rotation_axis, Tangent{{0, 0, 1}});
    c /= c.norm();
    const double sigma = 0.35;
    std::vector<double> n, sl, bfecc, bfecc_free, sl_mass, bfecc_mass, steps;
    for (const unsigned int f : {8u, 16u, 32u, 64u})
      {
        const auto   S = sphere(f);
        const unsigned int N = 4 * f; // Courant number ~1.5 at the equator
        const double omega = 2 * M_PI, dt = 1.0 / N;
        Vector       h0(S->mesh.n_vertices());
        for (unsigned int i = 0; i < h0.size(); ++i)
          h0[i] = std::exp(-(S->mesh.vertices[i] - c).norm_square() / (2 * sigma * sigma));
        const double norm = l2(*S, h0), mass = S->fem->integrate(h0);
        SemiLagrangianAdvection advection(*S->fem);
        const auto              u = rotation(*S, omega);
        const auto run = [&](AdvectionScheme scheme, bool limiter, double &mass_change) {
          advection.prepare(u, dt, scheme, limiter); // steady velocity: the traces stay
          Vector h = h0;
          for (unsigned int k = 0; k < N; ++k)
            advection.advect(h, h);
          mass_change = S->fem->integrate(h) / mass - 1;
          h -= h0;
          return l2(*S, h) / norm;
        };
        double m1, m2, m3;
        n.push_back(f);
        steps.push_back(N);
        sl.push_back(run(AdvectionScheme::semi_lagrangian, true, m1));
        bfecc.push_back(run(AdvectionScheme::bfecc, true, m2));
        bfecc_free.push_back(run(AdvectionScheme::bfecc, false, m3));
        sl_mass.push_back(m1);
        bfecc_mass.push_back(m2);
      }
    const auto p_sl = convergence_table("Solid-body rotation of a Gaussian cap (sigma = 0.35 R), one turn in 4f steps: "
                                        "relative L2 error, semi-Lagrangian",
                                        "advection_rotation_sl.csv", "frequency", n, sl,
                                        {{"steps", steps}, {"mass_change_%", percent(sl_mass)}});
    const auto p_bf = convergence_table("... BFECC with limiter", "advection_rotation_bfecc.csv", "frequency", n, bfecc,
                                        {{"steps", steps}, {"mass_change_%", percent(bfecc_mass)}});
    const auto p_bn = convergence_table("... BFECC without limiter", "advection_rotation_bfecc_unlimited.csv",
                                        "frequency", n, bfecc_free);
    // Semi-Lagrangian at fixed CFL is first order (interpolation error
    // h^2 per step, 1/h steps), approached from below (0.72, 0.82, 0.90
    // measured). The order alone had a 0.2 % margin and would pass a scheme
    // that is first order but much less accurate: the error itself is
    // bounded too, 10 % above the measured 6.18e-2.
    check("rotation: SL order (fixed CFL) approaches 1 from below",
          p_sl.back() > 0.85 && p_sl.back() < 1.1 && p_sl[p_sl.size() - 2] < p_sl.back(), p_sl.back(),
          "0.85 .. 1.1, rising");
    check("rotation: SL error after one turn, f = 64", sl.back() < 0.068, sl.back(), "< 0.068 (measured 0.0618)");
    check("rotation: BFECC order (fixed CFL)", p_bf.back() > 1.8, p_bf.back(), "> 1.8");
    check("rotation: unlimited BFECC order", p_bn.back() > 1.8, p_bn.back(), "> 1.8");
    check("rotation: BFECC error / SL error on the finest mesh", bfecc.back() < 0.2 * sl.back(),
          bfecc.back() / sl.back(), "< 0.2");
  }

  // ---------------------------------------------------------------------
  // 4. The rotation field transported by the rotation.

  /// Exact solution of dw/dt + nabla_u w = 0 (parallel transport along the
  /// circles of latitude) for w(0) = u = Omega x X: on a latitude circle the
  /// path's tangent turns against a parallel vector at the rate
  /// Omega . n, so w(t) is u rotated about n by -t Omega . n.
  std::vector<Tangent> transported_rotation(const Surface &s, const std::vector<Tangent> &u, double omega, double t)
  {
    std::vector<Tangent> w(u.size());
    for (unsigned int k = 0; k < u.size(); ++k)
      {
        const Tangent &n   = s.fem->cell_normals()[k];
        const double   psi = -t * omega * (rotation_axis * n);
        w[k] = std::cos(psi) * u[k] + std::sin(psi) * dealii::cross_product_3d(n, u[k]);
      }
    return w;
  }

  void rotation_vector()
  {
    // Per scheme (SL, BFECC, BFECC without limiter): error after one step
    // and after one turn against the exact solution, and the magnitude
    // error || |w| - |u| || after one turn (the exact |w| is |u|).
    std::vector<double> n, steady;
    std::vector<double> one[3], turn[3], magnitude[3];
    for (const unsigned int f : {8u, 16u, 32u, 64u})
      {
        const auto         S = sphere(f);
        const unsigned int N = 4 * f;
        const double       omega = 2 * M_PI, dt = 1.0 / N;
        const auto         u     = rotation(*S, omega);
        const double       norm  = l2(*S, u, std::vector<Tangent>(u.size()));
        SemiLagrangianAdvection advection(*S->fem);
        for (unsigned int s = 0; s < 3; ++s)
          {
            advection.prepare(u, dt, s == 0 ? AdvectionScheme::semi_lagrangian : AdvectionScheme::bfecc, s != 2);
            std::vector<Tangent> w = u;
            advection.advect(w, w);
            one[s].push_back(l2(*S, w, transported_rotation(*S, u, omega, dt)) / norm);
            for (unsigned int k = 1; k < N; ++k)
              advection.advect(w, w);
            turn[s].push_back(l2(*S, w, transported_rotation(*S, u, omega, 1.0)) / norm);
            double sum = 0;
            for (unsigned int k = 0; k < u.size(); ++k)
              sum += S->fem->cell_areas()[k] * std::pow(w[k].norm() - u[k].norm(), 2);
            magnitude[s].push_back(std::sqrt(sum) / norm);
            if (s == 0)
              steady.push_back(l2(*S, w, u) / norm);
          }
        n.push_back(f);
      }
    auto p = convergence_table("Rotation field Omega x X transported by the rotation: relative L2 error after ONE step "
                               "(4f steps per turn) vs the exact solution, SL",
                               "advection_vector_one_step.csv", "frequency", n, one[0],
                               {{"BFECC_error/SL_error", ratio(one[1], one[0])}});
    check("vector transport, one step: SL error order", p.back() > 1.8, p.back(), "> 1.8");
    check("vector transport, one step: SL error on f=64", one[0].back() < 1e-3, one[0].back(), "< 1e-3");
    p = convergence_table("... after one full turn vs exact, SL", "advection_vector_turn_sl.csv", "frequency", n,
                          turn[0], {{"vs_initial_field", steady}, {"magnitude_error_%", percent(magnitude[0])}});
    check("vector transport, one turn: SL error order", p.back() > 0.75, p.back(), "> 0.75");
    check("vector transport, one turn: the field is not the initial one (holonomy), on f=64",
          steady.back() > 1, steady.back(), "> 1 (exact: 1.37)");
    p = convergence_table("... after one full turn vs exact, BFECC with limiter", "advection_vector_turn_bfecc.csv",
                          "frequency", n, turn[1], {{"magnitude_error_%", percent(magnitude[1])}});
    // BFECC on P0 vectors is asymptotically first order: centroids are not
    // centres of symmetry of the mesh, so the forward and backward
    // interpolation errors do not cancel as they do at vertices (measured
    // on a flat structured mesh too, see doc/advection.md). It still cuts
    // the error by two orders of magnitude here.
    check("vector transport, one turn: BFECC error order (f=32 -> 64)", p.back() > 1.1, p.back(), "> 1.1");
    check("vector transport, one turn: BFECC error / SL error on f=64", turn[1].back() < 0.03 * turn[0].back(),
          turn[1].back() / turn[0].back(), "< 0.03");
    const auto pm = orders(n, magnitude[1]);
    check("vector transport, one turn: BFECC magnitude error order", pm.back() > 1.6, pm.back(), "> 1.6");
    check("vector transport, one turn: BFECC magnitude error on f=64", magnitude[1].back() < 1e-3,
          magnitude[1].back(), "< 1e-3");
    p = convergence_table("... after one full turn vs exact, BFECC without limiter",
                          "advection_vector_turn_bfecc_unlimited.csv", "frequency", n, turn[2],
                          {{"magnitude_error_%", percent(magnitude[2])}});
    check("vector transport, one turn: the limiter costs little accuracy (limited / unlimited error, f=64)",
          turn[1].back() < 1.1 * turn[2].back(), turn[1].back() / turn[2].back(), "< 1.1");
  }

  // ---------------------------------------------------------------------
  // 4b. Why BFECC is second order for P1 but first order for P0.

  /// One step of a uniform translation (Courant number 1.3) of
  /// sin(3x) cos(2y) on a flat structured unit square: the one-step error
  /// of BFECC is O(h^3) at vertices (the mesh is point-symmetric about
  /// every vertex, so the forward and backward interpolation errors
  /// cancel), but only O(h^2) at centroids, which are no centres of
  /// symmetry. Over a fixed time (1/h steps) that is order 2 vs order 1.
  void bfecc_symmetry()
  {
    const auto F = [](const Tangent &x) { return std::sin(3 * x[0]) * std::cos(2 * x[1]); };
    std::vector<double> n, p1_sl, p1_bf, p0_sl, p0_bf;
    for (const unsigned int N : {16u, 32u, 64u, 128u})
      {
        const auto S = make(rectangle({0, 0, 0}, Tangent{{1, 0, 0}}, Tangent{{0, 1, 0}}, N, N, {{1, 2, 3, 4}}),
                            "unit square");
        Tangent    U{{0.83, 0.31, 0}};
        U /= U.norm();
        const double dt = 1.3 / N;
        const auto   inside = [](const Tangent &x) { return x[0] > 0.2 && x[0] < 0.8 && x[1] > 0.2 && x[1] < 0.8; };
        Vector       f(S->mesh.n_vertices()), out;
        for (unsigned int i = 0; i < f.size(); ++i)
          f[i] = F(S->mesh.vertices[i]);
        std::vector<Tangent> w(S->mesh.n_triangles()), w_out;
        for (unsigned int t = 0; t < w.size(); ++t)
          w[t] = Tangent{{F(centroid(S->mesh, t)), 0, 0}};
        SemiLagrangianAdvection advection(*S->fem);
        for (const auto scheme : {AdvectionScheme::semi_lagrangian, AdvectionScheme::bfecc})
          {
            advection.prepare(std::vector<Tangent>(w.size(), U), dt, scheme, false);
            advection.advect(f, out);
            advection.advect(w, w_out);
            double e1 = 0, e0 = 0;
            for (unsigned int i = 0; i < f.size(); ++i)
              if (inside(S->mesh.vertices[i]))
                e1 = std::max(e1, std::abs(out[i] - F(S->mesh.vertices[i] - dt * U)));
            for (unsigned int t = 0; t < w.size(); ++t)
              if (inside(centroid(S->mesh, t)))
                e0 = std::max(e0, (w_out[t] - Tangent{{F(centroid(S->mesh, t) - dt * U), 0, 0}}).norm());
            (scheme == AdvectionScheme::bfecc ? p1_bf : p1_sl).push_back(e1);
            (scheme == AdvectionScheme::bfecc ? p0_bf : p0_sl).push_back(e0);
          }
        n.push_back(N);
      }
    const auto p1 = convergence_table("One step of translation (CFL 1.3) on a flat structured square, max error: "
                                      "BFECC at vertices (P1 scalar)",
                                      "advection_bfecc_p1_step.csv", "cells_per_side", n, p1_bf,
                                      {{"SL_error/BFECC_error", ratio(p1_sl, p1_bf)}});
    const auto p0 = convergence_table("... BFECC at centroids (P0 vector)", "advection_bfecc_p0_step.csv",
                                      "cells_per_side", n, p0_bf, {{"SL_error/BFECC_error", ratio(p0_sl, p0_bf)}});
    check("BFECC one-step error order at vertices", p1.back() > 2.7, p1.back(), "> 2.7 (3)");
    check("BFECC one-step error order at centroids", p0.back() > 1.8, p0.back(), "> 1.8 (2)");
    check("BFECC reduces the one-step P0 error", p0_bf.back() < 0.2 * p0_sl.back(), p0_bf.back() / p0_sl.back(),
          "< 0.2");
  }

  // ---------------------------------------------------------------------
  // 5. Robustness.

  std::mt19937 random_engine(4242);

  /// A 16 x 16 unit square where every third interior vertex is moved to
  /// within 1e-6 cells of its right neighbour: slivers of aspect 1e6.
  std::unique_ptr<Surface> sliver_square()
  {
    const unsigned int n    = 16;
    SurfaceMesh        mesh = rectangle({0, 0, 0}, Tangent{{0.1, 0, 0}}, Tangent{{0, 0.1, 0}}, n, n, {{1, 2, 3, 4}});
    for (unsigned int j = 1; j < n; j += 3)
      for (unsigned int i = 1; i + 1 < n; i += 3)
        mesh.vertices[j * (n + 1) + i][0] += (1 - 1e-6) * 0.1 / n;
    return make(mesh, "sliver square");
  }

  void check_robust(const std::string &name, const Surface &S, double speed, double dt, unsigned int cap,
                    unsigned int expect_crossings)
  {
    std::uniform_real_distribution<double> r(-1, 1);
    std::vector<Tangent> u(S.mesh.n_triangles()), w(S.mesh.n_triangles());
    for (unsigned int t = 0; t < u.size(); ++t)
      {
        u[t] = speed * project(Tangent{{r(random_engine), r(random_engine), r(random_engine)}}, S.fem->cell_normals()[t]);
        w[t] = project(Tangent{{r(random_engine), r(random_engine), r(random_engine)}}, S.fem->cell_normals()[t]);
      }
    Vector h(S.mesh.n_vertices());
    for (auto &x : h)
      x = r(random_engine);
    const double h_min = *std::min_element(h.begin(), h.end()), h_max = *std::max_element(h.begin(), h.end());
    double w_max = 0;
    for (const auto &x : w)
      w_max = std::max(w_max, x.norm());

    SemiLagrangianAdvection advection(*S.fem, cap);
    for (const auto scheme : {AdvectionScheme::semi_lagrangian, AdvectionScheme::bfecc})
      for (const bool limiter : {true, false})
        {
          if (scheme == AdvectionScheme::semi_lagrangian && !limiter)
            continue;
          const std::string what = name + (scheme == AdvectionScheme::bfecc ? (limiter ? ", BFECC" : ", BFECC unlimited") : ", SL");
          const auto t0 = std::chrono::steady_clock::now();
          advection.prepare(u, dt, scheme, limiter);
          Vector               out;
          std::vector<Tangent> w_out;
          advection.advect(h, out);
          advection.advect(w, w_out);
          const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
          const auto  &st = advection.statistics();
          unsigned int invalid = 0;
          for (const auto *traces : {&advection.vertex_departures(), &advection.cell_departures(),
                                     &advection.vertex_arrivals(), &advection.cell_arrivals()})
            for (const auto &L : *traces)
              invalid += !valid(L, S.mesh.n_triangles());
          bool   finite = true;
          double excess = 0, w_excess = 0, normal = 0;
          for (const double x : out)
            {
              finite = finite && std::isfinite(x);
              excess = std::max({excess, x - h_max, h_min - x});
            }
          for (unsigned int t = 0; t < w_out.size(); ++t)
            {
              finite   = finite && std::isfinite(w_out[t].norm());
              w_excess = std::max(w_excess, w_out[t].norm() - w_max);
              normal   = std::max(normal, std::abs(w_out[t] * S.fem->cell_normals()[t]));
            }
          std::printf("  %s: %u traces, crossings max %u mean %.1f, %u capped, %u at wires, %.1f ms\n",
                      what.c_str(), st.traces, st.max_crossings, st.mean_crossings, st.capped,
                      st.stopped_at_wire, ms);
          check(what + ": all traces valid, all values finite", invalid == 0 && finite, invalid, "0 invalid");
          check(what + ": vectors in their triangle's plane, max |w.n| / |w|max", normal <= 1e-14 * w_max,
                normal / w_max, "<= 1e-14");
          if (limiter)
            {
              check(what + ": scalar within the input's range, max excess", excess <= 1e-14, excess, "<= 1e-14");
              check(what + ": |vector| <= max input |vector|, max excess", w_excess <= 1e-14 * w_max, w_excess,
                    "<= 1e-14 |w|max");
            }
          if (scheme == AdvectionScheme::semi_lagrangian)
            check(what + ": the longest trace crosses many triangles", st.max_crossings >= expect_crossings,
                  st.max_crossings, ">= " + std::to_string(expect_crossings));
        }
  }

  void robustness()
  {
    const auto ball = sphere(16);
    // Vertex averages of random vectors are ~0.3: traces ~3 sphere radii.
    check_robust("sphere f=16, random velocity, dt = 10 R/|u|", *ball, 1.0, 10.0, 4096, 200);
    check_robust("sphere f=16, same with a cap of 50 crossings", *ball, 1.0, 10.0, 50, 50);
    const auto square = make(rectangle({0, 0, 0}, Tangent{{0.1, 0.02, 0}}, Tangent{{0, 0.03, 0.09}}, 24, 24, {{1, 2, 3, 4}}),
                             "tilted square");
    check_robust("tilted square 24x24, random velocity, dt = 100 L/|u|", *square, 1.0, 10.0, 4096, 20);
    const auto slivers = sliver_square();
    check_robust("sliver square, random velocity", *slivers, 1.0, 10.0, 4096, 10);

    // Translation stays exact on the slivers; the path runs through them.
    for (const auto &dir : {Tangent{{1, 0.37, 0}}, Tangent{{1, 0, 0}}, Tangent{{-1, -1, 0}}, Tangent{{1, 2, 0}}})
      {
        const Tangent U = 0.01 * dir / dir.norm();
        SemiLagrangianAdvection advection(*slivers->fem);
        advection.prepare(std::vector<Tangent>(slivers->mesh.n_triangles(), U), 0.35, AdvectionScheme::semi_lagrangian);
        Vector f(slivers->mesh.n_vertices()), out;
        for (unsigned int i = 0; i < f.size(); ++i)
          f[i] = 1 + 30 * slivers->mesh.vertices[i][0] - 20 * slivers->mesh.vertices[i][1];
        advection.advect(f, out);
        double e = 0;
        for (unsigned int i = 0; i < f.size(); ++i)
          {
            const Tangent y = slivers->mesh.vertices[i] - 0.35 * U;
            if (y[0] > 0 && y[0] < 0.1 && y[1] > 0 && y[1] < 0.1)
              e = std::max(e, std::abs(out[i] - (1 + 30 * y[0] - 20 * y[1])));
          }
        check("sliver square: translation of a linear field along (" + std::to_string(dir[0]) + "," +
                std::to_string(dir[1]) + "), max error",
              e <= 1e-11, e, "<= 1e-11");
      }

    // A non-finite velocity in one triangle: every trace still ends
    // somewhere; values stay finite.
    {
      auto u = rotation(*ball, 1.0);
      u[17] = Tangent{{NAN, 0, 0}};
      SemiLagrangianAdvection advection(*ball->fem);
      advection.prepare(u, 0.05, AdvectionScheme::bfecc);
      Vector h(ball->mesh.n_vertices()), out;
      h = 1;
      advection.advect(h, out);
      bool finite = true;
      for (const double x : out)
        finite = finite && std::isfinite(x);
      check("a NaN velocity in one triangle: advected values finite", finite, 0, "finite");
    }
  }

  // ---------------------------------------------------------------------
  // 6. Cost per step.

  void timing()
  {
    const auto   S = sphere(46); // 21162 vertices, 42320 triangles
    const double h = 1.1 / 46;
    const auto   u = rotation(*S, 1.0);
    std::printf("  icosphere f=46: %u vertices, %u triangles, %u threads\n", S->mesh.n_vertices(),
                S->mesh.n_triangles(), dealii::MultithreadInfo::n_threads());
    Vector h0(S->mesh.n_vertices()), out;
    for (unsigned int i = 0; i < h0.size(); ++i)
      h0[i] = S->mesh.vertices[i][0];
    std::vector<Tangent> w_out;

    const auto t_build = std::chrono::steady_clock::now();
    SemiLagrangianAdvection advection(*S->fem);
    const double build = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_build).count();
    std::printf("  constructor (adjacency, frames): %.2f ms\n", build);

    std::vector<double> cfl_col, sl_ms, bf_ms, sl_prep, bf_prep, mean_cross;
    for (const double cfl : {0.5, 1.0, 2.0, 4.0})
      {
        const double dt = cfl * h;
        for (const auto scheme : {AdvectionScheme::semi_lagrangian, AdvectionScheme::bfecc})
          {
            const unsigned int reps = 20;
            double             prep = 0, total = 0;
            for (unsigned int k = 0; k < reps + 2; ++k)
              {
                const auto t0 = std::chrono::steady_clock::now();
                advection.prepare(u, dt, scheme);
                const auto t1 = std::chrono::steady_clock::now();
                advection.advect(h0, out);
                advection.advect(u, w_out);
                const auto t2 = std::chrono::steady_clock::now();
                if (k >= 2)
                  {
                    prep += std::chrono::duration<double, std::milli>(t1 - t0).count() / reps;
                    total += std::chrono::duration<double, std::milli>(t2 - t0).count() / reps;
                  }
              }
            (scheme == AdvectionScheme::semi_lagrangian ? sl_ms : bf_ms).push_back(total);
            (scheme == AdvectionScheme::semi_lagrangian ? sl_prep : bf_prep).push_back(prep);
            if (scheme == AdvectionScheme::semi_lagrangian)
              mean_cross.push_back(advection.statistics().mean_crossings);
          }
        cfl_col.push_back(cfl);
      }
    dealii::ConvergenceTable table;
    for (unsigned int k = 0; k < cfl_col.size(); ++k)
      {
        table.add_value("CFL", cfl_col[k]);
        table.add_value("mean_crossings", mean_cross[k]);
        table.add_value("SL_prepare_ms", sl_prep[k]);
        table.add_value("SL_total_ms", sl_ms[k]);
        table.add_value("BFECC_prepare_ms", bf_prep[k]);
        table.add_value("BFECC_total_ms", bf_ms[k]);
      }
    for (const auto *c : {"mean_crossings", "SL_prepare_ms", "SL_total_ms", "BFECC_prepare_ms", "BFECC_total_ms"})
      table.set_precision(c, 3);
    std::cout << "\nms per prepare + advect(scalar) + advect(vector), icosphere f=46 (mean of 20)\n";
    table.write_text(std::cout);
    std::ofstream csv(results_file("advection_timing.csv"));
    csv << "cfl,mean_crossings,sl_prepare_ms,sl_total_ms,bfecc_prepare_ms,bfecc_total_ms\n";
    for (unsigned int k = 0; k < cfl_col.size(); ++k)
      csv << cfl_col[k] << "," << mean_cross[k] << "," << sl_prep[k] << "," << sl_ms[k] << "," << bf_prep[k]
          << "," << bf_ms[k] << "\n";
  }
} // namespace

int main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, dealii::numbers::invalid_unsigned_int);
  return run_cases(argc, argv,
                   {{"translation", translation},
                    {"trajectory", trajectory},
                    {"rotation_scalar", rotation_scalar},
                    {"rotation_vector", rotation_vector},
                    {"bfecc_symmetry", bfecc_symmetry},
                    {"robustness", robustness},
                    {"timing", timing}});
}
