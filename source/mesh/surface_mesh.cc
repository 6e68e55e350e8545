#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/reference_cell.h>
#include <deal.II/grid/tria_description.h>

#include <lamella/base/errors.h>
#include <lamella/mesh/surface_mesh.h>

#include <cmath>
#include <map>
#include <queue>
#include <set>

namespace lamella
{
  namespace
  {
    using Edge = std::pair<unsigned int, unsigned int>;

    Edge sorted(unsigned int a, unsigned int b)
    {
      return a < b ? Edge(a, b) : Edge(b, a);
    }

    /// For each undirected edge the triangles that use it.
    std::map<Edge, std::vector<unsigned int>> edge_triangles(const SurfaceMesh &mesh)
    {
      std::map<Edge, std::vector<unsigned int>> edges;
      for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
        for (unsigned int k = 0; k < 3; ++k)
          edges[sorted(mesh.triangles[t][k], mesh.triangles[t][(k + 1) % 3])]
            .push_back(t);
      return edges;
    }

    bool has_directed_edge(const std::array<unsigned int, 3> &tri,
                           unsigned int a, unsigned int b)
    {
      for (unsigned int k = 0; k < 3; ++k)
        if (tri[k] == a && tri[(k + 1) % 3] == b)
          return true;
      return false;
    }

    double signed_volume_sixfold(const SurfaceMesh &mesh, unsigned int t)
    {
      const auto &p = mesh.vertices;
      const auto &tri = mesh.triangles[t];
      return dealii::cross_product_3d(p[tri[0]], p[tri[1]]) * p[tri[2]];
    }
  } // namespace

  void validate_and_orient(SurfaceMesh &mesh, const std::string &what)
  {
    if (mesh.triangles.empty())
      throw InputError(what + ": the mesh has no triangles");
    for (const auto &v : mesh.vertices)
      for (unsigned int d = 0; d < 3; ++d)
        if (!std::isfinite(v[d]))
          throw InputError(what + ": a vertex coordinate is not finite");

    for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
      {
        const auto &tri = mesh.triangles[t];
        for (const unsigned int v : tri)
          if (v >= mesh.n_vertices())
            throw InputError(what + ": triangle " + std::to_string(t + 1) +
                             " refers to vertex " + std::to_string(v + 1) +
                             " of " + std::to_string(mesh.n_vertices()));
        const auto &p = mesh.vertices;
        const double twice_area =
          dealii::cross_product_3d(p[tri[1]] - p[tri[0]], p[tri[2]] - p[tri[0]]).norm();
        const double scale = (p[tri[1]] - p[tri[0]]).norm_square() +
                             (p[tri[2]] - p[tri[0]]).norm_square();
        if (!(twice_area > 1e-12 * scale))
          throw InputError(what + ": triangle " + std::to_string(t + 1) +
                           " is degenerate (zero area or repeated vertex)");
      }

    // Drop vertices no triangle uses: deal.II would drop them too and shift
    // the numbering that ties vertices to degrees of freedom.
    std::vector<unsigned int> new_index(mesh.n_vertices(), dealii::numbers::invalid_unsigned_int);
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
      if (new_index[w.vertices[0]] != dealii::numbers::invalid_unsigned_int &&
          new_index[w.vertices[1]] != dealii::numbers::invalid_unsigned_int)
        {
          w.vertices = {new_index[w.vertices[0]], new_index[w.vertices[1]]};
          wires.push_back(w);
        }
    mesh.vertices   = std::move(used);
    mesh.wire_edges = std::move(wires);

    const auto edges = edge_triangles(mesh);
    for (const auto &[edge, tris] : edges)
      if (tris.size() > 2)
        throw InputError(what + ": edge (" + std::to_string(edge.first + 1) +
                         ", " + std::to_string(edge.second + 1) + ") is shared by " +
                         std::to_string(tris.size()) +
                         " triangles; non-manifold junctions (foams) are not "
                         "supported yet");

    // Every boundary edge is a wire; unnamed ones get the default id.
    {
      std::set<Edge> named;
      for (const auto &w : mesh.wire_edges)
        named.insert(sorted(w.vertices[0], w.vertices[1]));
      for (const auto &[edge, tris] : edges)
        if (tris.size() == 1 && !named.count(edge))
          mesh.wire_edges.push_back({{edge.first, edge.second}, mesh.default_wire_id});
    }

    // Breadth-first orientation: a neighbour must traverse the shared edge
    // in the opposite direction.
    std::vector<int> state(mesh.n_triangles(), 0); // 0 unseen, 1 kept
    unsigned int     n_components = 0;
    std::vector<unsigned int> component = triangle_components(mesh, n_components);
    std::vector<double> volume(n_components, 0.);
    std::vector<bool>   closed(n_components, true);
    for (const auto &[edge, tris] : edges)
      if (tris.size() == 1)
        closed[component[tris[0]]] = false;

    for (unsigned int seed = 0; seed < mesh.n_triangles(); ++seed)
      {
        if (state[seed])
          continue;
        state[seed] = 1;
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
                for (const unsigned int n : edges.at(sorted(a, b)))
                  {
                    if (n == t)
                      continue;
                    const bool agrees = has_directed_edge(mesh.triangles[n], b, a);
                    if (state[n])
                      {
                        if (!agrees)
                          throw InputError(what + ": the surface is not orientable "
                                                  "(Moebius-like)");
                        continue;
                      }
                    if (!agrees)
                      std::swap(mesh.triangles[n][0], mesh.triangles[n][1]);
                    state[n] = 1;
                    todo.push(n);
                  }
              }
          }
      }
    for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
      volume[component[t]] += signed_volume_sixfold(mesh, t);
    for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
      if (closed[component[t]] && volume[component[t]] < 0)
        {
          std::swap(mesh.triangles[t][0], mesh.triangles[t][1]);
          if (!mesh.regions.empty())
            std::swap(mesh.regions[t][0], mesh.regions[t][1]);
        }
  }

  std::vector<unsigned int> triangle_components(const SurfaceMesh &mesh,
                                                unsigned int &n_components)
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
    std::vector<unsigned int> component(mesh.n_triangles());
    for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
      {
        const unsigned int root = find(mesh.triangles[t][0]);
        const auto it = label.emplace(root, label.size()).first;
        component[t] = it->second;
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

  SurfaceMesh surface_mesh_from(const dealii::Triangulation<2, 3> &tria)
  {
    SurfaceMesh mesh;
    std::vector<unsigned int> index(tria.n_vertices(), dealii::numbers::invalid_unsigned_int);
    const auto &points = tria.get_vertices();
    const auto  local  = [&](unsigned int v) {
      if (index[v] == dealii::numbers::invalid_unsigned_int)
        {
          index[v] = mesh.vertices.size();
          mesh.vertices.push_back(points[v]);
        }
      return index[v];
    };
    for (const auto &cell : tria.active_cell_iterators())
      {
        if (cell->n_vertices() != 3)
          throw InputError("the mesh has non-triangular cells; lamella works on "
                           "triangle meshes");
        mesh.triangles.push_back(
          {local(cell->vertex_index(0)), local(cell->vertex_index(1)), local(cell->vertex_index(2))});
        for (const unsigned int f : cell->face_indices())
          if (cell->face(f)->at_boundary())
            mesh.wire_edges.push_back({{local(cell->face(f)->vertex_index(0)),
                                        local(cell->face(f)->vertex_index(1))},
                                       cell->face(f)->boundary_id()});
      }
    return mesh;
  }

  void refine_uniformly(SurfaceMesh &mesh, unsigned int times)
  {
    if (times == 0)
      return;
    dealii::Triangulation<2, 3> tria;
    build_triangulation(mesh, tria);
    tria.refine_global(times);
    mesh = surface_mesh_from(tria);
  }
} // namespace lamella
