// Semi-Lagrangian advection of P1 scalars and P0 tangent vectors on a
// static surface: midpoint-rule departure points, interpolation, BFECC with
// a limiter, and on a foam traces that branch at Plateau borders. Every
// point is independent: both cores via TBB.

#include <deal.II/base/parallel.h>

#include <lamella/advection/semi_lagrangian.h>
#include <lamella/base/errors.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <string>

namespace lamella
{
  namespace
  {
    constexpr unsigned int grain = 512;

    template <typename Body>
    void parallel_for(unsigned int n, const Body &body)
    {
      dealii::parallel::apply_to_subranges(0u, n, body, grain);
    }

    /// In-plane frame coordinates of the reconstructed vector field U at a
    /// location.
    inline void evaluate(const SurfaceTracer &tracer, const std::vector<Tangent> &U,
                         const SurfaceTracer::Location &L, double &x, double &y)
    {
      const auto &v = tracer.vertices_of(L.triangle);
      Tangent     u;
      for (unsigned int d = 0; d < 3; ++d)
        u[d] = L.barycentric[0] * U[v[0]][d] + L.barycentric[1] * U[v[1]][d] +
               L.barycentric[2] * U[v[2]][d];
      tracer.to_frame(L.triangle, u, x, y);
    }

    /// Q^T (x, y): end frame back to start frame.
    inline void transport_back(const SurfaceTracer::Transport &Q, double &x, double &y)
    {
      const double a = Q[0] * x + Q[2] * y, b = Q[1] * x + Q[3] * y;
      x = a;
      y = b;
    }

    template <typename T>
    void resize(std::vector<T> &v, unsigned int n)
    {
      if (v.size() != n)
        v.resize(n);
    }

    void resize(Vector &v, unsigned int n)
    {
      if (v.size() != n)
        v.reinit(n, true);
    }

    /// Per-subrange sums of trace statistics, merged with atomics.
    struct Tally
    {
      std::atomic<unsigned long> crossings{0};
      std::atomic<unsigned int>  max_crossings{0}, capped{0}, wire{0}, branched{0};

      void merge(unsigned long c, unsigned int m, unsigned int cap, unsigned int w, unsigned int b)
      {
        crossings += c;
        capped += cap;
        wire += w;
        branched += b;
        unsigned int old = max_crossings.load();
        while (m > old && !max_crossings.compare_exchange_weak(old, m))
          ;
      }
    };

    /// The branched traces of one subrange: (dof, its paths).
    using BranchedTraces = std::vector<std::pair<unsigned int, std::vector<JunctionBranching::Path>>>;

    /// Orders the branched traces by dof and stores them as CSR.
    void store_paths(std::vector<BranchedTraces> &chunks, unsigned int n,
                     SemiLagrangianAdvection::Traces &traces)
    {
      traces.path_begin.assign(n + 1, 0);
      traces.paths.clear();
      BranchedTraces all;
      for (auto &chunk : chunks)
        for (auto &item : chunk)
          all.push_back(std::move(item));
      std::sort(all.begin(), all.end(), [](const auto &a, const auto &b) { return a.first < b.first; });
      for (const auto &[i, paths] : all)
        traces.path_begin[i + 1] = paths.size();
      for (unsigned int i = 0; i < n; ++i)
        traces.path_begin[i + 1] += traces.path_begin[i];
      for (auto &item : all)
        traces.paths.insert(traces.paths.end(), item.second.begin(), item.second.end());
    }
  } // namespace

  SemiLagrangianAdvection::SemiLagrangianAdvection(const SurfaceFEM &f, unsigned int max_crossings,
                                                   bool branch_at_junctions)
    : fem(&f), surface(f.sheet_mesh(), max_crossings), n_vertex_dofs(f.n_dofs())
  {
    if (f.junctions() && branch_at_junctions)
      junction = std::make_unique<JunctionBranching>(f, surface);
  }

  void SemiLagrangianAdvection::vertex_vectors(const std::vector<Tangent> &cell_vectors,
                                               std::vector<Tangent> &at_vertices) const
  {
    AssertThrow(cell_vectors.size() == surface.n_triangles(),
                dealii::ExcDimensionMismatch(cell_vectors.size(), surface.n_triangles()));
    resize(at_vertices, surface.n_vertices());
    const auto &tri = surface.incident_triangles();
    const auto &w   = surface.incident_weights();
    parallel_for(surface.n_vertices(), [&](unsigned int begin, unsigned int end) {
      for (unsigned int v = begin; v < end; ++v)
        {
          Tangent sum;
          for (unsigned int i = surface.incident_begin(v); i < surface.incident_end(v); ++i)
            sum += w[i] * cell_vectors[tri[i]];
          at_vertices[v] = sum;
        }
    });
  }

  // Midpoint rule: X(tau) = X0 + tau u(X0 + tau/2 u(X0)), the midpoint
  // velocity transported back to the start along the half path.
  SurfaceTracer::Walk SemiLagrangianAdvection::trace_vertex(unsigned int v, double tau,
                                                            const std::vector<Tangent> &U,
                                                            Location &end) const
  {
    Location                 mid;
    SurfaceTracer::Transport Q;
    const auto half = surface.walk_from_vertex(v, (0.5 * tau) * U[v], mid, Q);
    double     x, y;
    evaluate(surface, U, mid, x, y);
    transport_back(Q, x, y);
    const Tangent full = tau * surface.from_frame(half.start_triangle, x, y);
    auto          w    = surface.walk_from_vertex(v, full, end, Q);
    w.capped           = w.capped || half.capped;
    return w;
  }

  SurfaceTracer::Walk SemiLagrangianAdvection::trace_cell(unsigned int t, double tau,
                                                          const std::vector<Tangent> &U,
                                                          Location &end,
                                                          SurfaceTracer::Transport &transport) const
  {
    const Location start{t, {{1. / 3, 1. / 3, 1. / 3}}};
    double         x, y;
    evaluate(surface, U, start, x, y);
    Location                 mid = start;
    SurfaceTracer::Transport Q   = SurfaceTracer::identity;
    const auto               half = surface.walk(mid, 0.5 * tau * x, 0.5 * tau * y, Q);
    evaluate(surface, U, mid, x, y);
    transport_back(Q, x, y);
    end       = start;
    transport = SurfaceTracer::identity;
    auto w    = surface.walk(end, tau * x, tau * y, transport);
    w.capped  = w.capped || half.capped;
    return w;
  }

  void SemiLagrangianAdvection::trace_vertex(unsigned int v, double tau, const std::vector<Tangent> &U,
                                             std::vector<JunctionBranching::Path> &paths,
                                             JunctionBranching::Summary &summary) const
  {
    // A border vertex starts in the films whose flow enters (leaves) the
    // border there, each with its share; each film's copy of the vertex has
    // its own velocity.
    std::vector<std::pair<unsigned int, double>> copies;
    junction->vertex_branches(v, tau < 0, copies);
    for (const auto &[s, weight] : copies)
      {
        Location                 mid;
        SurfaceTracer::Transport Q;
        const auto half = surface.walk_from_vertex(s, (0.5 * tau) * U[s], mid, Q);
        double     x, y;
        evaluate(surface, U, mid, x, y);
        transport_back(Q, x, y);
        const Tangent full = tau * surface.from_frame(half.start_triangle, x, y);
        Location      start;
        surface.start_at_vertex(s, full, start, x, y);
        junction->walk(start, x, y, SurfaceTracer::identity, weight, tau < 0, paths, summary);
        summary.capped = summary.capped || half.capped;
      }
  }

  void SemiLagrangianAdvection::trace_cell(unsigned int t, double tau, const std::vector<Tangent> &U,
                                           std::vector<JunctionBranching::Path> &paths,
                                           JunctionBranching::Summary &summary) const
  {
    const Location start{t, {{1. / 3, 1. / 3, 1. / 3}}};
    double         x, y;
    evaluate(surface, U, start, x, y);
    Location                 mid = start;
    SurfaceTracer::Transport Q   = SurfaceTracer::identity;
    const auto               half = surface.walk(mid, 0.5 * tau * x, 0.5 * tau * y, Q);
    evaluate(surface, U, mid, x, y);
    transport_back(Q, x, y);
    junction->walk(start, tau * x, tau * y, SurfaceTracer::identity, 1., tau < 0, paths, summary);
    summary.capped = summary.capped || half.capped;
  }

  void SemiLagrangianAdvection::trace_all(double tau, const std::vector<Tangent> &U, Traces &vertex,
                                          Traces &cell)
  {
    const unsigned int nv = n_vertex_dofs, nt = surface.n_triangles();
    resize(vertex.end, nv);
    resize(cell.end, nt);
    resize(cell.transport, nt);
    // Vertices and centroids in one loop: one pass, balanced over the cores.
    Tally                       tally;
    std::mutex                  mutex;
    std::vector<BranchedTraces> vertex_chunks, cell_chunks;
    parallel_for(nv + nt, [&](unsigned int begin, unsigned int end) {
      unsigned long  c = 0;
      unsigned int   m = 0, capped = 0, wire = 0, branched = 0;
      BranchedTraces vertex_branched, cell_branched;
      std::vector<JunctionBranching::Path> paths;
      for (unsigned int i = begin; i < end; ++i)
        {
          if (!junction)
            {
              const auto w = i < nv ? trace_vertex(i, tau, U, vertex.end[i])
                                    : trace_cell(i - nv, tau, U, cell.end[i - nv], cell.transport[i - nv]);
              c += w.crossings;
              m = std::max(m, w.crossings);
              capped += w.capped;
              wire += w.wire;
              continue;
            }
          paths.clear();
          JunctionBranching::Summary summary;
          if (i < nv)
            trace_vertex(i, tau, U, paths, summary);
          else
            trace_cell(i - nv, tau, U, paths, summary);
          c += summary.crossings;
          m = std::max(m, summary.crossings);
          capped += summary.capped;
          wire += summary.wire;
          branched += paths.size() > 1;
          if (i < nv)
            vertex.end[i] = paths[0].end;
          else
            {
              cell.end[i - nv]       = paths[0].end;
              cell.transport[i - nv] = paths[0].transport;
            }
          if (paths.size() > 1)
            (i < nv ? vertex_branched : cell_branched).emplace_back(i < nv ? i : i - nv, paths);
        }
      tally.merge(c, m, capped, wire, branched);
      if (!vertex_branched.empty() || !cell_branched.empty())
        {
          std::lock_guard<std::mutex> lock(mutex);
          vertex_chunks.push_back(std::move(vertex_branched));
          cell_chunks.push_back(std::move(cell_branched));
        }
    });
    if (junction)
      {
        store_paths(vertex_chunks, nv, vertex);
        store_paths(cell_chunks, nt, cell);
      }
    const double total = stats.mean_crossings * stats.traces + tally.crossings;
    stats.traces += nv + nt;
    stats.mean_crossings  = total / stats.traces;
    stats.max_crossings   = std::max(stats.max_crossings, tally.max_crossings.load());
    stats.capped         += tally.capped;
    stats.stopped_at_wire += tally.wire;
    stats.branched       += tally.branched;
  }

  void SemiLagrangianAdvection::prepare(const std::vector<Tangent> &velocity, double dt,
                                        AdvectionScheme scheme_, bool limiter)
  {
    AssertThrow(velocity.size() == surface.n_triangles(),
                dealii::ExcDimensionMismatch(velocity.size(), surface.n_triangles()));
    if (!(std::isfinite(dt) && dt >= 0))
      throw NumericalBreakdown("advection: time step " + std::to_string(dt) + " is not usable");
    scheme = scheme_;
    limit  = limiter;
    stats  = Statistics();
    if (junction)
      junction->set_velocity(velocity);
    vertex_vectors(velocity, vertex_velocity);
    trace_all(-dt, vertex_velocity, vertex_back, cell_back);
    if (scheme == AdvectionScheme::bfecc)
      trace_all(dt, vertex_velocity, vertex_forward, cell_forward);
    prepared = true;
  }

  void SemiLagrangianAdvection::interpolate(const Traces &traces, const Vector &in, Vector &out,
                                            const Vector *range_of, Vector *lo, Vector *hi) const
  {
    const auto at = [&](const Location &L, unsigned int i) {
      const auto &v = surface.vertices_of(L.triangle);
      if (range_of)
        for (unsigned int k = 0; k < 3; ++k)
          {
            (*lo)[i] = std::min((*lo)[i], (*range_of)[model(v[k])]);
            (*hi)[i] = std::max((*hi)[i], (*range_of)[model(v[k])]);
          }
      return L.barycentric[0] * in[model(v[0])] + L.barycentric[1] * in[model(v[1])] +
             L.barycentric[2] * in[model(v[2])];
    };
    parallel_for(traces.end.size(), [&](unsigned int begin, unsigned int end) {
      for (unsigned int i = begin; i < end; ++i)
        {
          if (range_of)
            {
              (*lo)[i] = std::numeric_limits<double>::infinity();
              (*hi)[i] = -std::numeric_limits<double>::infinity();
            }
          if (!traces.branched(i))
            {
              out[i] = at(traces.end[i], i);
              continue;
            }
          double sum = 0;
          for (unsigned int p = traces.path_begin[i]; p < traces.path_begin[i + 1]; ++p)
            sum += traces.paths[p].weight * at(traces.paths[p].end, i);
          out[i] = sum;
        }
    });
  }

  void SemiLagrangianAdvection::interpolate(const Traces &traces, const std::vector<Tangent> &vertex_in,
                                            std::vector<Tangent> &out) const
  {
    parallel_for(traces.end.size(), [&](unsigned int begin, unsigned int end) {
      for (unsigned int t = begin; t < end; ++t)
        {
          double x, y;
          if (!traces.branched(t))
            {
              evaluate(surface, vertex_in, traces.end[t], x, y);
              transport_back(traces.transport[t], x, y);
            }
          else
            {
              // Each path's vector comes back along its own path, rotated
              // out of the film it ended in.
              x = y = 0;
              for (unsigned int p = traces.path_begin[t]; p < traces.path_begin[t + 1]; ++p)
                {
                  const auto &path = traces.paths[p];
                  double      px, py;
                  evaluate(surface, vertex_in, path.end, px, py);
                  transport_back(path.transport, px, py);
                  x += path.weight * px;
                  y += path.weight * py;
                }
            }
          out[t] = surface.from_frame(t, x, y);
        }
    });
  }

  void SemiLagrangianAdvection::advect(const Vector &in, Vector &out) const
  {
    AssertThrow(prepared, dealii::ExcMessage("SemiLagrangianAdvection: advect() before prepare()"));
    const unsigned int n = n_vertex_dofs;
    AssertThrow(in.size() == n, dealii::ExcDimensionMismatch(in.size(), n));

    if (scheme == AdvectionScheme::semi_lagrangian)
      {
        if (&in == &out)
          {
            Vector result(n);
            interpolate(vertex_back, in, result);
            out.swap(result);
          }
        else
          {
            resize(out, n);
            interpolate(vertex_back, in, out);
          }
        return;
      }

    // BFECC: phi1 = A(phi), phi2 = A^R(phi1), A(phi + (phi - phi2) / 2),
    // clamped to the range of phi where the departure point draws on it.
    Vector phi1(n), phi2(n);
    interpolate(vertex_back, in, phi1);
    interpolate(vertex_forward, phi1, phi2);
    parallel_for(n, [&](unsigned int begin, unsigned int end) {
      for (unsigned int i = begin; i < end; ++i)
        phi2[i] = in[i] + 0.5 * (in[i] - phi2[i]);
    });
    if (!limit)
      {
        interpolate(vertex_back, phi2, phi1);
        out.swap(phi1);
        return;
      }
    // Clamped to the range of phi itself on the departure triangle(s).
    Vector lo(n), hi(n);
    interpolate(vertex_back, phi2, phi1, &in, &lo, &hi);
    parallel_for(n, [&](unsigned int begin, unsigned int end) {
      for (unsigned int i = begin; i < end; ++i)
        phi1[i] = std::min(hi[i], std::max(lo[i], phi1[i]));
    });
    out.swap(phi1);
  }

  void SemiLagrangianAdvection::advect(const std::vector<Tangent> &in, std::vector<Tangent> &out) const
  {
    AssertThrow(prepared, dealii::ExcMessage("SemiLagrangianAdvection: advect() before prepare()"));
    const unsigned int nt = surface.n_triangles();
    AssertThrow(in.size() == nt, dealii::ExcDimensionMismatch(in.size(), nt));

    std::vector<Tangent> U;
    vertex_vectors(in, U);
    if (scheme == AdvectionScheme::semi_lagrangian)
      {
        if (&in == &out)
          {
            std::vector<Tangent> result(nt);
            interpolate(cell_back, U, result);
            out.swap(result);
          }
        else
          {
            resize(out, nt);
            interpolate(cell_back, U, out);
          }
        return;
      }

    // BFECC on the P0 vectors (each in its own triangle's plane); the
    // limiter caps the magnitude at the largest input vector the SL
    // interpolation at the departure point draws on: the P0 values around
    // the departure triangle's vertices. (The reconstructed vertex vectors
    // themselves are shorter where the field turns; capping at them would
    // shrink the field by O(h^2) every step.)
    std::vector<double> largest;
    if (limit)
      {
        largest.resize(surface.n_vertices());
        const auto &tri = surface.incident_triangles();
        parallel_for(surface.n_vertices(), [&](unsigned int begin, unsigned int end) {
          for (unsigned int v = begin; v < end; ++v)
            {
              double m = 0;
              for (unsigned int i = surface.incident_begin(v); i < surface.incident_end(v); ++i)
                m = std::max(m, in[tri[i]].norm_square());
              largest[v] = m;
            }
        });
      }
    std::vector<Tangent> phi1(nt), phi2(nt), W;
    interpolate(cell_back, U, phi1);
    vertex_vectors(phi1, W);
    interpolate(cell_forward, W, phi2);
    parallel_for(nt, [&](unsigned int begin, unsigned int end) {
      for (unsigned int t = begin; t < end; ++t)
        phi2[t] = in[t] + 0.5 * (in[t] - phi2[t]);
    });
    vertex_vectors(phi2, W);
    interpolate(cell_back, W, phi1);
    if (limit)
      parallel_for(nt, [&](unsigned int begin, unsigned int end) {
        for (unsigned int t = begin; t < end; ++t)
          {
            const auto cap_at = [&](const Location &L) {
              const auto &v = surface.vertices_of(L.triangle);
              return std::max({largest[v[0]], largest[v[1]], largest[v[2]]});
            };
            double cap = cap_at(cell_back.end[t]);
            if (cell_back.branched(t))
              for (unsigned int p = cell_back.path_begin[t]; p < cell_back.path_begin[t + 1]; ++p)
                cap = std::max(cap, cap_at(cell_back.paths[p].end));
            const double m2 = phi1[t].norm_square();
            if (m2 > cap)
              phi1[t] *= std::sqrt(cap / m2);
          }
      });
    out.swap(phi1);
  }
} // namespace lamella
