#pragma once

#include <lamella/mesh/wire_curves.h>
#include <lamella/physics/film_state.h>

#include <array>
#include <cstdint>
#include <vector>

namespace lamella
{
  /// The labelled mesh of a FilmState opened for local edits (edge split,
  /// collapse, flip, the T1 pop), with the fields that live on it: each
  /// vertex keeps its P1 values (h, dh/dt, P) and normal velocity, each
  /// triangle its regions and P0 velocity. Removed parts are only marked;
  /// write() compacts. Every edit keeps Plateau's structure: a film edge
  /// stays in its film, a border edge keeps all the films on it, wires and
  /// junction points stay where they are.
  ///
  /// The values an edit gives a vertex are samples of the old P1 field at
  /// its new place (the middle of a split edge, the kept end of a collapse),
  /// so no edit makes a new extremum; the liquid each component lost or
  /// gained by the change of areas is put back by the caller.
  class LocalMesh
  {
  public:
    /// What a vertex may do: a film vertex moves anywhere on its film, a
    /// border vertex along its Plateau border, a junction point (where
    /// borders meet or end) and a wire vertex stay.
    enum Kind : unsigned char
    {
      film,
      border,
      junction,
      wire
    };

    explicit LocalMesh(const FilmState &state);

    unsigned int n_vertices() const { return x.size(); }
    unsigned int n_triangles() const { return triangles.size(); }
    bool         alive(unsigned int t) const { return triangle_alive[t]; }
    bool         vertex_alive(unsigned int v) const { return !star[v].empty(); }

    /// The live triangles on edge (a, b).
    std::vector<unsigned int> edge_triangles(unsigned int a, unsigned int b) const;
    /// The lowest-numbered live triangle on edge (a, b).
    unsigned int              lowest_triangle_on(unsigned int a, unsigned int b) const;
    /// The triangles at @p v joined to @p seed through edges at v that are
    /// not borders or wires (the seed's piece of its film about v).
    std::vector<unsigned int> fan_at(unsigned int v, unsigned int seed) const;
    /// The live triangles at @p v.
    const std::vector<unsigned int> &triangles_at(unsigned int v) const { return star[v]; }
    /// The vertices joined to @p a by an edge.
    std::vector<unsigned int> neighbours(unsigned int a) const;
    double                    length(unsigned int a, unsigned int b) const { return x[a].distance(x[b]); }
    double                    quality(unsigned int t) const;
    Tangent                   normal(unsigned int t) const; ///< unit, from the vertex order
    /// The vertex of triangle t that is not a or b.
    unsigned int third(unsigned int t, unsigned int a, unsigned int b) const;
    /// Angle in [0, 2 pi) of triangle t about the unit axis @p e of edge
    /// (a, b), from @p reference (perpendicular to e); @p normal_ccw: its
    /// normal turns counter-clockwise (its front region is on that side).
    double angle_about(unsigned int t, unsigned int a, unsigned int b, const Tangent &e, const Tangent &reference,
                       bool &normal_ccw) const;
    /// The triangles around edge (a, b), in their order about it, agree on
    /// the regions between them (what validate_and_orient checks): an edit
    /// that moved a film past another at a border breaks it.
    bool regions_agree(unsigned int a, unsigned int b) const;

    /// Where split() puts a wire's new vertex: on gmsh's curve of the wire
    /// (@p wire_curves, a .geo's wires; not owned), else on the input
    /// polyline (@p on_polyline: an OBJ's wires) or on the circle through
    /// the edge and the wire's next vertex (wire_middle, the default).
    void set_wire_curves(WireCurves *wire_curves, bool on_polyline)
    {
      curves            = wire_curves;
      wires_on_polyline = on_polyline;
    }

    /// Splits edge (a, b) at its middle, every triangle on it in two (so a
    /// Plateau border splits with all its films). A wire edge's new vertex
    /// goes on the wire's curve (set_wire_curves). Returns the new vertex or
    /// invalid_unsigned_int.
    unsigned int split(unsigned int a, unsigned int b);
    /// Removes vertex @p a into @p b if the result is a valid labelled mesh
    /// (see can_collapse) of quality at least @p min_quality where it was
    /// worse before; @p max_length bounds the edges it makes.
    bool collapse(unsigned int a, unsigned int b, double min_quality, double max_length);
    /// T1, the direction that removes a film or a border: joins two
    /// vertices of a film's Plateau borders across the film where it is
    /// thinner than a threshold (where it zips along, two borders become
    /// one edge of four films, which pop_four_film_edges() then resolves),
    /// or the two junction points of a Plateau border that vanishes.
    bool zip(unsigned int a, unsigned int b, double min_quality, double max_length);
    /// Whether zip(a, b, ...) passes its checks before it moves anything
    /// (it can still be undone where the films would not agree).
    bool can_zip(unsigned int a, unsigned int b, double min_quality, double max_length) const;
    /// T1 where a region's corner vanishes: border vertices a, b, c joined
    /// pairwise by film edges of three films about one region (its
    /// cross-section, narrower than the T1 length) meet at their middle;
    /// the six triangles on the chords go, and the three borders become
    /// one. False (nothing changed) where the films would not agree.
    bool pinch(unsigned int a, unsigned int b, unsigned int c);
    /// T1 where a pocket of the outside air vanishes: the closed @p shell
    /// of triangles about it goes and its vertices become one junction
    /// point at their middle (four bubbles that met about a pocket meet
    /// at a point). False (nothing changed) where the films about it would
    /// not agree, a shell vertex is on a wire, or it would intersect.
    bool close_pocket(const std::vector<unsigned int> &shell);
    /// Flips a film edge (two triangles of one film) if that raises the
    /// worse triangle's quality and the film is flat there within
    /// @p min_normal_dot (cosine of the dihedral angle).
    bool flip(unsigned int a, unsigned int b, double min_normal_dot);

    /// Writes the edited mesh and fields into @p state (compacted, live
    /// vertices and triangles in their order) and for each new vertex a
    /// vertex it came from (state.vertex_origin). The caller rebuilds fem.
    void write(FilmState &state) const;

    /// Live triangles only (the remesher's loops).
    std::vector<std::array<unsigned int, 3>> triangles;
    std::vector<std::array<int, 2>>          regions;
    std::vector<dealii::Point<3>>            x;
    std::vector<Kind>                        kind;
    /// Per vertex: h, dh/dt and (if the state has one) P.
    std::vector<std::vector<double>> vertex_fields;
    std::vector<Tangent>             normal_velocity; ///< per vertex, or empty
    std::vector<Tangent>             velocity;        ///< per triangle
    std::vector<unsigned int>        origin;          ///< per vertex: the old vertex it came from

    /// Adds a vertex with the fields of @p like (the T1 pop's copies).
    unsigned int add_vertex(const dealii::Point<3> &p, unsigned int like, Kind k);
    /// Adds a triangle (its regions and velocity given) / re-points one.
    unsigned int add_triangle(const std::array<unsigned int, 3> &v, const std::array<int, 2> &r, const Tangent &u);
    void         set_triangle(unsigned int t, const std::array<unsigned int, 3> &v);
    void         remove_triangle(unsigned int t);
    /// Orders the regions @p film of a new triangle t so that they agree
    /// with its neighbours: at a border edge of t, the region between t and
    /// the next triangle counter-clockwise is the one that triangle has on
    /// that side.
    void         label_new_triangle(unsigned int t, const std::array<int, 2> &film);
    /// Kinds from the edge valences (after a pop changed the structure).
    void         classify();

    /// regions_agree() on every edge of the triangles at v; with
    /// @p borders_only on its edges of three or more films (what a move or
    /// a flip can change: on a film edge the order of two films is no
    /// matter of geometry).
    bool   star_agrees(unsigned int v, bool borders_only = false) const;
    /// The worst shape quality of the triangles at v.
    double worst_quality_at(unsigned int v) const;
    /// No triangle at v meets another triangle of the surface beyond what
    /// they share (exact predicates, near ones from a grid): an edit that
    /// would push a film through its neighbour is undone.
    bool   star_clear(unsigned int v) const;
    /// Vertex v was moved: its triangles are entered in the grid again.
    void   moved(unsigned int v);
    /// From now on every collapse, flip and T1 is checked for clearance
    /// (builds the grid); off by default (remesh() checks the whole
    /// surface once and comes back with this on only if it must).
    void   check_clearance();
    bool   triangle_clear(unsigned int t) const;

  private:
    /// Where a wire edge (a, b) is split: the middle of the arc of the
    /// circle through a, b and the wire's next vertex (the edge's middle on
    /// a straight wire).
    dealii::Point<3> wire_middle(unsigned int a, unsigned int b) const;
    /// A triangle on edge (a, b) whose other two edges are Plateau borders
    /// or wires: a film's corner (a film of one triangle where all three are).
    bool film_corner_on(unsigned int a, unsigned int b) const;
    bool can_collapse(unsigned int a, unsigned int b, const dealii::Point<3> &p, double min_quality,
                      double max_length, bool zip) const;
    /// Removes a into b (at their middle if @p middle), if can_collapse().
    bool merge(unsigned int a, unsigned int b, bool middle, double min_quality, double max_length, bool zip);
    /// Kind of one vertex from its edges' valences (after a zip).
    void classify_vertex(unsigned int v);

    std::vector<SurfaceMesh::WireEdge>       wire_edges;
    dealii::types::boundary_id               default_wire_id;
    WireCurves                              *curves            = nullptr;
    bool                                     wires_on_polyline = false;
    bool                                     labelled;
    std::vector<char>                        triangle_alive;
    /// Triangles by the grid cells their boxes touch (cell size: the input's
    /// mean edge); stale entries are skipped when read.
    double                                                       cell = 1;
    bool                                                         clearance = false;
    /// (a flat hash: per bucket a chain of {triangle, next} entries; cells
    /// that share a bucket only add candidates, which the boxes filter)
    std::vector<unsigned int>                                    grid_head;
    std::vector<std::array<unsigned int, 2>>                     grid_entry;
    void                                                         enter_grid(unsigned int t);
    /// Scratch of triangle_clear: which query last saw each triangle.
    mutable std::vector<unsigned int> stamp, candidates;
    mutable unsigned int              query = 0;
    std::vector<std::vector<unsigned int>>   star; ///< live triangles per vertex
  };

} // namespace lamella
