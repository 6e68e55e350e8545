#include <lamella/base/errors.h>
#include <lamella/mesh/region_labels.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace lamella
{
  namespace
  {
    /// One triangle around an edge (a, b): its angle about the edge and the
    /// regions on its side towards larger angles and towards smaller ones.
    struct Fin
    {
      double       angle;
      unsigned int triangle;
      int          ahead, behind;
    };
  } // namespace

  unsigned int n_regions(const SurfaceMesh &mesh)
  {
    int largest = 0;
    for (const auto &r : mesh.regions)
      largest = std::max({largest, r[0], r[1]});
    return largest + 1;
  }

  void label_components(SurfaceMesh &mesh)
  {
    if (mesh.labelled())
      return;
    unsigned int              n = 0;
    const auto                component = triangle_components(mesh, n);
    std::vector<bool>         closed(n, true);
    const EdgeIncidence       edges(mesh);
    for (unsigned int e = 0; e < edges.n_edges(); ++e)
      if (edges.valence(e) == 1)
        closed[component[edges.triangle[edges.offset[e]]]] = false;
    std::vector<int> region(n, 0);
    int              next = 1;
    for (unsigned int c = 0; c < n; ++c)
      if (closed[c])
        region[c] = next++;
    mesh.regions.resize(mesh.n_triangles());
    for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
      mesh.regions[t] = {{region[component[t]], 0}};
  }

  std::vector<double> region_volumes(const SurfaceMesh &mesh)
  {
    std::vector<double> volume(n_regions(mesh), 0.);
    for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
      {
        const auto  &p   = mesh.vertices;
        const auto  &tri = mesh.triangles[t];
        const double v   = dealii::cross_product_3d(p[tri[0]], p[tri[1]]) * p[tri[2]] / 6;
        volume[mesh.regions[t][0]] += v;
        volume[mesh.regions[t][1]] -= v;
      }
    volume[0] = 0;
    return volume;
  }

  void check_region_labels(const SurfaceMesh &mesh, const EdgeIncidence &edges, const std::string &what)
  {
    const auto &x = mesh.vertices;
    std::vector<Fin> fins;
    for (unsigned int e = 0; e < edges.n_edges(); ++e)
      {
        if (edges.valence(e) < 2)
          continue;
        const unsigned int a = edges.vertices[e][0], b = edges.vertices[e][1];
        dealii::Tensor<1, 3> axis = x[b] - x[a];
        axis /= axis.norm();
        fins.clear();
        dealii::Tensor<1, 3> reference, across;
        for (unsigned int i = edges.offset[e]; i < edges.offset[e + 1]; ++i)
          {
            const unsigned int t   = edges.triangle[i];
            const auto        &tri = mesh.triangles[t];
            // The fin's direction: from the edge to the opposite vertex,
            // perpendicular to the edge. (Found by value: orienting the
            // films may have reordered the triangle's vertices.)
            const unsigned int   opposite = tri[0] != a && tri[0] != b ? tri[0] : (tri[1] != a && tri[1] != b ? tri[1] : tri[2]);
            dealii::Tensor<1, 3> d        = x[opposite] - x[a];
            d -= (d * axis) * axis;
            d /= d.norm();
            if (fins.empty())
              {
                reference = d;
                across    = dealii::cross_product_3d(axis, reference);
              }
            const dealii::Tensor<1, 3> normal =
              dealii::cross_product_3d(x[tri[1]] - x[tri[0]], x[tri[2]] - x[tri[0]]);
            // axis x d points towards larger angles; the front side faces
            // that way if the normal does.
            const bool front_ahead = normal * dealii::cross_product_3d(axis, d) > 0;
            const auto &r          = mesh.regions[t];
            fins.push_back({std::atan2(d * across, d * reference), t, front_ahead ? r[1] : r[0],
                            front_ahead ? r[0] : r[1]});
          }
        std::sort(fins.begin(), fins.end(), [](const Fin &p, const Fin &q) { return p.angle < q.angle; });
        for (unsigned int k = 0; k < fins.size(); ++k)
          {
            const Fin &here = fins[k], &next = fins[(k + 1) % fins.size()];
            if (here.ahead != next.behind)
              throw InputError(what + ": at " + edge_name(a, b) + " triangles " + std::to_string(here.triangle + 1) +
                               " and " + std::to_string(next.triangle + 1) + " disagree on the region between them (" +
                               std::to_string(here.ahead) + " vs " + std::to_string(next.behind) +
                               "): the region labels disagree with the orientation");
          }
      }

    // Closed bubbles: the directed edges of the films around region r,
    // oriented out of r, cancel in pairs.
    std::map<std::pair<int, std::array<unsigned int, 2>>, int> balance;
    for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
      {
        const auto &r = mesh.regions[t];
        if (r[0] == r[1])
          continue;
        for (unsigned int side = 0; side < 2; ++side)
          {
            if (r[side] == 0)
              continue;
            const int sign = side == 0 ? 1 : -1; // behind: normal points out of r
            for (unsigned int k = 0; k < 3; ++k)
              {
                const unsigned int p = mesh.triangles[t][k], q = mesh.triangles[t][(k + 1) % 3];
                balance[{r[side], {{std::min(p, q), std::max(p, q)}}}] += p < q ? sign : -sign;
              }
          }
      }
    for (const auto &[key, count] : balance)
      if (count != 0)
        throw InputError(what + ": region " + std::to_string(key.first) + " is not closed: its films leave " +
                         edge_name(key.second[0], key.second[1]) +
                         " open (a bubble's films must enclose it; open films have the same region on both "
                         "sides)");

    const auto        volume = region_volumes(mesh);
    std::vector<bool> used(volume.size(), false);
    for (const auto &r : mesh.regions)
      used[r[0]] = used[r[1]] = true;
    for (unsigned int r = 1; r < volume.size(); ++r)
      if (used[r] && !(volume[r] > 0))
        throw InputError(what + ": region " + std::to_string(r) + " encloses a volume of " + std::to_string(volume[r]) +
                         ": the region labels disagree with the orientation (labels are 'behind in-front', "
                         "the normal pointing out of the first)");
  }
} // namespace lamella
