#pragma once

#include <deal.II/base/point.h>
#include <deal.II/base/tensor.h>

#include <lamella/fem/surface_fem.h>
#include <lamella/mesh/surface_mesh.h>

#include <array>
#include <vector>

namespace lamella
{
  /// Walking straight paths over a static triangle surface (closed or with
  /// wires), after Shi and Yu (2004): a path that leaves a triangle through
  /// an edge continues in the neighbour, its remaining displacement rotated
  /// about the shared edge into the neighbour's plane (the neighbour is
  /// unfolded into the current plane), so on the surface the path is a
  /// discrete geodesic. The same edge rotations, composed, parallel-transport
  /// tangent vectors along the path.
  ///
  /// Every triangle has an orthonormal frame (a, b) in its plane, with
  /// a along its first edge and a x b its normal (counter-clockwise order);
  /// displacements and transports are written in these frames.
  class SurfaceTracer
  {
  public:
    /// A point on the surface: a triangle and barycentric coordinates of its
    /// three vertices (in mesh order), each >= 0, summing to 1.
    struct Location
    {
      unsigned int          triangle;
      std::array<double, 3> barycentric;
    };

    /// An orthogonal 2x2 map, row-major, between the frames of two
    /// triangles' planes (inverse = transpose).
    using Transport = std::array<double, 4>;
    static constexpr Transport identity{{1, 0, 0, 1}};

    /// How a walk ended.
    struct Walk
    {
      /// The triangle whose frame the displacement was written in (for
      /// walk_from_vertex(): the chosen corner's triangle).
      unsigned int start_triangle;
      /// Edges crossed (zero-length crossings around a vertex included).
      unsigned int crossings;
      /// Stopped on a wire (a boundary edge, or an edge listed as a wire).
      bool wire;
      /// Stopped because max_crossings edges had been crossed.
      bool capped;
    };

    /// Builds triangle adjacency, frames, barycentric gradients and the edge
    /// rotations once (the mesh must outlive the tracer; neighbours need not
    /// be consistently oriented). Boundary edges, edges in mesh.wire_edges
    /// and non-manifold edges stop paths. A walk that has crossed
    /// @p max_crossings edges stops where it is.
    explicit SurfaceTracer(const SurfaceMesh &mesh, unsigned int max_crossings = 4096);

    /// Walks from @p location by the displacement (dx, dy), written in the
    /// frame of location.triangle. On return @p location is the end point
    /// and @p transport has been multiplied from the left by the edge
    /// rotations crossed, i.e. it maps vectors in the frame at the start
    /// (or where @p transport started) to the frame at the end. Never fails:
    /// at a wire or at the crossing cap the path stops on that edge.
    Walk walk(Location &location, double dx, double dy, Transport &transport) const
    {
      Walk result;
      walk(location, dx, dy, transport, result);
      return result;
    }

    /// Walks from vertex @p v by the 3D displacement @p d: @p d is projected
    /// onto the incident triangle whose corner at v contains it (the
    /// best one if none does exactly, e.g. pointing out of a wire), and the
    /// path starts there; @p transport starts as the identity in that
    /// triangle's frame (Walk::start_triangle).
    Walk walk_from_vertex(unsigned int v, const Tangent &d, Location &location,
                          Transport &transport) const
    {
      Walk result;
      walk_from_vertex(v, d, location, transport, result);
      return result;
    }

    /// The point in space.
    dealii::Point<3> position(const Location &location) const;

    /// Frame coordinates (x, y) of the in-plane part of @p v in triangle t,
    /// and back.
    void to_frame(unsigned int t, const Tangent &v, double &x, double &y) const
    {
      const Triangle &T = triangles[t];
      x = T.a[0] * v[0] + T.a[1] * v[1] + T.a[2] * v[2];
      y = T.b[0] * v[0] + T.b[1] * v[1] + T.b[2] * v[2];
    }
    Tangent from_frame(unsigned int t, double x, double y) const
    {
      const Triangle &T = triangles[t];
      Tangent         v;
      for (unsigned int d = 0; d < 3; ++d)
        v[d] = x * T.a[d] + y * T.b[d];
      return v;
    }

    const std::array<unsigned int, 3> &vertices_of(unsigned int t) const
    {
      return triangles[t].v;
    }
    /// The triangle across the edge opposite local vertex k of t, or -1
    /// where paths stop (wire, boundary, non-manifold edge).
    int neighbour(unsigned int t, unsigned int k) const { return cells[t].neighbour[k]; }

    /// Triangles around vertex v: [begin, end) into incident_triangles(),
    /// with the reconstruction weights in incident_weights(): area weights,
    /// corrected to be exact for linear fields as far as they stay >= 0
    /// (they sum to 1).
    unsigned int incident_begin(unsigned int v) const { return incident_offset[v]; }
    unsigned int incident_end(unsigned int v) const { return incident_offset[v + 1]; }
    const std::vector<unsigned int> &incident_triangles() const { return incident; }
    const std::vector<double>       &incident_weights() const { return incident_weight; }

    unsigned int n_vertices() const { return incident_offset.size() - 1; }
    unsigned int n_triangles() const { return triangles.size(); }
    unsigned int max_crossings() const { return cap; }

  private:
    // The work of walk() and walk_from_vertex(); the result is written field
    // by field (returning the small struct by value costs a store-forwarding
    // stall per call).
    void walk(Location &location, double dx, double dy, Transport &transport, Walk &result) const;
    void walk_from_vertex(unsigned int v, const Tangent &d, Location &location, Transport &transport,
                          Walk &result) const;

    /// What a walk reads, one triangle in three cache lines.
    struct alignas(64) Cell
    {
      /// Gradients of the barycentric coordinates in the frame, and the
      /// inverses of their lengths (the heights).
      double g[3][2];
      double g_inverse_norm[3];
      /// Across the edge opposite local vertex k: the triangle (-1 where
      /// paths stop), the local indices there of this triangle's vertices
      /// k+1 and k+2 and of its own opposite vertex, and the unfolding
      /// (this frame -> neighbour's frame).
      int           neighbour[3];
      unsigned char first[3], second[3], opposite[3];
      Transport     rotation[3];
    };

    struct Triangle
    {
      std::array<unsigned int, 3> v;
      /// Frame axes in space.
      double a[3], b[3];
    };

    const SurfaceMesh         *mesh;
    unsigned int               cap;
    std::vector<Cell>          cells;
    std::vector<Triangle>      triangles;
    std::vector<unsigned int>  incident_offset;
    std::vector<unsigned int>  incident;
    std::vector<unsigned char> incident_corner;
    std::vector<double>        incident_weight;
  };

  enum class AdvectionScheme
  {
    semi_lagrangian,
    bfecc
  };

  /// Semi-Lagrangian advection on a static surface (paper section 4.2):
  /// fields are sampled at departure points traced backwards along a
  /// continuous velocity reconstructed from the P0 one, P1 scalars by
  /// barycentric interpolation, P0 tangent vectors by interpolating vertex
  /// vectors and transporting them back along the path. Optionally BFECC
  /// (Kim et al. 2005) with a limiter. See doc/advection.md.
  class SemiLagrangianAdvection
  {
  public:
    using Location = SurfaceTracer::Location;

    /// Of the last prepare(), over all its traces (backward and forward).
    struct Statistics
    {
      unsigned int  traces         = 0;
      /// Most edges crossed by one final (full-step) trace, and the mean.
      unsigned int  max_crossings  = 0;
      double        mean_crossings = 0;
      /// Traces that stopped at the crossing cap or on a wire.
      unsigned int  capped         = 0;
      unsigned int  stopped_at_wire = 0;
    };

    /// Builds the tracer on fem.mesh() (adjacency, frames) once; the mesh
    /// must outlive this object and keep its vertices (static surfaces).
    explicit SemiLagrangianAdvection(const SurfaceFEM &fem, unsigned int max_crossings = 4096);

    /// Traces the departure points of the P1 dofs (vertices) and of the P0
    /// dofs (centroids) over dt for the P0 @p velocity (one tangent vector
    /// per triangle, m/s), with the midpoint rule on the continuous
    /// reconstruction; with BFECC also the forward traces. Call once per
    /// step, then advect any number of fields. Both cores.
    void prepare(const std::vector<Tangent> &velocity, double dt, AdvectionScheme scheme,
                 bool limiter = true);

    /// P1 scalar at the vertices. @p out may be @p in.
    void advect(const Vector &in, Vector &out) const;
    /// P0 tangent vectors per triangle; the result lies in each destination
    /// triangle's plane. @p out may be @p in.
    void advect(const std::vector<Tangent> &in, std::vector<Tangent> &out) const;

    /// The P0 -> vertex reconstruction used for velocities and P0 vectors:
    /// convex weighted averages (3D) of the triangles around each vertex,
    /// area weights corrected to be exact for linear fields where that
    /// keeps them >= 0 (SurfaceTracer::incident_weights()).
    void vertex_vectors(const std::vector<Tangent> &cell_vectors,
                        std::vector<Tangent> &at_vertices) const;

    /// Departure (backward) and, with BFECC, arrival (forward) points of the
    /// last prepare(), and for the P0 traces the transports as
    /// SurfaceTracer::walk() gives them: destination triangle's frame ->
    /// frame at the departure (arrival) point; vectors come back with the
    /// transpose.
    const std::vector<Location> &vertex_departures() const { return vertex_back; }
    const std::vector<Location> &cell_departures() const { return cell_back; }
    const std::vector<Location> &vertex_arrivals() const { return vertex_forward; }
    const std::vector<Location> &cell_arrivals() const { return cell_forward; }
    const std::vector<SurfaceTracer::Transport> &cell_departure_transports() const
    {
      return cell_back_transport;
    }
    const std::vector<SurfaceTracer::Transport> &cell_arrival_transports() const
    {
      return cell_forward_transport;
    }
    const Statistics            &statistics() const { return stats; }
    const SurfaceTracer         &tracer() const { return surface; }

  private:
    /// The midpoint rule from vertex v or from the centroid of triangle t
    /// over tau (negative: backwards), on the vertex velocities U.
    SurfaceTracer::Walk trace_vertex(unsigned int v, double tau, const std::vector<Tangent> &U,
                                     Location &end) const;
    SurfaceTracer::Walk trace_cell(unsigned int t, double tau, const std::vector<Tangent> &U,
                                   Location &end, SurfaceTracer::Transport &transport) const;
    void trace_all(double tau, const std::vector<Tangent> &U, std::vector<Location> &vertex_end,
                   std::vector<Location> &cell_end,
                   std::vector<SurfaceTracer::Transport> &cell_transport);

    /// One semi-Lagrangian pass with the given traces.
    void interpolate(const std::vector<Location> &traces, const Vector &in, Vector &out) const;
    void interpolate(const std::vector<Location> &traces,
                     const std::vector<SurfaceTracer::Transport> &transports,
                     const std::vector<Tangent> &vertex_in, std::vector<Tangent> &out) const;

    SurfaceTracer          surface;
    AdvectionScheme        scheme  = AdvectionScheme::semi_lagrangian;
    bool                   limit   = true;
    bool                   prepared = false;
    std::vector<Tangent>   vertex_velocity;
    std::vector<Location>  vertex_back, vertex_forward, cell_back, cell_forward;
    std::vector<SurfaceTracer::Transport> cell_back_transport, cell_forward_transport;
    Statistics             stats;
  };
} // namespace lamella
