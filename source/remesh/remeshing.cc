#include <lamella/base/errors.h>
#include <lamella/remesh/intersections.h>
#include <lamella/remesh/remeshing.h>


#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <sstream>

namespace lamella
{
  void Remeshing::declare_parameters(dealii::ParameterHandler &prm)
  {
    using namespace dealii;
    prm.enter_subsection("Remeshing");
    prm.declare_entry("Target edge length", "1", Patterns::Double(0),
                      "L: edges longer than Split above x L are split, shorter than Collapse below x L "
                      "collapsed. In units of Length unit. 0 is refused.");
    prm.declare_entry("Length unit", "mean edge", Patterns::Selection("mean edge|metre"),
                      "'mean edge': Target edge length (and the adaptive lengths) relative to the input "
                      "mesh's mean edge length; 'metre': absolute.");
    prm.declare_entry("Interval", "1", Patterns::Integer(0),
                      "Remesh every this many steps (at the start of the step); 0: only by the rule of "
                      "Minimum quality.");
    prm.declare_entry("Minimum quality", "0.3", Patterns::Double(0, 1),
                      "Also remesh in any step with more triangles of shape quality (4 sqrt(3) area / "
                      "sum of squared edges) below this than the last remesh left (slivers the motion "
                      "holds are not remeshed again every step).");
    prm.declare_entry("Passes", "2", Patterns::Integer(1, 20),
                      "Rounds of split, collapse and flip per remesh.");
    prm.declare_entry("Split above", "1.3333333333", Patterns::Double(1),
                      "Edges longer than this x L are split (all films on a Plateau border together).");
    prm.declare_entry("Collapse below", "0.8", Patterns::Double(0, 1),
                      "Edges shorter than this x L are collapsed (a border vertex only along its border; "
                      "junction points and wires stay).");
    prm.declare_entry("Collapse quality", "0.2", Patterns::Double(0, 1),
                      "A collapse may not leave a triangle below this quality where it was better before.");
    prm.declare_entry("Flip angle", "20", Patterns::Double(0, 90),
                      "Largest dihedral angle [degrees] across a film edge that is flipped (never across "
                      "a Plateau border or a wire).");
    prm.declare_entry("Smoothing", "0.5", Patterns::Double(0, 1),
                      "Tangential relaxation after each remesh (fraction of the way to the centroid); the "
                      "film is re-sampled, not stretched. 0: none.");
    prm.declare_entry("Adaptive", "false", Patterns::Bool(),
                      "Finer where the film bends (an edge turns the normal by at most Curvature angle) "
                      "and where its thickness changes (Thickness variation), between Minimum length and "
                      "Maximum length.");
    prm.declare_entry("Curvature angle", "0.2", Patterns::Double(0),
                      "Read only with Adaptive: the normal's turn [rad] along one edge.");
    prm.declare_entry("Thickness variation", "0", Patterns::Double(0),
                      "Read only with Adaptive: the largest change of the thickness along one edge, as a "
                      "fraction of its mean there (e.g. 0.05: finer across drainage fronts and rim "
                      "bumps); 0: the thickness does not refine.");
    prm.declare_entry("Minimum length", "0.5", Patterns::Double(0),
                      "Read only with Adaptive: shortest target, in Length unit.");
    prm.declare_entry("Maximum length", "2", Patterns::Double(0),
                      "Read only with Adaptive: longest target, in Length unit.");
    prm.declare_entry("Improve input mesh", "true", Patterns::Bool(),
                      "Remesh the input before the first step (not on a resumed run).");
    prm.declare_entry("Input passes", "4", Patterns::Integer(1, 50),
                      "Read only with Improve input mesh: rounds for the input.");
    prm.declare_entry("T1", "true", Patterns::Bool(),
                      "Pull apart edges where four films meet (Plateau's laws allow three) into a new "
                      "film between the two bubbles that did not touch; zip films thinner than T1 length, "
                      "pull points of five regions apart, retract wedges of one region that reach a point "
                      "and close pockets of the outside air smaller than an edge (doc/remeshing.md).");
    prm.declare_entry("T1 length", "0.2", Patterns::Double(0, 1),
                      "Read only with T1: a film narrower than this [x L] (a chord between two of its "
                      "Plateau borders) is zipped shut there: its borders become one edge of four films, "
                      "which then pops the other way. Below 2 x Pop separation (hysteresis).");
    prm.declare_entry("Pop separation", "0.25", Patterns::Double(0, 0.5),
                      "Read only with T1: how far [x L] each side of a popped edge moves, so that the new "
                      "film starts 2 x this wide (its hysteresis: it is not collapsed back).");
    prm.declare_entry("Check intersections", "true", Patterns::Bool(),
                      "After every remesh, look for intersecting triangles (exact predicates) and stop "
                      "with a diagnosis naming them instead of going on.");
    prm.leave_subsection();
  }

  void Remeshing::parse_parameters(Parameters &prm)
  {
    Subsection s(prm, "Remeshing");
    target = prm.get_positive("Target edge length");
    unit   = prm.get("Length unit");
    interval        = prm.get_integer("Interval");
    minimum_quality = prm.get_double("Minimum quality");
    settings.passes         = prm.get_integer("Passes");
    settings.split_above    = prm.get_double("Split above");
    settings.collapse_below = prm.get_double("Collapse below");
    settings.collapse_quality = prm.get_double("Collapse quality");
    settings.flip_normal_dot  = std::cos(prm.get_double("Flip angle") * M_PI / 180);
    settings.smoothing        = prm.get_double("Smoothing");
    settings.adaptive         = prm.get_bool("Adaptive");
    if (settings.adaptive)
      {
        settings.curvature_angle = prm.get_positive("Curvature angle");
        settings.thickness_variation = prm.get_double("Thickness variation");
        min_length               = prm.get_positive("Minimum length");
        max_length               = prm.get_positive("Maximum length");
        if (!(min_length < max_length))
          prm.fail("Maximum length", "must be above Minimum length");
      }
    improve_input  = prm.get_bool("Improve input mesh");
    input_passes   = prm.get_integer("Input passes");
    t1             = prm.get_bool("T1");
    pop_separation = prm.get_double("Pop separation");
    t1_length      = prm.get_double("T1 length");
    if (t1 && !(t1_length < 2 * pop_separation))
      prm.fail("T1 length", "must be below 2 x Pop separation (" + std::to_string(2 * pop_separation) +
                              "): a new film would be zipped shut again at once");
    check_intersections = prm.get_bool("Check intersections");
    prm.leave(); // Remeshing -> Mesh -> Remeshing
    parse_wire_source(prm);
    prm.enter("Remeshing");
  }

  void Remeshing::parse_wire_source(Parameters &prm)
  {
    // A .geo's wires are gmsh's curves: split wire edges put their vertices
    // there, unless the mesh was displaced off them. An OBJ's wires are
    // their polylines.
    Subsection m(prm, "Mesh");
    if (prm.get("Source") != "file")
      return;
    const bool displaced = !is_zero_expression(prm.get("Displacement"));
    Subsection f(prm, "File");
    const std::string name      = prm.resolve_path(prm.get("File name"));
    const std::string extension = std::filesystem::path(name).extension().string();
    wires_on_polyline           = extension == ".obj";
    if (extension == ".geo" && !displaced)
      {
        wire_geometry = name;
        wire_scale    = prm.get_positive("Scale");
      }
  }

  std::vector<double> Remeshing::carried_state() const
  {
    std::vector<double> out{reference_length, double(events),       double(total_edits),
                            double(total_t1),  double(careful_left), double(left_below)};
    for (const auto &b : vanished)
      out.insert(out.end(), {b.at[0], b.at[1], b.at[2], double(b.regions[0]), double(b.regions[1]), double(b.age)});
    return out;
  }

  void Remeshing::restore_carried_state(const std::vector<double> &state)
  {
    if (state.size() >= 6 && state.size() % 6 == 0)
      {
        vanished.clear();
        for (unsigned int k = 6; k < state.size(); k += 6)
          vanished.push_back({dealii::Point<3>(state[k], state[k + 1], state[k + 2]),
                              {{int(state[k + 3]), int(state[k + 4])}},
                              static_cast<unsigned int>(state[k + 5])});
        reference_length = state[0];
        events           = static_cast<unsigned int>(state[1]);
        total_edits      = static_cast<unsigned int>(state[2]);
        total_t1         = static_cast<unsigned int>(state[3]);
        careful_left     = static_cast<unsigned int>(state[4]);
        left_below       = static_cast<unsigned int>(state[5]);
        set_lengths();
      }
  }

  void Remeshing::set_lengths()
  {
    const double scale = unit == "mean edge" ? reference_length : 1.;
    settings.target_length  = target * scale;
    settings.t1             = t1;
    settings.t1_length      = t1_length * settings.target_length;
    settings.pop_separation = pop_separation * settings.target_length;
    settings.min_length     = min_length * scale;
    settings.max_length     = max_length * scale;
    settings.check_intersections = check_intersections;
  }

  unsigned int Remeshing::below(const SurfaceMesh &mesh) const
  {
    unsigned int n = 0;
    for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
      n += triangle_quality(mesh, t) < minimum_quality;
    return n;
  }

  void Remeshing::initialize(FilmState &state, double)
  {
    // The unit is the input's mean edge (a resumed run gets it back from
    // its checkpoint in restore_carried_state).
    if (reference_length == 0)
      reference_length = mean_edge_length(state.mesh);
    set_lengths();
    if (improve_input && state.step == 0 && events == 0)
      run(state, input_passes);
    state.report.remesh_edits_total = total_edits;
    state.report.t1_events_total    = total_t1;
  }

  void Remeshing::run(FilmState &state, unsigned int passes)
  {
    RemeshSettings s = settings;
    s.passes         = passes;
    s.careful        = careful_left > 0;
    std::optional<WireCurves> curves; // gmsh open for this remesh only
    if (!wire_geometry.empty())
      s.wire_curves = &curves.emplace(wire_geometry, wire_scale);
    s.wires_on_polyline = wires_on_polyline;
    last             = remesh(state, s, &vanished);
    // Ten careful remeshes after one that needed it, then the fast one is
    // tried again (10bubbles.obj: the fast one intersected at every step).
    if (careful_left > 0)
      --careful_left;
    else if (last.retried)
      careful_left = 10;
    seconds["edit"] += last.seconds_edit;
    seconds["rebuild"] += last.seconds_rebuild;
    seconds["transfer"] += last.seconds_transfer;
    seconds["intersection check"] += last.seconds_check;
    // A film that passed through another (in the motion since the last
    // remesh, or in the input) stops the run here, before anything is
    // written from it.
    if (!last.intersections.empty())
      throw NumericalBreakdown(
        (state.step == 0 ? "the input surface intersects itself: " : "the surface intersects itself after remeshing: ") +
        describe_intersections(state.mesh, last.intersections) +
        (state.step == 0 ? " (films that cross, or touch along more than a shared edge)" :
                           " (a film passed through another in the motion: try a smaller time step)"));
    state.report.remesh_edits += last.splits + last.collapses + last.flips;
    state.report.t1_events += last.t1_events();
    ++state.report.remeshes;
    state.report.remesh_retries += last.retried;
    total_edits += last.splits + last.collapses + last.flips;
    total_t1 += last.t1_events();
    ++events;
    left_below = below(state.mesh);
  }

  void Remeshing::advance(FilmState &state, double)
  {
    // The step about to be made is state.step + 1. (A sliver left that
    // the motion mended is no longer counted as left.)
    const unsigned int now = below(state.mesh);
    left_below             = std::min(left_below, now);
    const bool due         = (interval > 0 && state.step % interval == 0) || now > left_below;
    if (due)
      run(state, settings.passes);
    state.report.remesh_edits_total = total_edits;
    state.report.t1_events_total    = total_t1;
  }

  LAMELLA_REGISTER(Stage, Remeshing, "remesh",
                   "keeps the labelled mesh even (edge split, collapse, flip, smoothing; Plateau borders "
                   "as curves, wires and junction points kept) and pops edges where four films meet (T1); "
                   "list it before normal motion; subsection Remeshing.")
} // namespace lamella
