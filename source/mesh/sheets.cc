#include <lamella/mesh/sheets.h>

#include <algorithm>
#include <array>
#include <numeric>

namespace lamella
{
  SheetSplit split_into_sheets(const SurfaceMesh &mesh, const EdgeIncidence &edges)
  {
    // Corners (t, k) as 3t + k; a manifold edge joins the corners of its two
    // triangles at each of its ends. A fan is a class of joined corners.
    const unsigned int        n_corners = 3 * mesh.n_triangles();
    std::vector<unsigned int> parent(n_corners);
    std::iota(parent.begin(), parent.end(), 0u);
    const auto find = [&](unsigned int i) {
      while (parent[i] != i)
        i = parent[i] = parent[parent[i]];
      return i;
    };
    const auto corner = [&](unsigned int t, unsigned int v) {
      const auto &tri = mesh.triangles[t];
      return 3 * t + (tri[0] == v ? 0 : (tri[1] == v ? 1 : 2));
    };
    // Manifold edges cut as seams (below): they do not join corners.
    std::vector<bool> seam(edges.n_edges(), false);
    const auto        join_fans = [&]() {
      std::iota(parent.begin(), parent.end(), 0u);
      for (unsigned int e = 0; e < edges.n_edges(); ++e)
        if (edges.valence(e) == 2 && !seam[e])
          {
            const unsigned int t1 = edges.triangle[edges.offset[e]], t2 = edges.triangle[edges.offset[e] + 1];
            for (const unsigned int v : edges.vertices[e])
              parent[find(corner(t1, v))] = find(corner(t2, v));
          }
    };
    join_fans();
    // A film that touches itself along a single border edge (two bubbles
    // kissing along one edge, as remeshed foams have) reaches the edge
    // through two triangles whose corners are one fan at both ends: the
    // sheet would not be manifold there. Such a triangle is cut free at
    // one end along its other edge there (a seam); the copies stay glued
    // by the constraints, so the operators do not change.
    for (bool collided = true; collided;)
      {
        collided = false;
        for (unsigned int e = 0; e < edges.n_edges(); ++e)
          {
            if (edges.valence(e) < 3)
              continue;
            const unsigned int a = edges.vertices[e][0], b = edges.vertices[e][1];
            std::vector<std::array<unsigned int, 2>> pairs;
            for (unsigned int i = edges.offset[e]; i < edges.offset[e + 1]; ++i)
              {
                const unsigned int t = edges.triangle[i];
                const std::array<unsigned int, 2> pair{{find(corner(t, a)), find(corner(t, b))}};
                if (std::find(pairs.begin(), pairs.end(), pair) == pairs.end())
                  {
                    pairs.push_back(pair);
                    continue;
                  }
                const auto        &tri = mesh.triangles[t];
                const unsigned int c   = tri[0] != a && tri[0] != b ? tri[0] : (tri[1] != a && tri[1] != b ? tri[1] : tri[2]);
                seam[edges.find(a, c)] = true;
                collided               = true;
              }
          }
        if (collided)
          join_fans();
      }

    // Number the fans: a vertex's first fan keeps its index, the others are
    // copies appended in vertex order.
    SheetSplit split;
    split.n_model_vertices = mesh.n_vertices();
    split.mesh.vertices    = mesh.vertices;
    split.master.resize(mesh.n_vertices());
    std::iota(split.master.begin(), split.master.end(), 0u);
    std::vector<unsigned int> fan_vertex(n_corners, dealii::numbers::invalid_unsigned_int);
    std::vector<bool>         first_taken(mesh.n_vertices(), false);
    // Visit corners vertex by vertex so copies are numbered in vertex order.
    std::vector<unsigned int> by_vertex(n_corners);
    std::iota(by_vertex.begin(), by_vertex.end(), 0u);
    std::stable_sort(by_vertex.begin(), by_vertex.end(), [&](unsigned int a, unsigned int b) {
      return mesh.triangles[a / 3][a % 3] < mesh.triangles[b / 3][b % 3];
    });
    for (const unsigned int c : by_vertex)
      {
        const unsigned int v    = mesh.triangles[c / 3][c % 3];
        unsigned int      &slot = fan_vertex[find(c)];
        if (slot != dealii::numbers::invalid_unsigned_int)
          continue;
        if (!first_taken[v])
          {
            first_taken[v] = true;
            slot           = v;
          }
        else
          {
            slot = split.mesh.vertices.size();
            split.mesh.vertices.push_back(mesh.vertices[v]);
            split.master.push_back(v);
          }
      }
    split.mesh.triangles = mesh.triangles;
    for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
      for (unsigned int k = 0; k < 3; ++k)
        split.mesh.triangles[t][k] = fan_vertex[find(3 * t + k)];
    split.mesh.regions         = mesh.regions;
    split.mesh.default_wire_id = mesh.default_wire_id;

    // Wires and borders in sheet vertices.
    for (const auto &w : mesh.wire_edges)
      {
        const unsigned int e = edges.find(w.vertices[0], w.vertices[1]);
        const unsigned int t = edges.triangle[edges.offset[e]];
        split.mesh.wire_edges.push_back(
          {{{fan_vertex[find(corner(t, w.vertices[0]))], fan_vertex[find(corner(t, w.vertices[1]))]}}, w.id});
      }
    for (unsigned int e = 0; e < edges.n_edges(); ++e)
      if (edges.valence(e) > 2)
        for (unsigned int i = edges.offset[e]; i < edges.offset[e + 1]; ++i)
          {
            const unsigned int t = edges.triangle[i];
            split.mesh.wire_edges.push_back({{{fan_vertex[find(corner(t, edges.vertices[e][0]))],
                                               fan_vertex[find(corner(t, edges.vertices[e][1]))]}},
                                             plateau_border_id});
          }
    return split;
  }
} // namespace lamella
