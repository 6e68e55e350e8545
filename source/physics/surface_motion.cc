#include <deal.II/base/parallel.h>

#include <lamella/physics/film_forces.h>
#include <lamella/physics/surface_motion.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>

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

  VertexStars::VertexStars(const SurfaceMesh &mesh)
  {
    offset.assign(mesh.n_vertices() + 1, 0);
    for (const auto &t : mesh.triangles)
      for (const unsigned int v : t)
        ++offset[v + 1];
    for (unsigned int i = 0; i < mesh.n_vertices(); ++i)
      offset[i + 1] += offset[i];
    triangle.resize(offset.back());
    std::vector<unsigned int> next(offset.begin(), offset.end() - 1);
    for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
      for (const unsigned int v : mesh.triangles[t])
        triangle[next[v]++] = t;
  }

  Vector resample_slid(const SurfaceMesh &mesh, const std::vector<dealii::Point<3>> &at, const VertexStars &stars,
                       const std::vector<Tangent> &slide, const Vector &field)
  {
    Vector out(field);
    dealii::parallel::apply_to_subranges(
      0u, mesh.n_vertices(),
      [&](unsigned int begin, unsigned int end) {
        for (unsigned int i = begin; i < end; ++i)
          {
            if (slide[i].norm_square() == 0)
              continue;
            const dealii::Point<3> p = at[i] + slide[i];
            // The star's triangle that holds p best: largest smallest
            // barycentric coordinate (p projected onto its plane).
            // (Until one is found: the vertex's own value.)
            double                best  = -std::numeric_limits<double>::infinity();
            unsigned int          where = stars.triangle[stars.offset[i]];
            std::array<double, 3> weight{};
            for (unsigned int k = 0; k < 3; ++k)
              weight[k] = mesh.triangles[where][k] == i;
            for (unsigned int k = stars.offset[i]; k < stars.offset[i + 1]; ++k)
              {
                const auto   &v  = mesh.triangles[stars.triangle[k]];
                const Tangent e1 = at[v[1]] - at[v[0]], e2 = at[v[2]] - at[v[0]], w = p - at[v[0]];
                const double  a = e1 * e1, b = e1 * e2, c = e2 * e2, det = a * c - b * b;
                const double  l1 = (c * (w * e1) - b * (w * e2)) / det, l2 = (a * (w * e2) - b * (w * e1)) / det;
                const std::array<double, 3> l{{1 - l1 - l2, l1, l2}};
                if (const double smallest = std::min({l[0], l[1], l[2]}); smallest > best)
                  {
                    best   = smallest;
                    weight = l;
                    where  = stars.triangle[k];
                  }
              }
            if (best < 0)
              {
                // Outside the star (a slide beyond it): the nearest
                // triangle's coordinates clipped, so no new extremum.
                double sum = 0;
                for (double &l : weight)
                  sum += (l = std::max(l, 0.));
                for (double &l : weight)
                  l /= sum;
              }
            const auto &v = mesh.triangles[where];
            out[i]        = weight[0] * field[v[0]] + weight[1] * field[v[1]] + weight[2] * field[v[2]];
          }
      },
      1024);
    return out;
  }

  namespace
  {
    /// Lumped (barycentric) vertex areas of the mesh with vertices @p at.
    Vector lumped_areas(const SurfaceMesh &mesh, const std::vector<dealii::Point<3>> &at)
    {
      Vector area(mesh.n_vertices());
      for (const auto &v : mesh.triangles)
        {
          const double third = dealii::cross_product_3d(at[v[1]] - at[v[0]], at[v[2]] - at[v[0]]).norm() / 6;
          for (const unsigned int i : v)
            area[i] += third;
        }
      return area;
    }

    /// u = c1 e1 + c2 e2 in each triangle's edge basis at @p at.
    std::vector<std::array<double, 2>> edge_coefficients(const SurfaceMesh &mesh, const std::vector<dealii::Point<3>> &at,
                                                         const std::vector<Tangent> &velocity)
    {
      std::vector<std::array<double, 2>> coefficients(mesh.n_triangles());
      dealii::parallel::apply_to_subranges(
        0u, mesh.n_triangles(),
        [&](unsigned int begin, unsigned int end) {
          for (unsigned int t = begin; t < end; ++t)
            {
              const auto   &v  = mesh.triangles[t];
              const Tangent e1 = at[v[1]] - at[v[0]], e2 = at[v[2]] - at[v[0]];
              const double  a = e1 * e1, b = e1 * e2, c = e2 * e2, det = a * c - b * b;
              const double  p = velocity[t] * e1, q = velocity[t] * e2;
              coefficients[t] = {{(c * p - b * q) / det, (a * q - b * p) / det}};
            }
        },
        1024);
      return coefficients;
    }
  } // namespace

  void move_surface(FilmState &state, const std::vector<dealii::Point<3>> &positions,
                    const std::vector<Tangent> *slide, const std::vector<unsigned int> *component,
                    unsigned int n_components, const VertexStars *stars)
  {
    SurfaceMesh       &mesh = state.mesh;
    SurfaceFEM        &fem  = *state.fem;
    const unsigned int n = mesh.n_vertices(), nt = mesh.n_triangles();

    // The film's own motion ends at @p positions, the slide starts there.
    const std::vector<dealii::Point<3>> &film_end = positions;
    std::vector<dealii::Point<3>>        slid;
    if (slide)
      {
        slid = positions;
        for (unsigned int i = 0; i < n; ++i)
          slid[i] += (*slide)[i];
      }

    // The film's motion: liquid per vertex kept, velocity in the edge basis.
    const auto   coefficients = edge_coefficients(mesh, mesh.vertices, state.velocity);
    const Vector area_before  = fem.lumped_mass();
    const auto   stretch      = [&](const Vector &area_moved) {
      for (unsigned int i = 0; i < n; ++i)
        {
          const double factor = area_before[i] / area_moved[i];
          state.thickness[i] *= factor;
          state.thickness_rate[i] *= factor;
        }
    };
    std::vector<unsigned int> own_component;
    std::vector<double>       liquid;
    if (slide)
      {
        if (!component)
          {
            own_component = vertex_components(mesh, n_components);
            component     = &own_component;
          }
        liquid = component_masses(state, *component, n_components);
        stretch(lumped_areas(mesh, film_end));
        // The slide: the fields re-sampled on the film as it stands.
        std::unique_ptr<VertexStars> own_stars;
        if (!stars)
          {
            own_stars = std::make_unique<VertexStars>(mesh);
            stars     = own_stars.get();
          }
        state.thickness      = resample_slid(mesh, film_end, *stars, *slide, state.thickness);
        state.thickness_rate = resample_slid(mesh, film_end, *stars, *slide, state.thickness_rate);
      }
    for (unsigned int t = 0; t < nt; ++t)
      {
        const auto &v = mesh.triangles[t];
        // A triangle the film did not move keeps its velocity as it is.
        if (film_end[v[0]] == mesh.vertices[v[0]] && film_end[v[1]] == mesh.vertices[v[1]] &&
            film_end[v[2]] == mesh.vertices[v[2]])
          continue;
        state.velocity[t] = coefficients[t][0] * (film_end[v[1]] - film_end[v[0]]) +
                            coefficients[t][1] * (film_end[v[2]] - film_end[v[0]]);
      }

    mesh.vertices = slide ? slid : positions;
    fem.move_vertices();
    ++state.geometry_version;

    if (!slide)
      return stretch(fem.lumped_mass());
    // The slide changes the discrete area of a curved film a little (a
    // vertex leaves the surface by |slide|^2 / 2R): each component's
    // liquid is put back exactly by one factor, so uniform stays uniform.
    const auto after = component_masses(state, *component, n_components);
    for (unsigned int i = 0; i < n; ++i)
      state.thickness[i] *= liquid[(*component)[i]] / after[(*component)[i]];
    // The velocity of a slid triangle: its vector, turned into the new plane.
    for (unsigned int t = 0; t < nt; ++t)
      {
        const Tangent &normal = fem.cell_normals()[t];
        const double   speed  = state.velocity[t].norm();
        Tangent        u      = state.velocity[t] - (state.velocity[t] * normal) * normal;
        if (const double length = u.norm(); length > 0)
          state.velocity[t] = (speed / length) * u;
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

  std::string describe_moving_vertex(const FilmState &state, unsigned int i, double dt)
  {
    const SurfaceMesh &mesh = state.mesh;
    const Vector      &area = state.fem->lumped_mass();
    double             quality = 1, edge = std::numeric_limits<double>::infinity();
    for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
      {
        const auto &v = mesh.triangles[t];
        if (v[0] != i && v[1] != i && v[2] != i)
          continue;
        quality = std::min(quality, triangle_quality(mesh, t));
        for (const unsigned int j : v)
          if (j != i)
            edge = std::min(edge, mesh.vertices[i].distance(mesh.vertices[j]));
      }
    const double speed = i < state.normal_velocity.size() ? state.normal_velocity[i].norm() : 0;
    std::ostringstream msg;
    msg.precision(3);
    msg << "the moving surface there: lumped area " << area[i] << " m^2 (" << area[i] * area.size() / area.l1_norm()
        << " x the mean), worst shape quality of its triangles " << quality << ", normal speed " << speed
        << " m/s (" << speed * dt / edge << " of its shortest edge per step)";
    if (quality < 0.05)
      msg << ": a triangle collapsed under the motion (list the 'remesh' stage, or try Normal "
             "motion/Tangential relaxation, a finer mesh or a smaller step)";
    return msg.str();
  }

  double shape_quality(const dealii::Point<3> &a, const dealii::Point<3> &b, const dealii::Point<3> &c)
  {
    const Tangent u = b - a, v = c - b, w = a - c;
    const double  sum = u.norm_square() + v.norm_square() + w.norm_square();
    return sum > 0 ? 2 * std::sqrt(3.) * dealii::cross_product_3d(u, -w).norm() / sum : 0;
  }

  double triangle_quality(const SurfaceMesh &mesh, unsigned int t)
  {
    const auto &v = mesh.triangles[t];
    return shape_quality(mesh.vertices[v[0]], mesh.vertices[v[1]], mesh.vertices[v[2]]);
  }
} // namespace lamella
