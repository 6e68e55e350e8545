#include <lamella/physics/film_forces.h>
#include <lamella/physics/surface_motion.h>
#include <lamella/remesh/intersections.h>
#include <lamella/remesh/local_mesh.h>
#include <lamella/remesh/remesher.h>
#include <lamella/remesh/t1.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <set>

namespace lamella
{
  namespace
  {
    using Clock = std::chrono::steady_clock;
    double since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

    /// Every live edge once, as (a, b) with a < b, in the order of the
    /// first triangle that has it (no sort: a triangle lists an edge when
    /// it is the lowest-numbered live triangle on it).
    std::vector<std::array<unsigned int, 2>> live_edges(const LocalMesh &mesh)
    {
      std::vector<std::array<unsigned int, 2>> edges;
      edges.reserve(2 * mesh.n_triangles());
      for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
        if (mesh.alive(t))
          for (unsigned int k = 0; k < 3; ++k)
            {
              const unsigned int a = mesh.triangles[t][k], b = mesh.triangles[t][(k + 1) % 3];
              if (mesh.lowest_triangle_on(a, b) == t)
                edges.push_back({{std::min(a, b), std::max(a, b)}});
            }
      return edges;
    }

    /// The target edge length at each vertex: uniform, or finer where the
    /// film bends (the normal turns by curvature_angle along an edge) or
    /// its thickness changes (by thickness_variation of its mean).
    std::vector<double> vertex_targets(const LocalMesh &mesh, const RemeshSettings &s)
    {
      std::vector<double> target(mesh.n_vertices(), s.target_length);
      if (!s.adaptive)
        return target;
      std::vector<Tangent> normal(mesh.n_vertices());
      for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
        if (mesh.alive(t))
          for (const unsigned int v : mesh.triangles[t])
            normal[v] += mesh.normal(t);
      for (auto &n : normal)
        if (n.norm() > 0)
          n /= n.norm();
      std::vector<double> curvature(mesh.n_vertices(), 0.), thickness_gradient(mesh.n_vertices(), 0.);
      const auto         &h = mesh.vertex_fields[0];
      for (const auto &e : live_edges(mesh))
        {
          // |grad h| / h along the edge: refined, the edge's share of the
          // change shrinks with it (the split's h is linear along it).
          if (const double mean = 0.5 * (h[e[0]] + h[e[1]]); s.thickness_variation > 0 && mean > 0)
            {
              const double g = std::abs(h[e[0]] - h[e[1]]) / (mean * mesh.length(e[0], e[1]));
              thickness_gradient[e[0]] = std::max(thickness_gradient[e[0]], g);
              thickness_gradient[e[1]] = std::max(thickness_gradient[e[1]], g);
            }
          // Film edges only: at a border the films' normals differ by the
          // 120 degrees between them, which is no curvature.
          if (mesh.edge_triangles(e[0], e[1]).size() != 2)
            continue;
          const double k = (normal[e[0]] - normal[e[1]]).norm() / mesh.length(e[0], e[1]);
          curvature[e[0]] = std::max(curvature[e[0]], k);
          curvature[e[1]] = std::max(curvature[e[1]], k);
        }
      for (unsigned int v = 0; v < mesh.n_vertices(); ++v)
        {
          double wanted = curvature[v] > 0 ? s.curvature_angle / curvature[v] : s.max_length;
          if (thickness_gradient[v] > 0)
            wanted = std::min(wanted, s.thickness_variation / thickness_gradient[v]);
          target[v] = std::clamp(wanted, s.min_length, s.max_length);
        }
      return target;
    }

    unsigned int split_long_edges(LocalMesh &mesh, const RemeshSettings &s)
    {
      unsigned int splits = 0;
      for (unsigned int round = 0; round < 4; ++round)
        {
          const auto target = vertex_targets(mesh, s);
          std::vector<std::pair<double, std::array<unsigned int, 2>>> longest;
          for (const auto &e : live_edges(mesh))
            {
              const double limit = s.split_above * std::min(target[e[0]], target[e[1]]);
              if (mesh.length(e[0], e[1]) > limit)
                longest.push_back({-mesh.length(e[0], e[1]) / limit, e});
            }
          if (longest.empty())
            break;
          std::sort(longest.begin(), longest.end());
          unsigned int here = 0;
          for (const auto &[ratio, e] : longest)
            if (!mesh.edge_triangles(e[0], e[1]).empty() &&
                mesh.split(e[0], e[1]) != dealii::numbers::invalid_unsigned_int)
              ++here;
          splits += here;
          if (here == 0)
            break;
        }
      return splits;
    }

    unsigned int collapse_short_edges(LocalMesh &mesh, const RemeshSettings &s)
    {
      const auto target = vertex_targets(mesh, s);
      std::vector<std::pair<double, std::array<unsigned int, 2>>> shortest;
      for (const auto &e : live_edges(mesh))
        {
          const double reference = std::min(target[e[0]], target[e[1]]);
          if (mesh.length(e[0], e[1]) < s.collapse_below * reference)
            shortest.push_back({mesh.length(e[0], e[1]) / reference, e});
        }
      std::sort(shortest.begin(), shortest.end());
      unsigned int collapses = 0;
      for (const auto &[ratio, e] : shortest)
        {
          const unsigned int a = e[0], b = e[1];
          if (!mesh.vertex_alive(a) || !mesh.vertex_alive(b) || mesh.edge_triangles(a, b).empty() ||
              !(mesh.length(a, b) < s.collapse_below * std::min(target[a], target[b])))
            continue;
          const double max_length = s.split_above * std::min(target[a], target[b]);
          // The freer vertex goes into the more constrained one.
          const bool ok = mesh.kind[a] > mesh.kind[b]
                            ? mesh.collapse(b, a, s.collapse_quality, max_length)
                            : mesh.collapse(a, b, s.collapse_quality, max_length) ||
                                (mesh.kind[a] == mesh.kind[b] && mesh.collapse(b, a, s.collapse_quality, max_length));
          collapses += ok;
        }
      return collapses;
    }

    /// The regions about vertex v.
    std::set<int> regions_at(const LocalMesh &mesh, unsigned int v)
    {
      std::set<int> out;
      for (const unsigned int t : mesh.triangles_at(v))
        out.insert(mesh.regions[t].begin(), mesh.regions[t].end());
      return out;
    }

    /// A chord (a, b) across a film, shorter than the T1 length, that
    /// cannot zip because a third border vertex c is joined to both across
    /// two more films: the three films enclose a channel of one region
    /// (air squeezed out between bubbles, or a bubble's corner) whose
    /// width there is the chord: the channel is pinched shut.
    bool pinch_corner(LocalMesh &mesh, unsigned int a, unsigned int b)
    {
      if (mesh.kind[a] != LocalMesh::border || mesh.kind[b] != LocalMesh::border ||
          mesh.edge_triangles(a, b).size() != 2)
        return false;
      const auto na = mesh.neighbours(a), nb = mesh.neighbours(b);
      std::vector<unsigned int> common;
      std::set_intersection(na.begin(), na.end(), nb.begin(), nb.end(), std::back_inserter(common));
      for (const unsigned int c : common)
        if (mesh.kind[c] == LocalMesh::border && mesh.pinch(a, b, c))
          return true;
      return false;
    }

    /// T1 where a film is thinner than t1_length (its chords between two
    /// of its border vertices) or a Plateau border shorter (an edge between
    /// two junction points): shortest first, joined. A vanished border's
    /// point is recorded in @p vanished.
    unsigned int zip_thin_films(LocalMesh &mesh, const RemeshSettings &s, std::vector<VanishedBorder> &vanished,
                                const std::function<void()> &before_first_zip)
    {
      std::vector<std::pair<double, std::array<unsigned int, 2>>> chords;
      for (const auto &e : live_edges(mesh))
        if (mesh.kind[e[0]] != LocalMesh::film && mesh.kind[e[1]] != LocalMesh::film &&
            mesh.length(e[0], e[1]) < s.t1_length)
          chords.push_back({mesh.length(e[0], e[1]), e});
      std::sort(chords.begin(), chords.end());
      unsigned int zips = 0;
      for (const auto &[length, e] : chords)
        if (mesh.vertex_alive(e[0]) && mesh.vertex_alive(e[1]) && !mesh.edge_triangles(e[0], e[1]).empty() &&
            mesh.kind[e[0]] != LocalMesh::film && mesh.kind[e[1]] != LocalMesh::film)
          {
            // A border between two junction points: the regions at its
            // ends but not on it come together where it was.
            std::set<int> apart;
            const bool    border = mesh.kind[e[0]] == LocalMesh::junction && mesh.kind[e[1]] == LocalMesh::junction &&
                                mesh.edge_triangles(e[0], e[1]).size() >= 3;
            if (border)
              {
                std::set<int> on_edge;
                for (const unsigned int t : mesh.edge_triangles(e[0], e[1]))
                  on_edge.insert(mesh.regions[t].begin(), mesh.regions[t].end());
                for (const unsigned int v : e)
                  for (const int r : regions_at(mesh, v))
                    if (!on_edge.count(r))
                      apart.insert(r);
              }
            // A chord across a film (or a border edge carrying a film's
            // corner): if the four-film edges the zip makes would pop back
            // into a film it removed (that film's tension wins), the film is
            // only narrow there (a wedge at a junction point, the tapered end
            // of a new film), not collapsing: no T1 (else it is zipped and
            // popped again at every remesh).
            before_first_zip();
            std::set<std::array<int, 2>> removed;
            if (!border)
              for (const unsigned int t : mesh.edge_triangles(e[0], e[1]))
                removed.insert(std::array<int, 2>{{std::min(mesh.regions[t][0], mesh.regions[t][1]),
                                                   std::max(mesh.regions[t][0], mesh.regions[t][1])}});
            const double               max_length = s.split_above * s.target_length;
            std::unique_ptr<LocalMesh> before =
              !removed.empty() && mesh.can_zip(e[0], e[1], 0, max_length) ? std::make_unique<LocalMesh>(mesh) : nullptr;
            if (mesh.zip(e[0], e[1], 0, max_length))
              {
                const unsigned int kept  = mesh.vertex_alive(e[0]) ? e[0] : e[1];
                const auto         links = mesh.neighbours(kept);
                if (before && std::any_of(links.begin(), links.end(), [&](unsigned int w) {
                      return mesh.edge_triangles(kept, w).size() == 4 && removed.count(pop_film_regions(mesh, kept, w));
                    }))
                  {
                    mesh = std::move(*before);
                    continue;
                  }
              }
            else if (!pinch_corner(mesh, e[0], e[1]))
              continue;
            ++zips;
            // (one region: it meets itself there, {r, r})
            if (apart.size() == 2 || apart.size() == 1)
              {
                const unsigned int kept = mesh.vertex_alive(e[0]) ? e[0] : e[1];
                vanished.push_back(VanishedBorder{mesh.x[kept], {{*apart.begin(), *apart.rbegin()}}});
              }
          }
      return zips;
    }

    unsigned int flip_edges(LocalMesh &mesh, const RemeshSettings &s)
    {
      unsigned int flips = 0;
      for (unsigned int sweep = 0; sweep < 2; ++sweep)
        {
          unsigned int here = 0;
          for (const auto &e : live_edges(mesh))
            here += mesh.flip(e[0], e[1], s.flip_normal_dot);
          flips += here;
          if (here == 0)
            break;
        }
      return flips;
    }
  } // namespace

  double mean_edge_length(const SurfaceMesh &mesh)
  {
    const EdgeIncidence edges(mesh);
    double              sum = 0;
    for (const auto &e : edges.vertices)
      sum += mesh.vertices[e[0]].distance(mesh.vertices[e[1]]);
    return edges.n_edges() ? sum / edges.n_edges() : 0;
  }

  double worst_quality(const SurfaceMesh &mesh)
  {
    double worst = 1;
    for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
      worst = std::min(worst, triangle_quality(mesh, t));
    return worst;
  }

  namespace
  {
    /// One remesh of @p state (see remesh()); with @p careful every edit
    /// and every smoothing move is checked for clearance (exact predicates
    /// against the triangles near it) and undone where it would make the
    /// surface intersect.
    RemeshReport remesh_once(FilmState &state, const RemeshSettings &settings, bool careful,
                             std::vector<VanishedBorder> &vanished,
                             const std::vector<unsigned int> &old_component, const std::vector<double> &old_liquid)
    {
      RemeshReport report;
      auto         start          = Clock::now();
      report.worst_quality_before = worst_quality(state.mesh);

      LocalMesh mesh(state);
      mesh.set_wire_curves(settings.wire_curves, settings.wires_on_polyline);
      if (careful)
        mesh.check_clearance();
      if (settings.t1)
        report.pops += pop_four_film_edges(mesh, settings.pop_separation);
      // A T1 is made whole or not at all: the mesh as it was before the
      // first zip, to go back to if the pop after the zips leaves more
      // edges of four films than there were (a pop refused because the
      // films about it would not agree, or would intersect).
      std::unique_ptr<LocalMesh>  before_zips;
      std::vector<VanishedBorder> vanished_before_zips;
      RemeshReport                report_before_zips;
      unsigned int                pass_before_zips = 0;
      for (unsigned int pass = 0; pass < settings.passes; ++pass)
        {
          report.splits += split_long_edges(mesh, settings);
          report.collapses += collapse_short_edges(mesh, settings);
          if (settings.t1)
            report.zips += zip_thin_films(mesh, settings, vanished, [&]() {
              if (before_zips)
                return;
              before_zips          = std::make_unique<LocalMesh>(mesh);
              vanished_before_zips = vanished;
              report_before_zips   = report;
              pass_before_zips     = pass;
            });
          report.flips += flip_edges(mesh, settings);
        }
      // What the zips closed, popped in the same remesh.
      if (settings.t1 && report.zips > 0)
        {
          report.pops += pop_four_film_edges(mesh, settings.pop_separation);
          if (four_film_edges(mesh) > four_film_edges(*before_zips))
            {
              mesh     = std::move(*before_zips);
              vanished = std::move(vanished_before_zips);
              report   = report_before_zips;
              for (unsigned int pass = pass_before_zips; pass < settings.passes; ++pass)
                {
                  if (pass > pass_before_zips)
                    {
                      report.splits += split_long_edges(mesh, settings);
                      report.collapses += collapse_short_edges(mesh, settings);
                    }
                  report.flips += flip_edges(mesh, settings);
                }
            }
        }
      if (settings.t1)
        {
          report.pockets += close_pockets(mesh, settings.target_length);
          report.pops += pop_junction_points(mesh, settings.pop_separation, vanished, settings.target_length);
          // Each vanished border's point, followed to the junction point
          // nearest it; gone where none is near.
          std::vector<VanishedBorder> kept;
          for (auto b : vanished)
            {
              double       nearest = settings.target_length;
              unsigned int at      = dealii::numbers::invalid_unsigned_int;
              for (unsigned int v = 0; v < mesh.n_vertices(); ++v)
                if (mesh.vertex_alive(v) && mesh.kind[v] == LocalMesh::junction && mesh.x[v].distance(b.at) < nearest)
                  {
                    nearest = mesh.x[v].distance(b.at);
                    at      = v;
                  }
              if (at != dealii::numbers::invalid_unsigned_int && ++b.age <= vanished_border_memory)
                {
                  b.at = mesh.x[at];
                  kept.push_back(b);
                }
            }
          vanished = std::move(kept);
        }
      // A T1 leaves the triangles it stretched or squeezed about the new
      // film; the mesh is mended there before anything moves it, by
      // collapses that leave no triangle below 0.4 where it was worse
      // (looser ones here let the motion fold 10bubbles.obj's films over
      // at step 4; none left the gmsh cluster stopping at step 5).
      if (report.t1_events() > 0)
        {
          RemeshSettings mend   = settings;
          mend.collapse_quality = std::max(settings.collapse_quality, 0.4);
          for (unsigned int pass = 0; pass < settings.passes; ++pass)
            {
              report.splits += split_long_edges(mesh, mend);
              report.collapses += collapse_short_edges(mesh, mend);
              report.flips += flip_edges(mesh, mend);
            }
        }
      report.seconds_edit = since(start);
      // Without edits the mesh only slides (below): no rebuild, no change of
      // topology for the other stages.
      if (report.changed())
        {
          mesh.write(state);
          start             = Clock::now();
          state.retired_fem = std::move(state.fem);
          state.fem         = std::make_unique<SurfaceFEM>(state.mesh);
          report.seconds_rebuild = since(start);
        }
      else
        {
          state.vertex_origin.resize(state.mesh.n_vertices());
          for (unsigned int v = 0; v < state.mesh.n_vertices(); ++v)
            state.vertex_origin[v] = v;
        }

      start = Clock::now();
      unsigned int n_new = 0;
      const auto   new_component = vertex_components(state.mesh, n_new);
      if (settings.smoothing > 0)
        {
          // The smoothing slides the mesh along the film: the fields are
          // re-sampled, not stretched (move_surface). A vertex whose slide
          // would turn a film past another at a border, or make a triangle
          // worse than it was (and below 0.3), stays.
          const NormalSpaces   spaces(state);
          std::vector<Tangent> slide = tangential_relaxation(state, spaces, settings.smoothing);
          LocalMesh            probe(state);
          if (careful)
            probe.check_clearance();
          std::vector<unsigned int> star;
          std::vector<Tangent>      normal_before;
          for (unsigned int i = 0; i < slide.size(); ++i)
            if (slide[i].norm_square() > 0)
              {
                const double before = probe.worst_quality_at(i);
                star                = probe.triangles_at(i);
                normal_before.clear();
                for (const unsigned int t : star)
                  normal_before.push_back(probe.normal(t));
                probe.x[i] += slide[i];
                probe.moved(i);
                const double after = probe.worst_quality_at(i);
                // (a slide that turns a triangle by more than 60 degrees
                // folds the film onto its neighbour, as in a T1's narrow strip)
                bool folds = false;
                for (unsigned int k = 0; k < star.size(); ++k)
                  folds = folds || probe.normal(star[k]) * normal_before[k] < 0.5;
                if (folds || !probe.star_agrees(i, true) || (after < before && after < 0.3) || !probe.star_clear(i))
                  {
                    probe.x[i] -= slide[i];
                    probe.moved(i);
                    slide[i] = Tangent();
                  }
              }
          const auto at = state.mesh.vertices;
          move_surface(state, at, &slide, &new_component, n_new);
        }
      // Each component's liquid back to what it was before the remesh.
      std::vector<unsigned int> old_of_new(n_new, 0);
      for (unsigned int v = 0; v < state.mesh.n_vertices(); ++v)
        old_of_new[new_component[v]] = old_component[state.vertex_origin[v]];
      const auto liquid = component_masses(state, new_component, n_new);
      std::vector<double> factor(n_new, 1.);
      for (unsigned int c = 0; c < n_new; ++c)
        if (liquid[c] > 0)
          {
            factor[c]                = old_liquid[old_of_new[c]] / liquid[c];
            report.liquid_correction = std::max(report.liquid_correction, std::abs(factor[c] - 1));
          }
      for (unsigned int v = 0; v < state.mesh.n_vertices(); ++v)
        state.thickness[v] *= factor[new_component[v]];
      // The P0 velocity in its (new) triangle's plane, its speed kept.
      for (unsigned int t = 0; t < state.mesh.n_triangles(); ++t)
        {
          const Tangent &n     = state.fem->cell_normals()[t];
          const double   speed = state.velocity[t].norm();
          Tangent        u     = state.velocity[t] - (state.velocity[t] * n) * n;
          if (const double length = u.norm(); length > 0)
            state.velocity[t] = (speed / length) * u;
        }
      if (report.changed())
        {
          ++state.topology_version;
          ++state.geometry_version;
        }
      report.worst_quality_after = worst_quality(state.mesh);
      report.seconds_transfer    = since(start);
      return report;
    }
  } // namespace

  RemeshReport remesh(FilmState &state, const RemeshSettings &settings, std::vector<VanishedBorder> *vanished)
  {
    std::vector<VanishedBorder>       none;
    std::vector<VanishedBorder>      &memory          = vanished ? *vanished : none;
    const std::vector<VanishedBorder> vanished_before = memory;
    unsigned int n_old = 0;
    const auto   old_component = vertex_components(state.mesh, n_old);
    const auto   old_liquid    = component_masses(state, old_component, n_old);
    // Made with every edit checked for clearance, then checked whole.
    const auto careful_remesh = [&]() {
      RemeshReport report     = remesh_once(state, settings, true, memory, old_component, old_liquid);
      report.careful          = true;
      const auto check_start  = Clock::now();
      report.intersections    = intersecting_triangles(state.mesh);
      report.seconds_check    = since(check_start);
      return report;
    };
    if (settings.careful && settings.check_intersections)
      return careful_remesh();
    // Fast first: the edits without clearance checks, then one exact check
    // of the whole surface. Only if that finds the remesh made it intersect
    // (it did not before) is the remesh made again from the same state with
    // every edit checked (measured on giantBubble: 1.05 s an event with the
    // checks on every edit, doc/remeshing.md).
    const FilmSnapshot before(state, true);
    const auto         clock  = Clock::now();
    RemeshReport       report = remesh_once(state, settings, false, memory, old_component, old_liquid);
    if (!settings.check_intersections)
      return report;
    const auto check_start = Clock::now();
    report.intersections   = intersecting_triangles(state.mesh);
    report.seconds_check   = since(check_start);
    if (report.intersections.empty() || !intersecting_triangles(before.mesh, 1).empty())
      return report;
    before.restore(state);
    const double first = since(clock);
    memory             = vanished_before;
    report             = careful_remesh();
    report.retried     = true;
    report.seconds_edit += first;
    return report;
  }


} // namespace lamella
