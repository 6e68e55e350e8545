#include <deal.II/grid/reference_cell.h>
#include <deal.II/grid/tria_description.h>

#include <lamella/base/errors.h>
#include <lamella/mesh/region_labels.h>
#include <lamella/mesh/surface_mesh.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <queue>

namespace lamella
{
  std::string edge_name(unsigned int a, unsigned int b)
  {
    return "edge (" + std::to_string(a + 1) + ", " + std::to_string(b + 1) + ")";
  }

  namespace
  {
    bool has_directed_edge(const std::array<unsigned int, 3> &tri, unsigned int a, unsigned int b)
    {
      for (unsigned int k = 0; k < 3; ++k)
        if (tri[k] == a && tri[(k + 1) % 3] == b)
          return true;
      return false;
    }

    double signed_volume_sixfold(const SurfaceMesh &mesh, unsigned int t)
    {
      const auto &p   = mesh.vertices;
      const auto &tri = mesh.triangles[t];
      return dealii::cross_product_3d(p[tri[0]], p[tri[1]]) * p[tri[2]];
    }

    void flip(SurfaceMesh &mesh, unsigned int t)
    {
      std::swap(mesh.triangles[t][0], mesh.triangles[t][1]);
      if (mesh.labelled())
        std::swap(mesh.regions[t][0], mesh.regions[t][1]);
    }

    /// The bubbles must be numbered 1..N: per-region arrays are indexed by
    /// label, and a label of 10^8 would make every one of them 10^8 long.
    void check_label_numbering(const SurfaceMesh &mesh, const std::string &what)
    {
      std::map<int, unsigned int> first_use; // bubble label -> a triangle with it
      for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
        for (const int r : mesh.regions[t])
          if (r > 0)
            first_use.emplace(r, t);
      if (first_use.empty() || first_use.rbegin()->first == int(first_use.size()))
        return;
      int missing = 1;
      while (first_use.count(missing))
        ++missing;
      const auto &[largest, t] = *first_use.rbegin();
      throw InputError(what + ": region labels must be 1..N for N bubbles, without gaps (here N = " +
                       std::to_string(first_use.size()) + "), but triangle " + std::to_string(t + 1) + " has label " +
                       std::to_string(largest) + " and no triangle has " + std::to_string(missing) +
                       ": renumber the regions");
    }

    void check_triangles(const SurfaceMesh &mesh, const std::string &what)
    {
      if (mesh.triangles.empty())
        throw InputError(what + ": the mesh has no triangles");
      if (mesh.labelled() && mesh.regions.size() != mesh.n_triangles())
        throw InputError(what + ": " + std::to_string(mesh.regions.size()) + " region labels for " +
                         std::to_string(mesh.n_triangles()) + " triangles");
      for (const auto &v : mesh.vertices)
        for (unsigned int d = 0; d < 3; ++d)
          if (!std::isfinite(v[d]))
            throw InputError(what + ": a vertex coordinate is not finite");
      for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
        {
          const auto &tri = mesh.triangles[t];
          for (const unsigned int v : tri)
            if (v >= mesh.n_vertices())
              throw InputError(what + ": triangle " + std::to_string(t + 1) + " refers to vertex " +
                               std::to_string(v + 1) + " of " + std::to_string(mesh.n_vertices()));
          const auto  &p = mesh.vertices;
          const double twice_area =
            dealii::cross_product_3d(p[tri[1]] - p[tri[0]], p[tri[2]] - p[tri[0]]).norm();
          const double scale = (p[tri[1]] - p[tri[0]]).norm_square() + (p[tri[2]] - p[tri[0]]).norm_square();
          if (!(twice_area > 1e-12 * scale))
            throw InputError(what + ": triangle " + std::to_string(t + 1) +
                             " is degenerate (zero area or repeated vertex)");
          if (mesh.labelled() && (mesh.regions[t][0] < 0 || mesh.regions[t][1] < 0))
            throw InputError(what + ": triangle " + std::to_string(t + 1) + " has a negative region label");
        }
      if (mesh.labelled())
        check_label_numbering(mesh, what);
      // Duplicates: the same three vertices twice (a film counted twice).
      std::vector<std::pair<std::array<unsigned int, 3>, unsigned int>> sorted(mesh.n_triangles());
      for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
        {
          sorted[t] = {mesh.triangles[t], t};
          std::sort(sorted[t].first.begin(), sorted[t].first.end());
        }
      std::sort(sorted.begin(), sorted.end());
      for (unsigned int k = 1; k < sorted.size(); ++k)
        if (sorted[k].first == sorted[k - 1].first)
          throw InputError(what + ": triangles " + std::to_string(sorted[k - 1].second + 1) + " and " +
                           std::to_string(sorted[k].second + 1) + " are duplicates (the same three vertices)");
    }

    /// Drops vertices no triangle uses: deal.II would drop them too and
    /// shift the numbering that ties vertices to degrees of freedom.
    void drop_unused_vertices(SurfaceMesh &mesh)
    {
      std::vector<unsigned int>     new_index(mesh.n_vertices(), dealii::numbers::invalid_unsigned_int);
      std::vector<dealii::Point<3>> used;
      for (auto &tri : mesh.triangles)
        for (auto &v : tri)
          {
            if (new_index[v] == dealii::numbers::invalid_unsigned_int)
              {
                new_index[v] = used.size();
                used.push_back(mesh.vertices[v]);
              }
            v = new_index[v];
          }
      std::vector<SurfaceMesh::WireEdge> wires;
      for (auto w : mesh.wire_edges)
        if (w.vertices[0] < new_index.size() && w.vertices[1] < new_index.size() &&
            new_index[w.vertices[0]] != dealii::numbers::invalid_unsigned_int &&
            new_index[w.vertices[1]] != dealii::numbers::invalid_unsigned_int)
          {
            w.vertices = {{new_index[w.vertices[0]], new_index[w.vertices[1]]}};
            wires.push_back(w);
          }
      mesh.vertices   = std::move(used);
      mesh.wire_edges = std::move(wires);
    }

    /// Every boundary edge is a wire; unnamed ones get the default id. Wire
    /// entries that are no boundary edge of the mesh are dropped.
    void name_wires(SurfaceMesh &mesh, const EdgeIncidence &edges)
    {
      std::vector<bool>                  named(edges.n_edges(), false);
      std::vector<SurfaceMesh::WireEdge> wires;
      for (const auto &w : mesh.wire_edges)
        {
          const unsigned int e = edges.find(w.vertices[0], w.vertices[1]);
          if (e != dealii::numbers::invalid_unsigned_int && edges.valence(e) == 1 && !named[e])
            {
              named[e] = true;
              wires.push_back(w);
            }
        }
      for (unsigned int e = 0; e < edges.n_edges(); ++e)
        if (edges.valence(e) == 1 && !named[e])
          wires.push_back({edges.vertices[e], mesh.default_wire_id});
      mesh.wire_edges = std::move(wires);
    }

    /// Breadth-first orientation across manifold edges (two triangles): a
    /// neighbour must traverse the shared edge in the opposite direction.
    /// Non-manifold edges are not crossed, so a foam is oriented film by film.
    void orient_patches(SurfaceMesh &mesh, const EdgeIncidence &edges, const std::string &what)
    {
      std::vector<bool> seen(mesh.n_triangles(), false);
      for (unsigned int seed = 0; seed < mesh.n_triangles(); ++seed)
        {
          if (seen[seed])
            continue;
          seen[seed] = true;
          std::queue<unsigned int> todo;
          todo.push(seed);
          while (!todo.empty())
            {
              const unsigned int t = todo.front();
              todo.pop();
              const auto tri = mesh.triangles[t];
              for (unsigned int k = 0; k < 3; ++k)
                {
                  const unsigned int a = tri[k], b = tri[(k + 1) % 3];
                  const unsigned int e = edges.find(a, b);
                  if (edges.valence(e) != 2)
                    continue;
                  const unsigned int n = edges.triangle[edges.offset[e]] == t ? edges.triangle[edges.offset[e] + 1]
                                                                               : edges.triangle[edges.offset[e]];
                  const bool agrees = has_directed_edge(mesh.triangles[n], b, a);
                  if (seen[n])
                    {
                      if (!agrees)
                        throw InputError(what + ": the surface is not orientable (Moebius-like) at " +
                                         edge_name(a, b));
                      continue;
                    }
                  if (!agrees)
                    flip(mesh, n);
                  seen[n] = true;
                  todo.push(n);
                }
            }
        }
    }
  } // namespace

  EdgeIncidence::EdgeIncidence(const SurfaceMesh &mesh)
  {
    struct Half
    {
      unsigned int lo, hi, triangle;
      bool         operator<(const Half &o) const
      {
        return lo < o.lo || (lo == o.lo && (hi < o.hi || (hi == o.hi && triangle < o.triangle)));
      }
    };
    std::vector<Half> halves;
    halves.reserve(3 * mesh.n_triangles());
    for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
      for (unsigned int k = 0; k < 3; ++k)
        {
          const unsigned int a = mesh.triangles[t][k], b = mesh.triangles[t][(k + 1) % 3];
          halves.push_back({std::min(a, b), std::max(a, b), t});
        }
    std::sort(halves.begin(), halves.end());
    triangle.reserve(halves.size());
    for (unsigned int i = 0; i < halves.size(); ++i)
      {
        if (i == 0 || halves[i].lo != halves[i - 1].lo || halves[i].hi != halves[i - 1].hi)
          {
            vertices.push_back({{halves[i].lo, halves[i].hi}});
            offset.push_back(i);
          }
        triangle.push_back(halves[i].triangle);
      }
    offset.push_back(halves.size());
  }

  unsigned int EdgeIncidence::find(unsigned int a, unsigned int b) const
  {
    const std::array<unsigned int, 2> key{{std::min(a, b), std::max(a, b)}};
    const auto it = std::lower_bound(vertices.begin(), vertices.end(), key);
    return (it != vertices.end() && *it == key) ? unsigned(it - vertices.begin())
                                                : dealii::numbers::invalid_unsigned_int;
  }

  bool has_non_manifold_edges(const EdgeIncidence &edges)
  {
    for (unsigned int e = 0; e < edges.n_edges(); ++e)
      if (edges.valence(e) > 2)
        return true;
    return false;
  }

  void validate_and_orient(SurfaceMesh &mesh, const std::string &what)
  {
    check_triangles(mesh, what);
    // Unused vertices are dropped at the end: until then errors name
    // vertices by the file's numbering.
    const EdgeIncidence edges(mesh);
    name_wires(mesh, edges);

    if (!mesh.labelled())
      for (unsigned int e = 0; e < edges.n_edges(); ++e)
        if (edges.valence(e) > 2)
          throw InputError(what + ": " + edge_name(edges.vertices[e][0], edges.vertices[e][1]) + " is shared by " +
                           std::to_string(edges.valence(e)) +
                           " triangles: a non-manifold mesh (a foam) needs region labels, e.g. "
                           "Mesh/File/Face labels for an .obj (a file with the number of regions, the "
                           "number of faces, then 'a b' per face), or gmsh physical surfaces named "
                           "'regions A B'");

    orient_patches(mesh, edges, what);
    if (mesh.labelled())
      {
        check_region_labels(mesh, edges, what);
        drop_unused_vertices(mesh);
        return;
      }

    // Closed components point outward.
    unsigned int              n_components = 0;
    std::vector<unsigned int> component    = triangle_components(mesh, n_components);
    std::vector<double>       volume(n_components, 0.);
    std::vector<bool>         closed(n_components, true);
    for (unsigned int e = 0; e < edges.n_edges(); ++e)
      if (edges.valence(e) == 1)
        closed[component[edges.triangle[edges.offset[e]]]] = false;
    for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
      volume[component[t]] += signed_volume_sixfold(mesh, t);
    for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
      if (closed[component[t]] && volume[component[t]] < 0)
        flip(mesh, t);
    drop_unused_vertices(mesh);
  }

  std::vector<unsigned int> triangle_components(const SurfaceMesh &mesh, unsigned int &n_components)
  {
    // Union-find over vertices, then label triangles by their root.
    std::vector<unsigned int> parent(mesh.n_vertices());
    for (unsigned int v = 0; v < parent.size(); ++v)
      parent[v] = v;
    const auto find = [&](unsigned int v) {
      while (parent[v] != v)
        v = parent[v] = parent[parent[v]];
      return v;
    };
    for (const auto &tri : mesh.triangles)
      for (unsigned int k = 1; k < 3; ++k)
        parent[find(tri[k])] = find(tri[0]);

    std::map<unsigned int, unsigned int> label;
    std::vector<unsigned int>            component(mesh.n_triangles());
    for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
      {
        const unsigned int root = find(mesh.triangles[t][0]);
        const auto         it   = label.emplace(root, label.size()).first;
        component[t]            = it->second;
      }
    n_components = label.size();
    return component;
  }

  void build_triangulation(const SurfaceMesh &mesh, dealii::Triangulation<2, 3> &tria)
  {
    std::vector<dealii::CellData<2>> cells(mesh.n_triangles(), dealii::CellData<2>(3));
    for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
      for (unsigned int k = 0; k < 3; ++k)
        cells[t].vertices[k] = mesh.triangles[t][k];

    dealii::SubCellData subcells;
    for (const auto &w : mesh.wire_edges)
      {
        dealii::CellData<1> line;
        line.vertices    = {w.vertices[0], w.vertices[1]};
        line.boundary_id = w.id;
        subcells.boundary_lines.push_back(line);
      }
    tria.clear();
    tria.create_triangulation(mesh.vertices, cells, subcells);
  }

  void refine_uniformly(SurfaceMesh &mesh, unsigned int times)
  {
    for (unsigned int pass = 0; pass < times; ++pass)
      {
        const EdgeIncidence edges(mesh);
        const unsigned int  nv = mesh.n_vertices();
        for (unsigned int e = 0; e < edges.n_edges(); ++e)
          mesh.vertices.push_back(
            dealii::Point<3>(0.5 * (mesh.vertices[edges.vertices[e][0]] + mesh.vertices[edges.vertices[e][1]])));
        const auto middle = [&](unsigned int a, unsigned int b) { return nv + edges.find(a, b); };

        std::vector<std::array<unsigned int, 3>> triangles;
        std::vector<std::array<int, 2>>          regions;
        triangles.reserve(4 * mesh.n_triangles());
        for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
          {
            const auto [a, b, c]   = mesh.triangles[t];
            const unsigned int ab = middle(a, b), bc = middle(b, c), ca = middle(c, a);
            triangles.push_back({{a, ab, ca}});
            triangles.push_back({{ab, b, bc}});
            triangles.push_back({{ca, bc, c}});
            triangles.push_back({{ab, bc, ca}});
            if (mesh.labelled())
              regions.insert(regions.end(), 4, mesh.regions[t]);
          }
        std::vector<SurfaceMesh::WireEdge> wires;
        for (const auto &w : mesh.wire_edges)
          {
            const unsigned int m = middle(w.vertices[0], w.vertices[1]);
            wires.push_back({{{w.vertices[0], m}}, w.id});
            wires.push_back({{{m, w.vertices[1]}}, w.id});
          }
        mesh.triangles  = std::move(triangles);
        mesh.regions    = std::move(regions);
        mesh.wire_edges = std::move(wires);
      }
  }
} // namespace lamella
