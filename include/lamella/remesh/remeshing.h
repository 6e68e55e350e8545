#pragma once

#include <lamella/physics/stage.h>
#include <lamella/remesh/remesher.h>

namespace lamella
{
  /// The "remesh" stage (subsection Remeshing): keeps the labelled mesh
  /// even while the films move, and resolves edges where four films meet
  /// (T1). Listed before the stages that move the surface, so that the air
  /// volumes the remesh changes are restored in the same step. When it
  /// changes the mesh, the time loop rebuilds every other stage from the
  /// FilmState (state.topology_version). It can also improve the input
  /// mesh before the first step.
  class Remeshing : public Stage
  {
  public:
    static void declare_parameters(dealii::ParameterHandler &prm);
    void        parse_parameters(Parameters &prm) override;
    void        initialize(FilmState &state, double dt) override;
    void        advance(FilmState &state, double dt) override;
    std::map<std::string, double> part_timings() const override { return seconds; }
    /// The reference length (the input's mean edge), the counts of events,
    /// edits and T1s, the careful remeshes still to come, the slivers the
    /// last one left, and the points where borders vanished: a resumed run
    /// must not take them from its remeshed mesh.
    std::vector<double> carried_state() const override;
    void restore_carried_state(const std::vector<double> &state) override;

    /// What the last remesh did (tests, benchmarks).
    const RemeshReport &last_report() const { return last; }
    unsigned int        n_events() const { return events; }

  private:
    void run(FilmState &state, unsigned int passes);
    /// The lengths in metres from the reference length and the unit.
    void set_lengths();
    /// The triangles of @p mesh below Minimum quality.
    unsigned int below(const SurfaceMesh &mesh) const;
    /// Where the wires' curves are (subsection Mesh).
    void parse_wire_source(Parameters &prm);

    RemeshSettings settings;
    double         target = 1, reference_length = 0, pop_separation = 0.25, t1_length = 0.2;
    double         min_length = 0, max_length = 0;
    std::string    unit = "mean edge";
    unsigned int   interval = 1, input_passes = 4, events = 0, total_edits = 0, total_t1 = 0;
    /// Remeshes still to be made careful at once: where the fast remesh
    /// made the surface intersect, it would again at the next (the same
    /// edit near the same narrow gap), and trying costs a second remesh.
    unsigned int   careful_left = 0;
    double         minimum_quality = 0.3;
    /// Triangles below Minimum quality that the last remesh left (slivers
    /// the motion holds, that it could not mend): the quality rule remeshes
    /// when there are more, not again for these.
    unsigned int   left_below = 0;
    bool           improve_input = true, t1 = true, check_intersections = true;
    /// A .geo whose curves the wires are (empty: none), the mesh's scale
    /// on it; an OBJ's wires stay on their polylines.
    std::string    wire_geometry;
    double         wire_scale        = 1;
    bool           wires_on_polyline = false;
    RemeshReport   last;
    std::vector<VanishedBorder> vanished;
    std::map<std::string, double> seconds;
  };
} // namespace lamella
