#include <lamella/physics/film_forces.h>

#include <cmath>
#include <map>

namespace lamella
{
  namespace
  {
    Tangent tangential(const Tangent &a, const Tangent &n)
    {
      return a - (a * n) * n;
    }

    dealii::Point<3> centroid(const SurfaceMesh &mesh, unsigned int t)
    {
      const auto &v = mesh.triangles[t];
      return dealii::Point<3>((mesh.vertices[v[0]] + mesh.vertices[v[1]] + mesh.vertices[v[2]]) / 3.);
    }
  } // namespace

  void add_body_forces(const SurfaceFEM &fem, const dealii::Tensor<1, 3> &gravity,
                       dealii::Function<3> *force, double time, double dt,
                       std::vector<Tangent> &velocity)
  {
    const auto &normals = fem.cell_normals();
    dealii::Vector<double> a(3);
    if (force)
      force->set_time(time);
    for (unsigned int t = 0; t < fem.n_cells(); ++t)
      {
        Tangent acceleration = gravity;
        if (force)
          {
            force->vector_value(centroid(fem.mesh(), t), a);
            for (unsigned int d = 0; d < 3; ++d)
              acceleration[d] += a[d];
          }
        velocity[t] += dt * tangential(acceleration, normals[t]);
      }
  }

  void add_pressure_balance(const SurfaceFEM &fem, const Vector &h, const std::vector<double> &h_T,
                            double c2_dt, std::vector<Tangent> &velocity)
  {
    for (unsigned int t = 0; t < fem.n_cells(); ++t)
      {
        const auto &v = fem.cell_dofs(t);
        if (h[v[0]] <= 0 || h[v[1]] <= 0 || h[v[2]] <= 0)
          continue;
        // With r = h / h_T - 1: G h / h_T - G log h = G (r - log(1 + r)),
        // free of the cancellation of log h ~ -15 at every vertex.
        Tangent correction;
        for (unsigned int k = 0; k < 3; ++k)
          {
            const double r = h[v[k]] / h_T[t] - 1;
            correction += (r - std::log1p(r)) * fem.shape_gradients(t)[k];
          }
        velocity[t] += c2_dt * correction;
      }
  }

  WireCondition::WireCondition(const SurfaceFEM &fem)
  {
    const SurfaceMesh &mesh = fem.mesh();
    std::map<std::pair<unsigned int, unsigned int>, bool> is_wire;
    for (const auto &w : mesh.wire_edges)
      is_wire[{std::min(w.vertices[0], w.vertices[1]), std::max(w.vertices[0], w.vertices[1])}] = true;
    for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
      {
        unsigned int count = 0;
        for (unsigned int k = 0; k < 3; ++k)
          {
            const unsigned int a = mesh.triangles[t][k], b = mesh.triangles[t][(k + 1) % 3];
            if (!is_wire.count({std::min(a, b), std::max(a, b)}))
              continue;
            Tangent edge = mesh.vertices[b] - mesh.vertices[a];
            Tangent m    = dealii::cross_product_3d(edge, fem.cell_normals()[t]);
            wire_normals.emplace_back(t, m / m.norm());
            ++count;
          }
        if (count > 1)
          corners.push_back(t);
      }
  }

  void WireCondition::apply(std::vector<Tangent> &velocity) const
  {
    for (const auto &[t, m] : wire_normals)
      velocity[t] -= (velocity[t] * m) * m;
    for (const unsigned int t : corners)
      velocity[t] = Tangent();
  }

  void triangle_thickness(const SurfaceFEM &fem, const Vector &h, std::vector<double> &h_T)
  {
    h_T.resize(fem.n_cells());
    for (unsigned int t = 0; t < fem.n_cells(); ++t)
      {
        const auto &v = fem.cell_dofs(t);
        h_T[t] = (h[v[0]] + h[v[1]] + h[v[2]]) / 3;
      }
  }

  std::vector<unsigned int> vertex_components(const SurfaceMesh &mesh, unsigned int &n)
  {
    const auto per_triangle = triangle_components(mesh, n);
    std::vector<unsigned int> component(mesh.n_vertices(), 0);
    for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
      for (const unsigned int v : mesh.triangles[t])
        component[v] = per_triangle[t];
    return component;
  }

  std::vector<double> component_masses(const FilmState &state,
                                       const std::vector<unsigned int> &component, unsigned int n)
  {
    // Summed in extended precision: a stage that puts a component's
    // liquid back every step (the relaxation's re-sampling) would
    // otherwise random-walk away by the sum's round-off, eps sqrt(n) per
    // step (2.5e-13 in 1000 steps on a 10k-vertex catenoid).
    std::vector<long double> sum(n, 0.L);
    const Vector            &area = state.fem->lumped_mass();
    for (unsigned int i = 0; i < state.thickness.size(); ++i)
      sum[component[i]] += static_cast<long double>(area[i]) * state.thickness[i];
    std::vector<double> mass(n);
    for (unsigned int c = 0; c < n; ++c)
      mass[c] = static_cast<double>(state.material.density * sum[c]);
    return mass;
  }

  void interpolate_tangent_field(const SurfaceFEM &fem, const dealii::Function<3> &f,
                                 std::vector<Tangent> &field)
  {
    field.assign(fem.n_cells(), Tangent());
    dealii::Vector<double> value(3);
    for (unsigned int t = 0; t < fem.n_cells(); ++t)
      {
        f.vector_value(centroid(fem.mesh(), t), value);
        const Tangent v{{value[0], value[1], value[2]}};
        field[t] = tangential(v, fem.cell_normals()[t]);
      }
  }
} // namespace lamella
