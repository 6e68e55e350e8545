#include <lamella/mesh/generators.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace lamella
{
  SurfaceMesh rectangle(const dealii::Point<3> &origin,
                        const dealii::Tensor<1, 3> &edge_u,
                        const dealii::Tensor<1, 3> &edge_v,
                        unsigned int n_u, unsigned int n_v,
                        const std::array<dealii::types::boundary_id, 4> &side_ids)
  {
    SurfaceMesh mesh;
    const auto  index = [n_u](unsigned int i, unsigned int j) { return j * (n_u + 1) + i; };
    for (unsigned int j = 0; j <= n_v; ++j)
      for (unsigned int i = 0; i <= n_u; ++i)
        mesh.vertices.push_back(origin + (double(i) / n_u) * edge_u +
                                (double(j) / n_v) * edge_v);
    for (unsigned int j = 0; j < n_v; ++j)
      for (unsigned int i = 0; i < n_u; ++i)
        {
          mesh.triangles.push_back({{index(i, j), index(i + 1, j), index(i + 1, j + 1)}});
          mesh.triangles.push_back({{index(i, j), index(i + 1, j + 1), index(i, j + 1)}});
        }
    for (unsigned int i = 0; i < n_u; ++i)
      {
        mesh.wire_edges.push_back({{{index(i, 0), index(i + 1, 0)}}, side_ids[0]});
        mesh.wire_edges.push_back({{{index(i, n_v), index(i + 1, n_v)}}, side_ids[2]});
      }
    for (unsigned int j = 0; j < n_v; ++j)
      {
        mesh.wire_edges.push_back({{{index(n_u, j), index(n_u, j + 1)}}, side_ids[1]});
        mesh.wire_edges.push_back({{{index(0, j), index(0, j + 1)}}, side_ids[3]});
      }
    return mesh;
  }

  SurfaceMesh film_fan(const dealii::Point<3> &base, const dealii::Tensor<1, 3> &border,
                       const std::vector<double> &angles, double width, unsigned int n_out,
                       unsigned int n_along)
  {
    const dealii::Tensor<1, 3> z  = border / border.norm();
    dealii::Tensor<1, 3>       e1 = std::abs(z[0]) < 0.9 ? dealii::Tensor<1, 3>({1, 0, 0})
                                                         : dealii::Tensor<1, 3>({0, 1, 0});
    e1 -= (e1 * z) * z;
    e1 /= e1.norm();
    const dealii::Tensor<1, 3> e2 = dealii::cross_product_3d(z, e1);

    SurfaceMesh mesh;
    for (unsigned int j = 0; j <= n_along; ++j)
      mesh.vertices.push_back(base + (double(j) / n_along) * border);
    for (const double a : angles)
      {
        const dealii::Tensor<1, 3> out = width * (std::cos(a) * e1 + std::sin(a) * e2);
        // Column 0 is the shared border; columns 1..n_out are this film's.
        const unsigned int first = mesh.n_vertices();
        const auto index = [&](unsigned int i, unsigned int j) {
          return i == 0 ? j : first + (i - 1) * (n_along + 1) + j;
        };
        for (unsigned int i = 1; i <= n_out; ++i)
          for (unsigned int j = 0; j <= n_along; ++j)
            mesh.vertices.push_back(base + (double(j) / n_along) * border + (double(i) / n_out) * out);
        for (unsigned int i = 0; i < n_out; ++i)
          for (unsigned int j = 0; j < n_along; ++j)
            {
              mesh.triangles.push_back({{index(i, j), index(i + 1, j), index(i + 1, j + 1)}});
              mesh.triangles.push_back({{index(i, j), index(i + 1, j + 1), index(i, j + 1)}});
              mesh.regions.insert(mesh.regions.end(), 2, {{0, 0}});
            }
        for (unsigned int j = 0; j < n_along; ++j)
          mesh.wire_edges.push_back({{{index(n_out, j), index(n_out, j + 1)}}, 1});
        for (unsigned int i = 0; i < n_out; ++i)
          {
            mesh.wire_edges.push_back({{{index(i, 0), index(i + 1, 0)}}, 2});
            mesh.wire_edges.push_back({{{index(i, n_along), index(i + 1, n_along)}}, 3});
          }
      }
    return mesh;
  }

  SurfaceMesh icosphere(const dealii::Point<3> &center, double radius,
                        unsigned int frequency)
  {
    const double phi = (1 + std::sqrt(5.)) / 2;
    const std::array<dealii::Point<3>, 12> corner = {
      {{-1, phi, 0}, {1, phi, 0}, {-1, -phi, 0}, {1, -phi, 0},
       {0, -1, phi}, {0, 1, phi}, {0, -1, -phi}, {0, 1, -phi},
       {phi, 0, -1}, {phi, 0, 1}, {-phi, 0, -1}, {-phi, 0, 1}}};
    const std::array<std::array<unsigned int, 3>, 20> face = {
      {{{0, 11, 5}}, {{0, 5, 1}},  {{0, 1, 7}},   {{0, 7, 10}}, {{0, 10, 11}},
       {{1, 5, 9}},  {{5, 11, 4}}, {{11, 10, 2}}, {{10, 7, 6}}, {{7, 1, 8}},
       {{3, 9, 4}},  {{3, 4, 2}},  {{3, 2, 6}},   {{3, 6, 8}},  {{3, 8, 9}},
       {{4, 9, 5}},  {{2, 4, 11}}, {{6, 2, 10}},  {{8, 6, 7}},  {{9, 8, 1}}}};

    // A lattice point is sum_k w_k corner_k with integer weights summing to
    // the frequency; keyed exactly so points on shared edges are merged.
    SurfaceMesh                            mesh;
    std::unordered_map<std::uint64_t, unsigned int> lattice;
    const unsigned int                     f = frequency;
    const auto vertex = [&](const std::array<unsigned int, 3> &c,
                            const std::array<unsigned int, 3> &w) {
      std::array<std::pair<unsigned int, unsigned int>, 3> terms = {
        {{c[0], w[0]}, {c[1], w[1]}, {c[2], w[2]}}};
      for (auto &t : terms)
        if (t.second == 0)
          t.first = 15;
      std::sort(terms.begin(), terms.end());
      std::uint64_t key = 0;
      for (const auto &t : terms)
        key = (key << 20) | (std::uint64_t(t.first) << 16) | t.second;
      const auto found = lattice.find(key);
      if (found != lattice.end())
        return found->second;
      dealii::Tensor<1, 3> x;
      for (unsigned int k = 0; k < 3; ++k)
        x += (double(w[k]) / f) * corner[c[k]];
      mesh.vertices.push_back(center + (radius / x.norm()) * x);
      return lattice[key] = mesh.vertices.size() - 1;
    };

    for (const auto &c : face)
      for (unsigned int i = 0; i < f; ++i)
        for (unsigned int j = 0; i + j < f; ++j)
          {
            // Upward and (where it fits) downward small triangle at (i, j).
            const unsigned int k = f - i - j;
            const unsigned int a = vertex(c, {{k, i, j}});
            const unsigned int b = vertex(c, {{k - 1, i + 1, j}});
            const unsigned int d = vertex(c, {{k - 1, i, j + 1}});
            mesh.triangles.push_back({{a, b, d}});
            if (i + j + 1 < f)
              mesh.triangles.push_back({{b, vertex(c, {{k - 2, i + 1, j + 1}}), d}});
          }
    return mesh;
  }
} // namespace lamella
