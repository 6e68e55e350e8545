#include <deal.II/base/parallel.h>

#include <lamella/physics/film_forces.h>
#include <lamella/physics/surface_motion.h>

#include <cmath>

namespace lamella
{
  namespace
  {
    Tangent any_perpendicular(const Tangent &t)
    {
      Tangent e = std::abs(t[0]) < 0.6 ? Tangent{{1, 0, 0}} : Tangent{{0, 1, 0}};
      e -= (e * t) * t;
      return e / e.norm();
    }

    /// Border neighbours of the vertices on Plateau borders (two each for
    /// one inside a border).
    std::vector<std::vector<unsigned int>> border_neighbours(const FilmState &state)
    {
      std::vector<std::vector<unsigned int>> out(state.mesh.n_vertices());
      if (const JunctionGraph *graph = state.fem->junctions())
        for (const auto &b : graph->border_edges)
          {
            out[b.vertices[0]].push_back(b.vertices[1]);
            out[b.vertices[1]].push_back(b.vertices[0]);
          }
      return out;
    }
  } // namespace

  NormalSpaces::NormalSpaces(const FilmState &state)
  {
    const SurfaceMesh &mesh = state.mesh;
    const unsigned int n    = mesh.n_vertices();
    dimension.assign(n, 1);
    const auto neighbours = border_neighbours(state);
    for (unsigned int i = 0; i < n; ++i)
      if (!neighbours[i].empty())
        dimension[i] = 2;
    if (const JunctionGraph *graph = state.fem->junctions())
      for (const unsigned int v : graph->junction_vertices)
        dimension[v] = 3;
    for (const auto &w : mesh.wire_edges)
      dimension[w.vertices[0]] = dimension[w.vertices[1]] = 0;
    offset.assign(n + 1, 0);
    for (unsigned int i = 0; i < n; ++i)
      offset[i + 1] = offset[i] + dimension[i];
    basis.resize(n);
    update(state);
  }

  void NormalSpaces::update(const FilmState &state)
  {
    const SurfaceMesh &mesh = state.mesh;
    const SurfaceFEM  &fem  = *state.fem;
    std::vector<Tangent> normal(mesh.n_vertices());
    for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
      for (const unsigned int v : mesh.triangles[t])
        normal[v] += fem.cell_areas()[t] * fem.cell_normals()[t];
    const auto neighbours = border_neighbours(state);
    for (unsigned int i = 0; i < mesh.n_vertices(); ++i)
      switch (dimension[i])
        {
          case 1:
            basis[i][0] = normal[i] / normal[i].norm();
            break;
          case 2:
            {
              Tangent t = mesh.vertices[neighbours[i][1]] - mesh.vertices[neighbours[i][0]];
              t /= t.norm();
              basis[i][0] = any_perpendicular(t);
              basis[i][1] = dealii::cross_product_3d(t, basis[i][0]);
              break;
            }
          case 3:
            basis[i] = {{Tangent{{1, 0, 0}}, Tangent{{0, 1, 0}}, Tangent{{0, 0, 1}}}};
            break;
          default:
            break;
        }
  }

  Tangent NormalSpaces::project(unsigned int i, const Tangent &v) const
  {
    Tangent p;
    for (unsigned int a = 0; a < dimension[i]; ++a)
      p += (v * basis[i][a]) * basis[i][a];
    return p;
  }

  void move_surface(FilmState &state, const std::vector<dealii::Point<3>> &positions,
                    const std::vector<Tangent> *remap, const std::vector<unsigned int> *component,
                    unsigned int n_components)
  {
    SurfaceMesh      &mesh = state.mesh;
    SurfaceFEM       &fem  = *state.fem;
    const unsigned int nt  = mesh.n_triangles();

    // Before: the vertices' areas, the velocity in each triangle's edge
    // basis (u = c1 e1 + c2 e2), and for a remap the thickness gradient.
    const Vector area_before = fem.lumped_mass();
    std::vector<std::array<double, 2>> coefficients(nt);
    dealii::parallel::apply_to_subranges(
      0u, nt,
      [&](unsigned int begin, unsigned int end) {
        for (unsigned int t = begin; t < end; ++t)
          {
            const auto   &v  = mesh.triangles[t];
            const Tangent e1 = mesh.vertices[v[1]] - mesh.vertices[v[0]], e2 = mesh.vertices[v[2]] - mesh.vertices[v[0]];
            const double  a = e1 * e1, b = e1 * e2, c = e2 * e2, det = a * c - b * b;
            const double  p = state.velocity[t] * e1, q = state.velocity[t] * e2;
            coefficients[t] = {{(c * p - b * q) / det, (a * q - b * p) / det}};
          }
      },
      1024);
    Vector remapped;
    if (remap)
      {
        std::vector<Tangent> gradient;
        fem.gradient(state.thickness, gradient);
        std::vector<Tangent> at_vertex(mesh.n_vertices());
        for (unsigned int t = 0; t < nt; ++t)
          for (const unsigned int v : mesh.triangles[t])
            at_vertex[v] += fem.cell_areas()[t] * gradient[t];
        remapped.reinit(mesh.n_vertices());
        for (unsigned int i = 0; i < mesh.n_vertices(); ++i)
          remapped[i] = (*remap)[i] * at_vertex[i] / (3 * area_before[i]);
      }
    std::vector<unsigned int> own_component;
    std::vector<double>       liquid_before;
    if (remap)
      {
        if (!component)
          {
            own_component = vertex_components(mesh, n_components);
            component     = &own_component;
          }
        liquid_before = component_masses(state, *component, n_components);
      }

    mesh.vertices = positions;
    fem.move_vertices();
    ++state.geometry_version;

    // After: liquid volume per vertex kept, so h scales with 1/area.
    const Vector &area_after = fem.lumped_mass();
    for (unsigned int i = 0; i < mesh.n_vertices(); ++i)
      {
        const double stretch = area_before[i] / area_after[i];
        state.thickness[i] *= stretch;
        state.thickness_rate[i] *= stretch;
      }
    dealii::parallel::apply_to_subranges(
      0u, nt,
      [&](unsigned int begin, unsigned int end) {
        for (unsigned int t = begin; t < end; ++t)
          {
            const auto &v = mesh.triangles[t];
            state.velocity[t] =
              coefficients[t][0] * (mesh.vertices[v[1]] - mesh.vertices[v[0]]) +
              coefficients[t][1] * (mesh.vertices[v[2]] - mesh.vertices[v[0]]);
          }
      },
      1024);
    if (remap)
      {
        // h at the relaxed vertex positions, then the exact liquid of each
        // component restored (the remap alone is not conservative).
        state.thickness += remapped;
        const auto liquid_after = component_masses(state, *component, n_components);
        for (unsigned int i = 0; i < mesh.n_vertices(); ++i)
          state.thickness[i] *= liquid_before[(*component)[i]] / liquid_after[(*component)[i]];
      }
  }

  std::vector<Tangent> tangential_relaxation(const FilmState &state, const NormalSpaces &spaces, double fraction)
  {
    const SurfaceMesh &mesh = state.mesh;
    const SurfaceFEM  &fem  = *state.fem;
    std::vector<Tangent> target(mesh.n_vertices()), d(mesh.n_vertices());
    std::vector<double>  weight(mesh.n_vertices(), 0.);
    for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
      {
        const auto   &v = mesh.triangles[t];
        const Tangent c = (mesh.vertices[v[0]] + mesh.vertices[v[1]] + mesh.vertices[v[2]]) / 3.;
        for (const unsigned int i : v)
          {
            target[i] += fem.cell_areas()[t] * c;
            weight[i] += fem.cell_areas()[t];
          }
      }
    const auto neighbours = border_neighbours(state);
    for (unsigned int i = 0; i < mesh.n_vertices(); ++i)
      if (spaces.dimension[i] == 1)
        {
          const Tangent move = fraction * (target[i] / weight[i] - mesh.vertices[i]);
          d[i]               = move - spaces.project(i, move);
        }
      else if (spaces.dimension[i] == 2)
        {
          Tangent t = mesh.vertices[neighbours[i][1]] - mesh.vertices[neighbours[i][0]];
          t /= t.norm();
          const Tangent middle = 0.5 * (mesh.vertices[neighbours[i][0]] + mesh.vertices[neighbours[i][1]]);
          d[i]                 = fraction * ((middle - mesh.vertices[i]) * t) * t;
        }
    return d;
  }

  double triangle_quality(const SurfaceMesh &mesh, unsigned int t)
  {
    const auto   &v = mesh.triangles[t];
    const auto   &x = mesh.vertices;
    const Tangent a = x[v[1]] - x[v[0]], b = x[v[2]] - x[v[1]], c = x[v[0]] - x[v[2]];
    const double  twice_area = dealii::cross_product_3d(a, -c).norm();
    return 2 * std::sqrt(3.) * twice_area / (a.norm_square() + b.norm_square() + c.norm_square());
  }
} // namespace lamella
