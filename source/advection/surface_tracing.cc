// Paths over a static triangle surface: adjacency, per-triangle frames,
// walking by unfolding each neighbour into the current plane, and the
// parallel transport the unfoldings compose to.

#include <deal.II/base/exceptions.h>
#include <deal.II/base/parallel.h>

#include <lamella/advection/surface_tracer.h>
#include <lamella/base/errors.h>
#include <lamella/mesh/sheets.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace lamella
{
  namespace
  {
    struct HalfEdge
    {
      unsigned int  lo, hi, triangle;
      unsigned char k;
    };

    unsigned char local_index(const std::array<unsigned int, 3> &v, unsigned int vertex)
    {
      return v[0] == vertex ? 0 : (v[1] == vertex ? 1 : 2);
    }

    /// Barycentric coordinates clamped to >= 0 and renormalised.
    inline void clamp_barycentric(double l0, double l1, double l2, std::array<double, 3> &out)
    {
      l0               = l0 > 0 ? l0 : 0;
      l1               = l1 > 0 ? l1 : 0;
      l2               = l2 > 0 ? l2 : 0;
      const double sum = l0 + l1 + l2;
      if (sum > 0)
        {
          const double inverse = 1 / sum;
          out                  = {{l0 * inverse, l1 * inverse, l2 * inverse}};
        }
      else
        out = {{1. / 3, 1. / 3, 1. / 3}};
    }
  } // namespace

  SurfaceTracer::SurfaceTracer(const SurfaceMesh &m, unsigned int max_crossings)
    : mesh(&m), cap(max_crossings)
  {
    const unsigned int nt = m.n_triangles(), nv = m.n_vertices();
    triangles.resize(nt);
    cells.resize(nt);
    area.resize(nt);

    for (unsigned int t = 0; t < nt; ++t)
      {
        triangles[t].v = m.triangles[t];
        for (const unsigned int v : triangles[t].v)
          if (v >= nv)
            throw InputError("SurfaceTracer: triangle " + std::to_string(t) +
                             " has a vertex index out of range");
      }

    // Adjacency: the half-edges sorted by their end vertices; an edge with
    // exactly two triangles that is not a wire joins them.
    std::vector<HalfEdge> halves;
    halves.reserve(3 * nt);
    for (unsigned int t = 0; t < nt; ++t)
      for (unsigned char k = 0; k < 3; ++k)
        {
          const unsigned int u = triangles[t].v[(k + 1) % 3], w = triangles[t].v[(k + 2) % 3];
          halves.push_back({std::min(u, w), std::max(u, w), t, k});
        }
    const auto by_edge = [](const HalfEdge &x, const HalfEdge &y) {
      return x.lo < y.lo || (x.lo == y.lo && (x.hi < y.hi || (x.hi == y.hi && x.triangle < y.triangle)));
    };
    std::sort(halves.begin(), halves.end(), by_edge);
    std::vector<std::pair<unsigned int, unsigned int>> wires, borders;
    for (const auto &w : m.wire_edges)
      (w.id == plateau_border_id ? borders : wires)
        .emplace_back(std::min(w.vertices[0], w.vertices[1]), std::max(w.vertices[0], w.vertices[1]));
    std::sort(wires.begin(), wires.end());
    std::sort(borders.begin(), borders.end());

    for (unsigned int i = 0; i < halves.size();)
      {
        unsigned int j = i + 1;
        while (j < halves.size() && halves[j].lo == halves[i].lo && halves[j].hi == halves[i].hi)
          ++j;
        const bool wire =
          std::binary_search(wires.begin(), wires.end(), std::make_pair(halves[i].lo, halves[i].hi));
        const bool border =
          std::binary_search(borders.begin(), borders.end(), std::make_pair(halves[i].lo, halves[i].hi));
        for (unsigned int h = i; h < j; ++h)
          {
            Cell               &C = cells[halves[h].triangle];
            const unsigned char k = halves[h].k;
            C.neighbour[k]        = border ? -2 : -1;
            C.first[k] = C.second[k] = C.opposite[k] = 0;
            C.rotation[k]                            = identity;
          }
        if (j == i + 2 && !wire)
          for (unsigned int side = 0; side < 2; ++side)
            {
              const HalfEdge &me = halves[i + side], &other = halves[i + 1 - side];
              const Triangle &T = triangles[me.triangle], &U = triangles[other.triangle];
              Cell           &C = cells[me.triangle];
              const unsigned int v1 = T.v[(me.k + 1) % 3], v2 = T.v[(me.k + 2) % 3];
              C.neighbour[me.k] = other.triangle;
              C.first[me.k]     = local_index(U.v, v1);
              C.second[me.k]    = local_index(U.v, v2);
              C.opposite[me.k]  = other.k;

            }
        i = j;
      }

    // Triangles around each vertex, with area weights.
    incident_offset.assign(nv + 1, 0);
    for (const Triangle &T : triangles)
      for (const unsigned int v : T.v)
        ++incident_offset[v + 1];
    for (unsigned int v = 0; v < nv; ++v)
      incident_offset[v + 1] += incident_offset[v];
    incident.resize(3 * nt);
    incident_corner.resize(3 * nt);
    incident_weight.resize(3 * nt);
    std::vector<unsigned int> fill(incident_offset.begin(), incident_offset.end() - 1);
    for (unsigned int t = 0; t < nt; ++t)
      for (unsigned char k = 0; k < 3; ++k)
        {
          const unsigned int v = triangles[t].v[k];
          incident[fill[v]]        = t;
          incident_corner[fill[v]] = k;
          ++fill[v];
        }
    for (unsigned int v = 0; v < nv; ++v)
      if (incident_offset[v] == incident_offset[v + 1])
        throw InputError("SurfaceTracer: vertex " + std::to_string(v) + " is in no triangle");
    update_geometry();
  }

  void SurfaceTracer::set_frame(unsigned int t)
  {
    const SurfaceMesh      &m = *mesh;
    Triangle               &T = triangles[t];
    Cell                   &C = cells[t];
    const dealii::Point<3> &p0 = m.vertices[T.v[0]], &p1 = m.vertices[T.v[1]], &p2 = m.vertices[T.v[2]];
    const Tangent           e1 = p1 - p0, e2 = p2 - p0;
    const Tangent           cross      = dealii::cross_product_3d(e1, e2);
    const double            twice_area = cross.norm();
    if (!(twice_area > 0 && std::isfinite(twice_area) && e1.norm() > 0))
      throw NumericalBreakdown("surface tracer: triangle " + std::to_string(t) + " is degenerate");
    const Tangent n = cross / twice_area;
    const Tangent a = e1 / e1.norm();
    const Tangent b = dealii::cross_product_3d(n, a);
    for (unsigned int d = 0; d < 3; ++d)
      {
        T.a[d] = a[d];
        T.b[d] = b[d];
      }
    // Vertices in the frame: q0 = 0, q1 on the a axis, q2 above it.
    const double q[3][2]       = {{0, 0}, {e1.norm(), 0}, {e2 * a, e2 * b}};
    const double twice_area_2d = q[1][0] * q[2][1];
    for (unsigned int k = 0; k < 3; ++k)
      {
        // grad lambda_k = perp(q_{k+2} - q_{k+1}) / 2A, perp(x, y) = (-y, x).
        const double dx     = q[(k + 2) % 3][0] - q[(k + 1) % 3][0];
        const double dy     = q[(k + 2) % 3][1] - q[(k + 1) % 3][1];
        C.g[k][0]           = -dy / twice_area_2d;
        C.g[k][1]           = dx / twice_area_2d;
        C.g_inverse_norm[k] = twice_area_2d / std::sqrt(dx * dx + dy * dy);
      }
    area[t] = 0.5 * twice_area;
  }

  void SurfaceTracer::update_geometry()
  {
    const unsigned int nt = triangles.size(), nv = incident_offset.size() - 1;
    const SurfaceMesh &m  = *mesh;
    dealii::parallel::apply_to_subranges(
      0u, nt, [this](unsigned int begin, unsigned int end) {
        for (unsigned int t = begin; t < end; ++t)
          set_frame(t);
      },
      1024);
    dealii::parallel::apply_to_subranges(
      0u, nt, [this](unsigned int begin, unsigned int end) {
        for (unsigned int t = begin; t < end; ++t)
          for (unsigned int k = 0; k < 3; ++k)
            if (cells[t].neighbour[k] >= 0)
              // Unfolding: the edge direction stays, this triangle's
              // outward edge normal goes to the neighbour's inward one.
              cells[t].rotation[k] = unfolding(t, k, cells[t].neighbour[k], cells[t].opposite[k]);
      },
      1024);
    for (unsigned int i = 0; i < incident.size(); ++i)
      incident_weight[i] = area[incident[i]];
    // Weights: area weights A_t, corrected to A_t (1 + theta lambda . d_t)
    // with d_t the centroid's offset from the vertex in the vertex's
    // tangent plane and lambda such that sum w_t d_t = 0 (the average is
    // exact for linear fields); theta <= 1 keeps every weight >= 0, so the
    // average stays convex (at wires, where exactness would need negative
    // weights, it is the most nearly exact convex one).
    dealii::parallel::apply_to_subranges(
      0u, nv,
      [&](unsigned int first, unsigned int last) {
        std::vector<std::array<double, 2>> d;
        for (unsigned int v = first; v < last; ++v)
          {
            const unsigned int begin = incident_offset[v], end = incident_offset[v + 1];
            Tangent normal;
            for (unsigned int i = begin; i < end; ++i)
              {
                const Triangle &T = triangles[incident[i]];
                normal += incident_weight[i] * dealii::cross_product_3d(Tangent{{T.a[0], T.a[1], T.a[2]}},
                                                                        Tangent{{T.b[0], T.b[1], T.b[2]}});
              }
            normal /= normal.norm();
            Tangent e1 = std::abs(normal[0]) < 0.6 ? Tangent{{1, 0, 0}} : Tangent{{0, 1, 0}};
            e1 -= (e1 * normal) * normal;
            e1 /= e1.norm();
            const Tangent e2 = dealii::cross_product_3d(normal, e1);

            d.resize(end - begin);
            double C[3] = {0, 0, 0}, moment[2] = {0, 0}, area_sum = 0, scale = 0;
            for (unsigned int i = begin; i < end; ++i)
              {
                const auto   &tv = triangles[incident[i]].v;
                const Tangent c  = (m.vertices[tv[0]] + m.vertices[tv[1]] + m.vertices[tv[2]]) / 3. - m.vertices[v];
                auto         &di = d[i - begin];
                di               = {{c * e1, c * e2}};
                const double  A  = incident_weight[i];
                C[0] += A * di[0] * di[0];
                C[1] += A * di[0] * di[1];
                C[2] += A * di[1] * di[1];
                moment[0] += A * di[0];
                moment[1] += A * di[1];
                area_sum += A;
                scale += A * (di[0] * di[0] + di[1] * di[1]);
              }
            const double det = C[0] * C[2] - C[1] * C[1];
            double       lambda[2] = {0, 0};
            if (det > 1e-10 * scale * scale)
              {
                lambda[0] = -(C[2] * moment[0] - C[1] * moment[1]) / det;
                lambda[1] = -(-C[1] * moment[0] + C[0] * moment[1]) / det;
              }
            double theta = 1;
            for (const auto &di : d)
              {
                const double ld = lambda[0] * di[0] + lambda[1] * di[1];
                if (ld < 0)
                  theta = std::min(theta, 1 / -ld);
              }
            double sum = 0;
            for (unsigned int i = begin; i < end; ++i)
              {
                const auto &di = d[i - begin];
                incident_weight[i] *= std::max(0., 1 + theta * (lambda[0] * di[0] + lambda[1] * di[1]));
                sum += incident_weight[i];
              }
            if (!(sum > 1e-12 * area_sum))
              {
                // Cannot happen for theta <= 1 unless round-off: area weights.
                sum = 0;
                for (unsigned int i = begin; i < end; ++i)
                  sum += (incident_weight[i] = area[incident[i]]);
              }
            for (unsigned int i = begin; i < end; ++i)
              incident_weight[i] /= sum;
          }
      },
      256);
  }

  SurfaceTracer::Transport SurfaceTracer::unfolding(unsigned int t, unsigned int k, unsigned int u,
                                                    unsigned int l) const
  {
    const unsigned int v1 = triangles[t].v[(k + 1) % 3], v2 = triangles[t].v[(k + 2) % 3];
    Tangent            e = mesh->vertices[v2] - mesh->vertices[v1];
    e /= e.norm();
    double etx, ety, eux, euy, mtx, mty, mux, muy;
    to_frame(t, e, etx, ety);
    to_frame(u, e, eux, euy);
    const double nt_ = std::sqrt(etx * etx + ety * ety), nu = std::sqrt(eux * eux + euy * euy);
    etx /= nt_;
    ety /= nt_;
    eux /= nu;
    euy /= nu;
    outward_normal(t, k, mtx, mty);
    outward_normal(u, l, mux, muy);
    return {{eux * etx - mux * mtx, eux * ety - mux * mty, euy * etx - muy * mtx, euy * ety - muy * mty}};
  }

  void SurfaceTracer::walk(Location &location, double dx, double dy, Transport &transport,
                           Walk &result, int entered) const
  {
    const unsigned int start = location.triangle;
    result.start_triangle    = start;
    result.crossings         = 0;
    result.wire              = false;
    result.capped            = false;
    result.junction          = false;
    if (!(std::isfinite(dx) && std::isfinite(dy)))
      return;
    unsigned int t         = start;
    unsigned int crossings = 0;
    double       l0 = location.barycentric[0], l1 = location.barycentric[1], l2 = location.barycentric[2];
    // A path leaves no edge it runs along within 1e-12 rad: round-off must
    // not stop a path sliding along a wire. Squared, relative to |d|^2
    // (unfoldings keep |d|; it shrinks with the rest of the step).
    double tolerance2 = 1e-24 * (dx * dx + dy * dy);
    for (;;)
      {
        const Cell &C = cells[t];
        // Rates of the barycentric coordinates along the whole remaining
        // displacement: lambda(s) = lambda + s r, s in [0, 1].
        const double r[3] = {C.g[0][0] * dx + C.g[0][1] * dy, C.g[1][0] * dx + C.g[1][1] * dy,
                             C.g[2][0] * dx + C.g[2][1] * dy};
        const double l[3] = {l0, l1, l2};

        // The first edge the path reaches (lambda_k = 0) before s = 1, as
        // s = num / den without dividing. Never back through the edge just
        // entered (its rate is >= 0 up to round-off). At a vertex two edges
        // can tie at s = 0: the one the path leaves more steeply wins, then
        // the lower index.
        int    exit = -1;
        double num = 1, den = 1;
        for (int k = 0; k < 3; ++k)
          {
            const double rk = r[k];
            if (k == entered || !(rk < 0) ||
                rk * rk * C.g_inverse_norm[k] * C.g_inverse_norm[k] <= tolerance2)
              continue;
            const double a = l[k] * den, b = num * -rk;
            if (a < b || (a == b && exit >= 0 && rk < r[exit]))
              {
                num  = l[k];
                den  = -rk;
                exit = k;
              }
          }
        if (exit < 0)
          {
            clamp_barycentric(l0 + r[0], l1 + r[1], l2 + r[2], location.barycentric);
            location.triangle = t;
            result.crossings  = crossings;
            return;
          }

        // To the exit point on the edge: one coordinate there, the other 1
        // minus it (exactly on the edge).
        const double       s  = num / den;
        const unsigned int k1 = exit == 2 ? 0 : exit + 1, k2 = exit == 0 ? 2 : exit - 1;
        double             a1 = l[k1] + s * r[k1];
        a1                    = a1 < 0 ? 0 : (a1 > 1 ? 1 : a1);
        const double a2       = 1 - a1;
        const double rest     = 1 - s;
        dx *= rest;
        dy *= rest;
        tolerance2 *= rest * rest;

        const int next = C.neighbour[exit];
        if (next < 0 || crossings >= cap)
          {
            std::array<double, 3> &out = location.barycentric;
            out[exit]                  = 0;
            out[k1]                    = a1;
            out[k2]                    = a2;
            location.triangle          = t;
            result.crossings           = crossings;
            result.wire                = next == -1;
            result.junction            = next == -2 && crossings < cap;
            result.capped              = !result.wire && !result.junction;
            result.edge                = exit;
            result.rest[0]             = dx;
            result.rest[1]             = dy;
            return;
          }

        // Into the neighbour: the point keeps its two edge coordinates, the
        // displacement and the transport are unfolded about the edge.
        const unsigned int f = C.first[exit], g = C.second[exit];
        l0                  = f == 0 ? a1 : (g == 0 ? a2 : 0);
        l1                  = f == 1 ? a1 : (g == 1 ? a2 : 0);
        l2                  = f == 2 ? a1 : (g == 2 ? a2 : 0);
        const Transport &R  = C.rotation[exit];
        const double     x = dx, y = dy;
        dx = R[0] * x + R[1] * y;
        dy = R[2] * x + R[3] * y;
        multiply_from_left(R, transport);
        entered = C.opposite[exit];
        t       = next;
        ++crossings;
      }
  }

  void SurfaceTracer::start_at_vertex(unsigned int v, const Tangent &d, Location &location, double &x,
                                      double &y) const
  {
    // The corner at v whose wedge contains d projected into its plane: both
    // coordinates of the other two vertices grow along d. Scores are the
    // rates at which the path leaves the two edges at v (normalised).
    double       best_score = -std::numeric_limits<double>::infinity();
    unsigned int best       = incident_offset[v];
    x = y = 0;
    for (unsigned int i = incident_offset[v]; i < incident_offset[v + 1]; ++i)
      {
        const unsigned int t = incident[i];
        const unsigned int k = incident_corner[i];
        const Cell        &C = cells[t];
        double             px, py;
        to_frame(t, d, px, py);
        const unsigned int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
        const double s1 = (C.g[k1][0] * px + C.g[k1][1] * py) * C.g_inverse_norm[k1];
        const double s2 = (C.g[k2][0] * px + C.g[k2][1] * py) * C.g_inverse_norm[k2];
        const double score = std::min(s1, s2);
        if (score > best_score)
          {
            best_score = score;
            best       = i;
            x          = px;
            y          = py;
            if (score >= 0)
              break;
          }
      }
    location.triangle                           = incident[best];
    location.barycentric                        = {{0, 0, 0}};
    location.barycentric[incident_corner[best]] = 1;
  }

  void SurfaceTracer::walk_from_vertex(unsigned int v, const Tangent &d, Location &location,
                                       Transport &transport, Walk &result) const
  {
    double x, y;
    start_at_vertex(v, d, location, x, y);
    transport = identity;
    walk(location, x, y, transport, result);
  }

  dealii::Point<3> SurfaceTracer::position(const Location &location) const
  {
    const auto      &v = triangles[location.triangle].v;
    dealii::Point<3> p;
    for (unsigned int k = 0; k < 3; ++k)
      p += location.barycentric[k] * mesh->vertices[v[k]];
    return p;
  }
} // namespace lamella
