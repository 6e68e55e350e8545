#include <lamella/mesh/junction_graph.h>

#include <numeric>

namespace lamella
{
  namespace
  {
    /// Union-find with path halving.
    struct Partition
    {
      std::vector<unsigned int> parent;
      explicit Partition(unsigned int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
      unsigned int find(unsigned int i)
      {
        while (parent[i] != i)
          i = parent[i] = parent[parent[i]];
        return i;
      }
      void join(unsigned int i, unsigned int j) { parent[find(i)] = find(j); }
    };
  } // namespace

  JunctionGraph::JunctionGraph(const SurfaceMesh &mesh)
  {
    const EdgeIncidence edges(mesh);

    // Films: triangles joined across manifold edges.
    Partition films(mesh.n_triangles());
    for (unsigned int e = 0; e < edges.n_edges(); ++e)
      if (edges.valence(e) == 2)
        films.join(edges.triangle[edges.offset[e]], edges.triangle[edges.offset[e] + 1]);
    std::vector<unsigned int> id(mesh.n_triangles(), dealii::numbers::invalid_unsigned_int);
    film_of_triangle.resize(mesh.n_triangles());
    for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
      {
        unsigned int &f = id[films.find(t)];
        if (f == dealii::numbers::invalid_unsigned_int)
          {
            f = film_regions.size();
            film_regions.push_back(mesh.labelled() ? mesh.regions[t] : std::array<int, 2>{{0, 0}});
          }
        film_of_triangle[t] = f;
      }

    // Border edges, and how many meet at each vertex.
    std::vector<unsigned int> border_degree(mesh.n_vertices(), 0);
    for (unsigned int e = 0; e < edges.n_edges(); ++e)
      if (edges.valence(e) > 2)
        {
          BorderEdge b{edges.vertices[e], {}, 0};
          for (unsigned int i = edges.offset[e]; i < edges.offset[e + 1]; ++i)
            b.triangles.push_back(edges.triangle[i]);
          ++border_degree[b.vertices[0]];
          ++border_degree[b.vertices[1]];
          border_edges.push_back(std::move(b));
        }
    std::vector<bool> on_wire(mesh.n_vertices(), false);
    for (const auto &w : mesh.wire_edges)
      on_wire[w.vertices[0]] = on_wire[w.vertices[1]] = true;
    std::vector<bool> junction(mesh.n_vertices(), false);
    for (unsigned int v = 0; v < mesh.n_vertices(); ++v)
      if (border_degree[v] > 0 && (border_degree[v] != 2 || on_wire[v]))
        {
          junction[v] = true;
          junction_vertices.push_back(v);
        }

    // Borders: border edges joined through vertices that are no junction.
    Partition borders(border_edges.size());
    std::vector<unsigned int> first_edge_at(mesh.n_vertices(), dealii::numbers::invalid_unsigned_int);
    for (unsigned int b = 0; b < border_edges.size(); ++b)
      for (const unsigned int v : border_edges[b].vertices)
        if (!junction[v])
          {
            if (first_edge_at[v] == dealii::numbers::invalid_unsigned_int)
              first_edge_at[v] = b;
            else
              borders.join(b, first_edge_at[v]);
          }
    std::vector<unsigned int> border_id(border_edges.size(), dealii::numbers::invalid_unsigned_int);
    for (unsigned int b = 0; b < border_edges.size(); ++b)
      {
        unsigned int &i = border_id[borders.find(b)];
        if (i == dealii::numbers::invalid_unsigned_int)
          i = n_borders++;
        border_edges[b].border = i;
      }
  }

  PlateauCounts count_plateau(const SurfaceMesh &mesh)
  {
    const EdgeIncidence       edges(mesh);
    std::vector<unsigned int> borders(mesh.n_vertices(), 0);
    std::vector<char>         on_wire(mesh.n_vertices(), 0);
    PlateauCounts             counts;
    for (unsigned int e = 0; e < edges.n_edges(); ++e)
      {
        const unsigned int valence = edges.valence(e);
        if (valence == 1)
          on_wire[edges.vertices[e][0]] = on_wire[edges.vertices[e][1]] = 1;
        if (valence < 3)
          continue;
        (valence == 3 ? counts.borders_three : counts.borders_other) += 1;
        ++borders[edges.vertices[e][0]];
        ++borders[edges.vertices[e][1]];
      }
    for (unsigned int v = 0; v < mesh.n_vertices(); ++v)
      if (!on_wire[v] && borders[v] > 0 && borders[v] != 2)
        (borders[v] == 4 ? counts.junctions_four : counts.junctions_other) += 1;
    return counts;
  }
} // namespace lamella
