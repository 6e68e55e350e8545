#include <lamella/mesh/plateau_angles.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

namespace lamella
{
  namespace
  {
    double angle_between(const dealii::Tensor<1, 3> &u, const dealii::Tensor<1, 3> &v)
    {
      return std::acos(std::clamp(u * v / (u.norm() * v.norm()), -1., 1.)) * 180 / M_PI;
    }
  } // namespace

  double PlateauAngles::mean_deviation(const std::vector<double> &angles, double ideal)
  {
    double sum = 0;
    for (const double a : angles)
      sum += std::abs(a - ideal);
    return angles.empty() ? 0 : sum / angles.size();
  }

  double PlateauAngles::worst_deviation(const std::vector<double> &angles, double ideal)
  {
    double worst = 0;
    for (const double a : angles)
      worst = std::max(worst, std::abs(a - ideal));
    return worst;
  }

  PlateauAngles plateau_angles(const SurfaceMesh &mesh)
  {
    std::map<std::array<unsigned int, 2>, std::vector<unsigned int>> on_edge;
    for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
      for (unsigned int k = 0; k < 3; ++k)
        {
          const unsigned int a = mesh.triangles[t][k], b = mesh.triangles[t][(k + 1) % 3];
          on_edge[{{std::min(a, b), std::max(a, b)}}].push_back(t);
        }
    const auto &x = mesh.vertices;

    PlateauAngles                          out;
    std::vector<std::vector<unsigned int>> border_neighbours(mesh.n_vertices());
    for (const auto &[edge, triangles] : on_edge)
      {
        if (triangles.size() < 3)
          continue;
        const auto [a, b] = edge;
        border_neighbours[a].push_back(b);
        border_neighbours[b].push_back(a);
        if (triangles.size() != 3)
          continue;
        // Each film across the edge: the chord from the edge's middle to
        // the third vertex, less its part along the edge.
        const dealii::Point<3>  m(0.5 * (x[a] + x[b]));
        dealii::Tensor<1, 3>    e = x[b] - x[a];
        e /= e.norm();
        std::array<dealii::Tensor<1, 3>, 3> direction;
        for (unsigned int f = 0; f < 3; ++f)
          for (const unsigned int c : mesh.triangles[triangles[f]])
            if (c != a && c != b)
              direction[f] = (x[c] - m) - ((x[c] - m) * e) * e;
        for (unsigned int f = 0; f < 3; ++f)
          out.film_angles.push_back(angle_between(direction[f], direction[(f + 1) % 3]));
      }
    for (unsigned int j = 0; j < mesh.n_vertices(); ++j)
      if (const auto &n = border_neighbours[j]; n.size() == 4)
        for (unsigned int k = 0; k < 4; ++k)
          for (unsigned int l = k + 1; l < 4; ++l)
            out.border_angles.push_back(angle_between(x[n[k]] - x[j], x[n[l]] - x[j]));
    return out;
  }
} // namespace lamella
