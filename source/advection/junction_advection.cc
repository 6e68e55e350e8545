#include <lamella/advection/junction_advection.h>

#include <algorithm>

namespace lamella
{
  namespace
  {
    /// A film a path may branch into, with its (positive) flux.
    struct Candidate
    {
      unsigned int  triangle;
      unsigned char edge;
      double        flux;
    };
  } // namespace

  JunctionBranching::JunctionBranching(const SurfaceFEM &f, const SurfaceTracer &t, unsigned int max_paths,
                                       unsigned int max_junctions)
    : fem(&f), tracer(&t), path_cap(std::max(1u, max_paths)), junction_cap(max_junctions)
  {
    const SurfaceMesh   &mesh   = f.mesh();
    const JunctionGraph *graph  = f.junctions();
    border_of.assign(3 * mesh.n_triangles(), -1);
    side_begin.push_back(0);
    if (graph)
      for (unsigned int b = 0; b < graph->border_edges.size(); ++b)
        {
          const auto &edge = graph->border_edges[b];
          for (const unsigned int tri : edge.triangles)
            {
              const auto   &v = mesh.triangles[tri];
              unsigned char k = 0;
              while (v[k] == edge.vertices[0] || v[k] == edge.vertices[1])
                ++k;
              border_of[3 * tri + k] = b;
              sides.push_back({tri, k});
            }
          side_begin.push_back(sides.size());
        }

    // Sheet copies per model vertex.
    const unsigned int n = f.n_dofs(), n_sheet = f.sheet_mesh().n_vertices();
    copy_begin.assign(n + 1, 0);
    for (unsigned int s = 0; s < n_sheet; ++s)
      ++copy_begin[f.master_of(s) + 1];
    for (unsigned int v = 0; v < n; ++v)
      copy_begin[v + 1] += copy_begin[v];
    copies.resize(n_sheet);
    std::vector<unsigned int> fill(copy_begin.begin(), copy_begin.end() - 1);
    for (unsigned int s = 0; s < n_sheet; ++s)
      copies[fill[f.master_of(s)]++] = s;
  }

  double JunctionBranching::outflux(unsigned int t, unsigned int k) const
  {
    double ux, uy, nx, ny;
    tracer->to_frame(t, (*velocity)[t], ux, uy);
    tracer->outward_normal(t, k, nx, ny);
    return ux * nx + uy * ny;
  }

  void JunctionBranching::walk(const Location &start, double dx, double dy, const Transport &transport,
                               double weight, bool backward, std::vector<Path> &paths, Summary &summary) const
  {
    unsigned int alive = 1;
    walk(start, -1, dx, dy, transport, weight, backward, 0, alive, paths, summary);
  }

  void JunctionBranching::walk(Location location, int entered, double dx, double dy, Transport transport,
                               double weight, bool backward, unsigned int depth, unsigned int &alive,
                               std::vector<Path> &paths, Summary &summary) const
  {
    const SurfaceTracer::Walk w = entered < 0 ? tracer->walk(location, dx, dy, transport)
                                              : tracer->walk_from_edge(location, entered, dx, dy, transport);
    summary.crossings = std::max(summary.crossings, w.crossings);
    summary.capped    = summary.capped || w.capped;
    summary.wire      = summary.wire || w.wire;
    if (!w.junction)
      {
        paths.push_back({location, weight, transport});
        return;
      }

    // Eq. 29: the other films on the border whose flow enters it (leaves
    // it, for a forward trace), by flux. (A seam of the sheets is no
    // border: the path stops there as at a wire.)
    const int    border = border_of[3 * location.triangle + w.edge];
    if (border < 0)
      {
        summary.wire = true;
        paths.push_back({location, weight, transport});
        return;
      }
    const double sign   = backward ? 1 : -1;
    Candidate    found[8];
    unsigned int n = 0;
    double       total = 0;
    for (unsigned int i = side_begin[border]; i < side_begin[border + 1]; ++i)
      {
        const Side &s = sides[i];
        if (s.triangle == location.triangle)
          continue;
        const double f = sign * outflux(s.triangle, s.edge);
        if (!(f > 0))
          continue;
        if (n == 8) // more films on one border than foams have: keep the strongest
          {
            auto weakest = std::min_element(found, found + n, [](auto &a, auto &b) { return a.flux < b.flux; });
            if (f <= weakest->flux)
              continue;
            total -= weakest->flux;
            *weakest = {s.triangle, s.edge, f};
          }
        else
          found[n++] = {s.triangle, s.edge, f};
        total += f;
      }
    if (n == 0)
      {
        // No flow through the border on this side: it is a wire here.
        summary.wire = true;
        paths.push_back({location, weight, transport});
        return;
      }
    if (n > 1 && (depth >= junction_cap || alive + n - 1 > path_cap))
      {
        // The cap: on into the largest share only, with the whole weight.
        found[0] = *std::max_element(found, found + n, [](auto &a, auto &b) { return a.flux < b.flux; });
        total    = found[0].flux;
        n        = 1;
      }
    summary.branched = summary.branched || n > 1;
    alive += n - 1;

    // The point on the border, in each film's triangle: the same two edge
    // coordinates at the same (model) vertices.
    const auto        &here = tracer->vertices_of(location.triangle);
    const unsigned int k1 = (w.edge + 1) % 3, k2 = (w.edge + 2) % 3;
    const unsigned int m1 = fem->master_of(here[k1]), m2 = fem->master_of(here[k2]);
    for (unsigned int c = 0; c < n; ++c)
      {
        const auto &there = tracer->vertices_of(found[c].triangle);
        Location    next{found[c].triangle, {{0, 0, 0}}};
        for (unsigned int k = 0; k < 3; ++k)
          if (fem->master_of(there[k]) == m1)
            next.barycentric[k] = location.barycentric[k1];
          else if (fem->master_of(there[k]) == m2)
            next.barycentric[k] = location.barycentric[k2];
        const Transport R = tracer->unfolding(location.triangle, w.edge, found[c].triangle, found[c].edge);
        Transport       Q = transport;
        SurfaceTracer::multiply_from_left(R, Q);
        walk(next, found[c].edge, R[0] * w.rest[0] + R[1] * w.rest[1], R[2] * w.rest[0] + R[3] * w.rest[1], Q,
             weight * found[c].flux / total, backward, depth + 1, alive, paths, summary);
      }
  }

  void JunctionBranching::vertex_branches(unsigned int v, bool backward,
                                          std::vector<std::pair<unsigned int, double>> &out) const
  {
    out.clear();
    const unsigned int begin = copy_begin[v], end = copy_begin[v + 1];
    if (end - begin == 1)
      {
        out.emplace_back(copies[begin], 1.);
        return;
      }
    // Per copy (film), the flux through its border edges at v, each edge
    // weighted by its length.
    const auto  &x         = fem->sheet_mesh().vertices;
    const double sign      = backward ? 1 : -1;
    bool         on_border = false;
    double       total     = 0;
    for (unsigned int i = begin; i < end; ++i)
      {
        const unsigned int s    = copies[i];
        double             flux = 0;
        for (unsigned int j = tracer->incident_begin(s); j < tracer->incident_end(s); ++j)
          {
            const unsigned int t = tracer->incident_triangles()[j];
            const auto        &tv = tracer->vertices_of(t);
            const unsigned int corner = tv[0] == s ? 0 : (tv[1] == s ? 1 : 2);
            for (const unsigned int e : {(corner + 1) % 3, (corner + 2) % 3})
              if (border_of[3 * t + e] >= 0)
                {
                  on_border = true;
                  flux += x[tv[(e + 1) % 3]].distance(x[tv[(e + 2) % 3]]) * sign * outflux(t, e);
                }
          }
        if (flux > 0)
          {
            out.emplace_back(s, flux);
            total += flux;
          }
      }
    if (!on_border)
      {
        // Films touching at a vertex only: no border to branch at.
        out.assign(1, {copies[begin], 1.});
        return;
      }
    if (out.empty())
      {
        // No film flows into the border here (flow along it or away from
        // it): each film's own trace, equally weighted; those that point
        // into the border stop on it.
        for (unsigned int i = begin; i < end; ++i)
          out.emplace_back(copies[i], 1. / (end - begin));
        return;
      }
    for (auto &[s, w] : out)
      w /= total;
  }
} // namespace lamella
