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

    /// Q = M * Q: a transport followed by another.
    static void multiply_from_left(const Transport &M, Transport &Q)
    {
      const double q0 = Q[0], q1 = Q[1], q2 = Q[2], q3 = Q[3];
      Q[0]            = M[0] * q0 + M[1] * q2;
      Q[1]            = M[0] * q1 + M[1] * q3;
      Q[2]            = M[2] * q0 + M[3] * q2;
      Q[3]            = M[2] * q1 + M[3] * q3;
    }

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
      /// Stopped on a Plateau border of a foam's sheets: the path may go on
      /// into the other films there (JunctionBranching). Then @p edge is the
      /// local vertex of the end triangle opposite that edge and @p rest the
      /// displacement still to walk, in the end triangle's frame.
      bool          junction;
      unsigned char edge;
      double        rest[2];
    };

    /// Builds triangle adjacency, frames, barycentric gradients and the edge
    /// rotations once (the mesh must outlive the tracer; neighbours need not
    /// be consistently oriented). Boundary edges, edges in mesh.wire_edges
    /// and non-manifold edges stop paths; wire edges with plateau_border_id
    /// (a foam's sheets) stop them as junctions. A walk that has crossed
    /// @p max_crossings edges stops where it is.
    explicit SurfaceTracer(const SurfaceMesh &mesh, unsigned int max_crossings = 4096);

    /// Recomputes frames, barycentric gradients, edge rotations and the
    /// reconstruction weights after the vertices moved (same connectivity),
    /// on all cores.
    void update_geometry();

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

    /// Walks on from a point on edge @p entered (the edge opposite that local
    /// vertex) of location.triangle, into the triangle: as walk(), but the
    /// path never leaves back through that edge at its start.
    Walk walk_from_edge(Location &location, unsigned int entered, double dx, double dy,
                        Transport &transport) const
    {
      Walk result;
      walk(location, dx, dy, transport, result, int(entered));
      return result;
    }

    /// The start of walk_from_vertex(): the incident triangle at @p v whose
    /// corner contains @p d, the location at the vertex, and d in its frame.
    void start_at_vertex(unsigned int v, const Tangent &d, Location &location, double &x, double &y) const;

    /// Unfolding across an edge shared by two triangles (in a foam, any two
    /// films on a Plateau border): the orthogonal map from the frame of @p t
    /// to that of @p u keeping the edge's direction and taking t's outward
    /// edge normal (edge opposite local vertex @p k) to u's inward one (edge
    /// opposite @p l).
    Transport unfolding(unsigned int t, unsigned int k, unsigned int u, unsigned int l) const;

    /// Frame coordinates of the unit in-plane normal of edge k of t,
    /// pointing out of t.
    void outward_normal(unsigned int t, unsigned int k, double &x, double &y) const
    {
      const Cell &C = cells[t];
      x             = -C.g[k][0] * C.g_inverse_norm[k];
      y             = -C.g[k][1] * C.g_inverse_norm[k];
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
    /// Frame and barycentric gradients of triangle t from the positions.
    void set_frame(unsigned int t);

    // The work of walk() and walk_from_vertex(); the result is written field
    // by field (returning the small struct by value costs a store-forwarding
    // stall per call).
    void walk(Location &location, double dx, double dy, Transport &transport, Walk &result,
              int entered = -1) const;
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
      /// paths stop, -2 at a Plateau border), the local indices there of this triangle's vertices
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
    std::vector<double>        area;
  };
} // namespace lamella
