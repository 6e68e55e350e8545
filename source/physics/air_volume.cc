#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/vector.h>

#include <lamella/base/errors.h>
#include <lamella/mesh/region_labels.h>
#include <lamella/physics/air_volume.h>

#include <cmath>

namespace lamella
{
  AirVolumes::AirVolumes(const FilmState &state)
  {
    const SurfaceMesh &mesh = state.mesh;
    if (!mesh.labelled())
      return;
    bubble_of_region.assign(lamella::n_regions(mesh), -1);
    for (const auto &r : mesh.regions)
      for (const int side : r)
        if (side > 0 && r[0] != r[1] && bubble_of_region[side] < 0)
          {
            bubble_of_region[side] = regions.size();
            regions.push_back(side);
          }
  }

  std::vector<double> AirVolumes::volumes(const SurfaceMesh &mesh) const
  {
    if (regions.empty())
      return {};
    return region_volumes(mesh);
  }

  void AirVolumes::gradients(const SurfaceMesh                                          &mesh,
                             std::vector<std::vector<std::pair<unsigned int, Tangent>>> &g) const
  {
    g.assign(mesh.n_vertices(), {});
    for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
      {
        const auto &r = mesh.regions[t];
        if (r[0] == r[1])
          continue;
        const auto &v = mesh.triangles[t];
        const auto &x = mesh.vertices;
        for (unsigned int k = 0; k < 3; ++k)
          {
            // d det(x0, x1, x2) / d x_k = x_{k+1} x x_{k+2}.
            const Tangent d = dealii::cross_product_3d(x[v[(k + 1) % 3]], x[v[(k + 2) % 3]]) / 6.;
            for (unsigned int side = 0; side < 2; ++side)
              {
                if (r[side] <= 0)
                  continue;
                const unsigned int b    = bubble_of_region[r[side]];
                auto              &list = g[v[k]];
                auto it = std::find_if(list.begin(), list.end(), [b](const auto &p) { return p.first == b; });
                if (it == list.end())
                  it = list.insert(list.end(), {b, Tangent()});
                it->second += (side == 0 ? 1. : -1.) * d;
              }
          }
      }
  }

  std::vector<double> AirVolumes::correct(const SurfaceMesh &mesh_in, std::vector<dealii::Point<3>> &x,
                                          const NormalSpaces &spaces, const std::vector<double> &inverse_mass,
                                          const std::vector<double> &target, double tolerance) const
  {
    const unsigned int  nb = regions.size();
    std::vector<double> total(bubble_of_region.size(), 0.);
    if (nb == 0)
      return total;
    SurfaceMesh mesh;
    mesh.triangles = mesh_in.triangles;
    mesh.regions   = mesh_in.regions;
    std::vector<std::vector<std::pair<unsigned int, Tangent>>> g;
    for (unsigned int iteration = 0; iteration < 8; ++iteration)
      {
        mesh.vertices = x;
        const auto volume = region_volumes(mesh);
        dealii::Vector<double> residual(nb);
        double                 worst = 0;
        for (unsigned int b = 0; b < nb; ++b)
          {
            residual[b] = target[regions[b]] - volume[regions[b]];
            worst       = std::max(worst, std::abs(residual[b]) / std::abs(target[regions[b]]));
          }
        if (worst <= tolerance)
          return total;
        gradients(mesh, g);
        dealii::FullMatrix<double> J(nb, nb);
        for (unsigned int i = 0; i < x.size(); ++i)
          for (const auto &[b, gb] : g[i])
            {
              const Tangent pgb = spaces.project(i, gb);
              for (const auto &[c, gc] : g[i])
                J(b, c) += inverse_mass[i] * (pgb * gc);
            }
        dealii::Vector<double> lambda(nb);
        J.gauss_jordan();
        J.vmult(lambda, residual);
        for (unsigned int i = 0; i < x.size(); ++i)
          {
            Tangent move;
            for (const auto &[b, gb] : g[i])
              move += lambda[b] * gb;
            x[i] += inverse_mass[i] * spaces.project(i, move);
          }
        for (unsigned int b = 0; b < nb; ++b)
          total[regions[b]] += lambda[b];
      }
    return total;
  }

  std::vector<double> AirVolumes::balancing_pressures(const SurfaceMesh &mesh, const std::vector<Tangent> &force,
                                                      const NormalSpaces        &spaces,
                                                      const std::vector<double> &inverse_mass) const
  {
    const unsigned int  nb = regions.size();
    std::vector<double> p(bubble_of_region.size(), 0.);
    if (nb == 0)
      return p;
    std::vector<std::vector<std::pair<unsigned int, Tangent>>> g;
    gradients(mesh, g);
    dealii::FullMatrix<double> J(nb, nb);
    dealii::Vector<double>     rhs(nb), solution(nb);
    for (unsigned int i = 0; i < mesh.n_vertices(); ++i)
      for (const auto &[b, gb] : g[i])
        {
          const Tangent pgb = spaces.project(i, gb);
          rhs[b] -= inverse_mass[i] * (pgb * force[i]);
          for (const auto &[c, gc] : g[i])
            J(b, c) += inverse_mass[i] * (pgb * gc);
        }
    J.gauss_jordan();
    J.vmult(solution, rhs);
    for (unsigned int b = 0; b < nb; ++b)
      p[regions[b]] = solution[b];
    return p;
  }
} // namespace lamella
