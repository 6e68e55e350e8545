// Semi-Lagrangian advection of P1 scalars and P0 tangent vectors on a
// static surface: midpoint-rule departure points, interpolation, BFECC with
// a limiter. Every point is independent: both cores via TBB.

#include <deal.II/base/parallel.h>

#include <lamella/advection/semi_lagrangian.h>
#include <lamella/base/errors.h>

#include <algorithm>
#include <atomic>
#include <cmath>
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
      std::atomic<unsigned int>  max_crossings{0}, capped{0}, wire{0};

      void merge(unsigned long c, unsigned int m, unsigned int cap, unsigned int w)
      {
        crossings += c;
        capped += cap;
        wire += w;
        unsigned int old = max_crossings.load();
        while (m > old && !max_crossings.compare_exchange_weak(old, m))
          ;
      }
    };
  } // namespace

  SemiLagrangianAdvection::SemiLagrangianAdvection(const SurfaceFEM &fem, unsigned int max_crossings)
    : surface(fem.mesh(), max_crossings)
  {}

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

  void SemiLagrangianAdvection::trace_all(double tau, const std::vector<Tangent> &U,
                                          std::vector<Location> &vertex_end,
                                          std::vector<Location> &cell_end,
                                          std::vector<SurfaceTracer::Transport> &cell_transport)
  {
    const unsigned int nv = surface.n_vertices(), nt = surface.n_triangles();
    resize(vertex_end, nv);
    resize(cell_end, nt);
    resize(cell_transport, nt);
    // Vertices and centroids in one loop: one pass, balanced over the cores.
    Tally tally;
    parallel_for(nv + nt, [&](unsigned int begin, unsigned int end) {
      unsigned long c = 0;
      unsigned int  m = 0, capped = 0, wire = 0;
      for (unsigned int i = begin; i < end; ++i)
        {
          const auto w = i < nv ? trace_vertex(i, tau, U, vertex_end[i]) :
                                  trace_cell(i - nv, tau, U, cell_end[i - nv], cell_transport[i - nv]);
          c += w.crossings;
          m = std::max(m, w.crossings);
          capped += w.capped;
          wire += w.wire;
        }
      tally.merge(c, m, capped, wire);
    });
    const double total = stats.mean_crossings * stats.traces + tally.crossings;
    stats.traces += nv + nt;
    stats.mean_crossings  = total / stats.traces;
    stats.max_crossings   = std::max(stats.max_crossings, tally.max_crossings.load());
    stats.capped         += tally.capped;
    stats.stopped_at_wire += tally.wire;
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
    vertex_vectors(velocity, vertex_velocity);
    trace_all(-dt, vertex_velocity, vertex_back, cell_back, cell_back_transport);
    if (scheme == AdvectionScheme::bfecc)
      trace_all(dt, vertex_velocity, vertex_forward, cell_forward, cell_forward_transport);
    prepared = true;
  }

  void SemiLagrangianAdvection::interpolate(const std::vector<Location> &traces, const Vector &in,
                                            Vector &out) const
  {
    parallel_for(traces.size(), [&](unsigned int begin, unsigned int end) {
      for (unsigned int i = begin; i < end; ++i)
        {
          const Location &L = traces[i];
          const auto     &v = surface.vertices_of(L.triangle);
          out[i] = L.barycentric[0] * in[v[0]] + L.barycentric[1] * in[v[1]] +
                   L.barycentric[2] * in[v[2]];
        }
    });
  }

  void SemiLagrangianAdvection::interpolate(const std::vector<Location> &traces,
                                            const std::vector<SurfaceTracer::Transport> &transports,
                                            const std::vector<Tangent> &vertex_in,
                                            std::vector<Tangent> &out) const
  {
    parallel_for(traces.size(), [&](unsigned int begin, unsigned int end) {
      for (unsigned int t = begin; t < end; ++t)
        {
          double x, y;
          evaluate(surface, vertex_in, traces[t], x, y);
          transport_back(transports[t], x, y);
          out[t] = surface.from_frame(t, x, y);
        }
    });
  }

  void SemiLagrangianAdvection::advect(const Vector &in, Vector &out) const
  {
    AssertThrow(prepared, dealii::ExcMessage("SemiLagrangianAdvection: advect() before prepare()"));
    const unsigned int n = surface.n_vertices();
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
    // clamped to the range of phi on the departure triangle.
    Vector phi1(n), phi2(n);
    interpolate(vertex_back, in, phi1);
    interpolate(vertex_forward, phi1, phi2);
    parallel_for(n, [&](unsigned int begin, unsigned int end) {
      for (unsigned int i = begin; i < end; ++i)
        phi2[i] = in[i] + 0.5 * (in[i] - phi2[i]);
    });
    parallel_for(n, [&](unsigned int begin, unsigned int end) {
      for (unsigned int i = begin; i < end; ++i)
        {
          const Location &L = vertex_back[i];
          const auto     &v = surface.vertices_of(L.triangle);
          double value = L.barycentric[0] * phi2[v[0]] + L.barycentric[1] * phi2[v[1]] +
                         L.barycentric[2] * phi2[v[2]];
          if (limit)
            {
              const double lo = std::min({in[v[0]], in[v[1]], in[v[2]]});
              const double hi = std::max({in[v[0]], in[v[1]], in[v[2]]});
              value = std::min(hi, std::max(lo, value));
            }
          phi1[i] = value;
        }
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
            interpolate(cell_back, cell_back_transport, U, result);
            out.swap(result);
          }
        else
          {
            resize(out, nt);
            interpolate(cell_back, cell_back_transport, U, out);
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
    interpolate(cell_back, cell_back_transport, U, phi1);
    vertex_vectors(phi1, W);
    interpolate(cell_forward, cell_forward_transport, W, phi2);
    parallel_for(nt, [&](unsigned int begin, unsigned int end) {
      for (unsigned int t = begin; t < end; ++t)
        phi2[t] = in[t] + 0.5 * (in[t] - phi2[t]);
    });
    vertex_vectors(phi2, W);
    interpolate(cell_back, cell_back_transport, W, phi1);
    if (limit)
      parallel_for(nt, [&](unsigned int begin, unsigned int end) {
        for (unsigned int t = begin; t < end; ++t)
          {
            const auto  &v   = surface.vertices_of(cell_back[t].triangle);
            const double cap = std::max({largest[v[0]], largest[v[1]], largest[v[2]]});
            const double m2  = phi1[t].norm_square();
            if (m2 > cap)
              phi1[t] *= std::sqrt(cap / m2);
          }
      });
    out.swap(phi1);
  }
} // namespace lamella
