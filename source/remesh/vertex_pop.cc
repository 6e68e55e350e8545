#include <lamella/remesh/t1.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <tuple>

namespace lamella
{
  namespace
  {
    /// The regions about a vertex v as cones (one region can meet v in
    /// several, where it touches itself there): cone[2 i + s] is the cone
    /// on side s of star[i] (the side of regions[star[i]][s]), label[c] its
    /// region. Two sides bound one cone where they face each other across
    /// a gap about an edge at v.
    struct Cones
    {
      std::vector<int> cone;
      std::vector<int> label;
    };

    /// Where triangle t is in the star.
    int position(const std::vector<unsigned int> &star, unsigned int t)
    {
      return std::find(star.begin(), star.end(), t) - star.begin();
    }

    Cones cones_at(const LocalMesh &mesh, unsigned int v, const std::vector<unsigned int> &star)
    {
      std::vector<int> parent(2 * star.size());
      for (unsigned int i = 0; i < parent.size(); ++i)
        parent[i] = i;
      const auto root = [&](int i) {
        while (parent[i] != i)
          i = parent[i] = parent[parent[i]];
        return i;
      };
      for (const unsigned int w : mesh.neighbours(v))
        {
          const auto on_edge = mesh.edge_triangles(v, w);
          Tangent    e       = mesh.x[w] - mesh.x[v];
          e /= e.norm();
          Tangent reference = mesh.x[mesh.third(on_edge[0], v, w)] - mesh.x[v];
          reference -= (reference * e) * e;
          reference /= reference.norm();
          // (angle, triangle, the side facing the next one counter-clockwise)
          std::vector<std::tuple<double, int, int>> order;
          for (const unsigned int t : on_edge)
            {
              bool         ccw   = false;
              const double angle = mesh.angle_about(t, v, w, e, reference, ccw);
              order.emplace_back(angle, position(star, t), ccw ? 1 : 0);
            }
          std::sort(order.begin(), order.end());
          for (unsigned int k = 0; k < order.size(); ++k)
            {
              const auto [a, t, ccw_side]       = order[k];
              const auto [b, next, next_ccw_side] = order[(k + 1) % order.size()];
              parent[root(2 * t + ccw_side)] = root(2 * next + (1 - next_ccw_side));
            }
        }
      Cones            cones;
      std::vector<int> id(parent.size(), -1);
      cones.cone.resize(parent.size());
      for (unsigned int i = 0; i < parent.size(); ++i)
        {
          const int r = root(i);
          if (id[r] < 0)
            {
              id[r] = cones.label.size();
              cones.label.push_back(mesh.regions[star[i / 2]][i % 2]);
            }
          cones.cone[i] = id[r];
        }
      return cones;
    }

    /// One film's triangles about a vertex v, from one Plateau border to
    /// the next: path holds the link vertices in order (path[i], path[i+1]
    /// on triangle[i]), film its two cones, ends[k] the cone that the
    /// border at path's end k adds to the film's two.
    struct FilmFan
    {
      std::vector<unsigned int> triangle;
      std::vector<unsigned int> path;
      std::array<int, 2>        film;
      std::array<int, 2>        ends;
    };

    bool has(const std::array<int, 2> &film, int r) { return film[0] == r || film[1] == r; }

    /// The film fans at v; false where v is not a point of films between
    /// three-film borders (a wire, a four-film edge, a film closed about v).
    bool fans_at(const LocalMesh &mesh, unsigned int v, const std::vector<unsigned int> &star, const Cones &cones,
                 std::vector<FilmFan> &fans)
    {
      std::vector<char> seen(star.size(), 0);
      for (unsigned int i = 0; i < star.size(); ++i)
        if (!seen[i])
          {
            FilmFan fan;
            fan.triangle = mesh.fan_at(v, star[i]);
            fan.film     = {{cones.cone[2 * i], cones.cone[2 * i + 1]}};
            for (const unsigned int t : fan.triangle)
              seen[position(star, t)] = 1;
            // Walk from an end (a link vertex on one triangle of the fan).
            std::vector<std::array<unsigned int, 2>> links;
            for (const unsigned int t : fan.triangle)
              {
                std::array<unsigned int, 2> l{{0, 0}};
                unsigned int                n = 0;
                for (const unsigned int w : mesh.triangles[t])
                  if (w != v)
                    l[n++] = w;
                links.push_back(l);
              }
            const auto count = [&](unsigned int w) {
              unsigned int c = 0;
              for (const auto &l : links)
                c += (l[0] == w) + (l[1] == w);
              return c;
            };
            unsigned int start = dealii::numbers::invalid_unsigned_int;
            for (const auto &l : links)
              for (const unsigned int w : l)
                if (count(w) == 1 && start == dealii::numbers::invalid_unsigned_int)
                  start = w;
            if (start == dealii::numbers::invalid_unsigned_int)
              return false;
            std::vector<char> used(links.size(), 0);
            fan.path = {start};
            std::vector<unsigned int> ordered;
            for (unsigned int step = 0; step < links.size(); ++step)
              {
                const unsigned int w = fan.path.back();
                unsigned int       k = 0;
                while (k < links.size() && (used[k] || (links[k][0] != w && links[k][1] != w)))
                  ++k;
                if (k == links.size())
                  return false;
                used[k] = 1;
                ordered.push_back(fan.triangle[k]);
                fan.path.push_back(links[k][0] == w ? links[k][1] : links[k][0]);
              }
            fan.triangle = ordered;
            for (const unsigned int end : {0u, 1u})
              {
                const unsigned int w       = end == 0 ? fan.path.front() : fan.path.back();
                const auto         on_edge = mesh.edge_triangles(v, w);
                if (on_edge.size() != 3)
                  return false;
                fan.ends[end] = -1;
                for (const unsigned int t : on_edge)
                  for (const int s : {0, 1})
                    if (const int c = cones.cone[2 * position(star, t) + s]; !has(fan.film, c))
                      fan.ends[end] = c;
              }
            fans.push_back(fan);
          }
      return true;
    }

    /// Gradient of triangle t's area with respect to its vertex v.
    Tangent area_gradient(const LocalMesh &mesh, unsigned int t, unsigned int v)
    {
      std::array<unsigned int, 2> pq{{0, 0}};
      unsigned int                n = 0;
      for (const unsigned int w : mesh.triangles[t])
        if (w != v)
          pq[n++] = w;
      const Tangent e = mesh.x[pq[1]] - mesh.x[pq[0]];
      Tangent       r = mesh.x[v] - mesh.x[pq[0]];
      r -= (r * e) / (e * e) * e;
      return r.norm() > 0 ? 0.5 * e.norm() / r.norm() * r : Tangent();
    }

    /// A way to pull the point v apart: v and its copies (copy 0 is v)
    /// take the star's triangles by side[], each copy moves @p separation
    /// x offset[c]; each cut film gets one new triangle on the new border
    /// between two copies, at its link vertex apex; the triangle form also
    /// makes a new film over the three copies.
    struct VertexPop
    {
      struct Cut
      {
        unsigned int       apex, reference;
        std::array<int, 2> copies; ///< the two copies the new triangle joins
      };
      std::vector<int>     side;
      std::vector<Tangent> offset;
      std::vector<Cut>     cuts;
      std::array<int, 2>   new_film{{-1, -1}};
      double               rate = std::numeric_limits<double>::max(); ///< d(area)/d(separation)
      /// The borders each copy must end with (empty: four, or two where the
      /// triangle form opened a region into itself).
      std::vector<unsigned int> borders;
    };

    Tangent force(const LocalMesh &mesh, unsigned int v, const std::vector<unsigned int> &star,
                  const std::vector<int> &side, int c)
    {
      Tangent f;
      for (unsigned int i = 0; i < star.size(); ++i)
        if (side[i] == c)
          f -= area_gradient(mesh, star[i], v);
      return f;
    }

    Tangent unit(const Tangent &t) { return t.norm() > 0 ? t / t.norm() : t; }

    /// Cuts @p fan between the copies @p first_copy (at its path's start)
    /// and @p last_copy at the link vertex most nearly across @p across_of.
    void cut_fan(const LocalMesh &mesh, unsigned int v, const std::vector<unsigned int> &star, const FilmFan &fan,
                 int first_copy, int last_copy, const Tangent &across_of, VertexPop &pop)
    {
      const unsigned int n      = fan.triangle.size();
      unsigned int       best   = 0;
      double             across = std::numeric_limits<double>::max();
      for (unsigned int j = 0; j <= n; ++j)
        {
          const Tangent r = mesh.x[fan.path[j]] - mesh.x[v];
          if (const double c = std::abs(r * across_of) / r.norm(); c < across)
            {
              across = c;
              best   = j;
            }
        }
      // triangle[i] lies between path[i] and path[i + 1].
      for (unsigned int i = 0; i < n; ++i)
        pop.side[position(star, fan.triangle[i])] = i < best ? first_copy : last_copy;
      pop.cuts.push_back({fan.path[best], fan.triangle[best == n ? n - 1 : best], {{first_copy, last_copy}}});
    }

    /// The area's rate of change as the copies move apart: each copy's
    /// triangles by its force, the cut films' new triangles by their
    /// growth (the triangle form's new film grows only at second order).
    void rate_of(const LocalMesh &mesh, unsigned int v, const std::vector<unsigned int> &star, VertexPop &pop)
    {
      pop.rate = 0;
      for (unsigned int c = 0; c < pop.offset.size(); ++c)
        pop.rate -= force(mesh, v, star, pop.side, c) * pop.offset[c];
      for (const auto &cut : pop.cuts)
        pop.rate +=
          0.5 * cross_product_3d(pop.offset[cut.copies[1]] - pop.offset[cut.copies[0]], mesh.x[cut.apex] - mesh.x[v])
                  .norm();
    }

    /// Edge form: D and E, which do not touch at v, are pulled further
    /// apart onto two junction points joined by a border of the three
    /// films between A, B and C (what a vanished border was; also the end
    /// of an edge pop's new film).
    VertexPop edge_form(const LocalMesh &mesh, unsigned int v, const std::vector<unsigned int> &star,
                        const std::vector<FilmFan> &fans, int D, int E)
    {
      VertexPop pop;
      pop.side.assign(star.size(), -1);
      std::vector<unsigned int> cut;
      const auto copy_of = [&](int r) { return r == D ? 0 : r == E ? 1 : -1; };
      for (unsigned int f = 0; f < fans.size(); ++f)
        {
          const FilmFan &fan = fans[f];
          int            c   = has(fan.film, D) ? 0 : has(fan.film, E) ? 1 : -1;
          if (c < 0)
            {
              if (copy_of(fan.ends[0]) < 0 || copy_of(fan.ends[0]) + copy_of(fan.ends[1]) != 1)
                return pop;
              cut.push_back(f);
              continue;
            }
          for (const unsigned int t : fan.triangle)
            pop.side[position(star, t)] = c;
        }
      if (cut.size() != 3)
        return pop;
      const Tangent d = unit(force(mesh, v, star, pop.side, 0) - force(mesh, v, star, pop.side, 1));
      if (d.norm() == 0)
        return pop;
      for (const unsigned int f : cut)
        {
          const bool forward = copy_of(fans[f].ends[0]) == 0;
          cut_fan(mesh, v, star, fans[f], forward ? 0 : 1, forward ? 1 : 0, d, pop);
        }
      pop.offset = {d, -d};
      rate_of(mesh, v, star, pop);
      return pop;
    }

    /// Triangle form (the 3D T1, a border becoming a film): D and E are
    /// brought into contact by a new triangular film whose corners are
    /// where the films A|B, B|C and C|A now end; the films between A, B,
    /// C and D or E are cut at the new film's borders.
    VertexPop triangle_form(const LocalMesh &mesh, unsigned int v, const std::vector<unsigned int> &star,
                            const std::vector<FilmFan> &fans, int D, int E, const std::vector<int> &label)
    {
      VertexPop        pop;
      std::vector<int> abc;
      for (int r = 0; r < 5; ++r)
        if (r != D && r != E)
          abc.push_back(r);
      pop.side.assign(star.size(), -1);
      // Copy k holds the film between abc[k] and abc[k + 1].
      const auto copy_of_pair = [&](int p, int q) {
        for (int k = 0; k < 3; ++k)
          if ((abc[k] == p && abc[(k + 1) % 3] == q) || (abc[k] == q && abc[(k + 1) % 3] == p))
            return k;
        return -1;
      };
      std::array<Tangent, 3> towards;
      std::array<int, 3>     count{{0, 0, 0}};
      Tangent                axis; // from E's side to D's
      for (const FilmFan &fan : fans)
        {
          const int c = copy_of_pair(fan.film[0], fan.film[1]);
          Tangent   middle;
          for (const unsigned int w : fan.path)
            middle += unit(mesh.x[w] - mesh.x[v]);
          if (c >= 0)
            {
              ++count[c];
              towards[c] = unit(middle);
              for (const unsigned int t : fan.triangle)
                pop.side[position(star, t)] = c;
            }
          else
            axis += (has(fan.film, D) ? 1. : -1.) * unit(middle);
        }
      if (count != std::array<int, 3>{{1, 1, 1}} || axis.norm() == 0)
        return pop;
      axis = unit(axis);
      // Corners across the D-E axis; 2 / sqrt(3) makes the new film's
      // sides as long as the edge form's border.
      for (auto &t : towards)
        t = 2 / std::sqrt(3.) * unit(t - (t * axis) * axis);
      for (const FilmFan &fan : fans)
        if (copy_of_pair(fan.film[0], fan.film[1]) < 0)
          {
            // X|D or X|E: from the border towards Y (copy of X, Y) to
            // the one towards Z.
            const int X = has(fan.film, D) ? (fan.film[0] == D ? fan.film[1] : fan.film[0])
                                           : (fan.film[0] == E ? fan.film[1] : fan.film[0]);
            const int a = copy_of_pair(X, fan.ends[0]), b = copy_of_pair(X, fan.ends[1]);
            if (a < 0 || b < 0 || a == b)
              return pop;
            cut_fan(mesh, v, star, fan, a, b, unit(towards[a] - towards[b]), pop);
          }
      if (pop.cuts.size() != 6)
        return pop;
      pop.offset.assign(towards.begin(), towards.end());
      // (none where D and E are one region touching itself: it opens up)
      if (label[D] != label[E])
        pop.new_film = {{label[D], label[E]}};
      rate_of(mesh, v, star, pop);
      return pop;
    }

    /// A wedge of one region R reaching in to v between two films, along
    /// two borders of the same three regions (a cone bounded by only two
    /// fans: no Plateau point has one; where T1s brought three wedges of
    /// the outside air together between two bubbles on 10bubbles.obj, or one
    /// into a junction point), retracts from v: its two films go to a copy
    /// of v moved into the wedge, and the film P|Q across its mouth closes
    /// over v with a new triangle at each of the two borders.
    VertexPop retraction(const LocalMesh &mesh, unsigned int v, const std::vector<unsigned int> &star,
                         const std::vector<FilmFan> &fans)
    {
      const auto ends = [](const FilmFan &fan) { return std::minmax(fan.path.front(), fan.path.back()); };
      for (unsigned int f = 0; f < fans.size(); ++f)
        for (unsigned int g = f + 1; g < fans.size(); ++g)
          {
            if (ends(fans[f]) != ends(fans[g]) || fans[f].path.front() == fans[f].path.back())
              continue;
            int R = -1;
            for (const int c : fans[f].film)
              if (has(fans[g].film, c))
                R = c;
            if (R < 0 || std::count_if(fans.begin(), fans.end(), [&](const FilmFan &h) { return has(h.film, R); }) != 2)
              continue;
            VertexPop pop;
            pop.side.assign(star.size(), 0);
            for (const unsigned int k : {f, g})
              for (const unsigned int t : fans[k].triangle)
                pop.side[position(star, t)] = 1;
            const unsigned int w1 = fans[f].path.front(), w2 = fans[f].path.back();
            const Tangent      out = unit(unit(mesh.x[w1] - mesh.x[v]) + unit(mesh.x[w2] - mesh.x[v]));
            if (out.norm() == 0)
              continue;
            // The film across the mouth: the third fan at each border.
            std::vector<unsigned int> mouth;
            for (const unsigned int w : {w1, w2})
              for (unsigned int h = 0; h < fans.size(); ++h)
                if (h != f && h != g && (fans[h].path.front() == w || fans[h].path.back() == w))
                  {
                    mouth.push_back(h);
                    const unsigned int reference =
                      fans[h].path.front() == w ? fans[h].triangle.front() : fans[h].triangle.back();
                    pop.cuts.push_back({w, reference, {{0, 1}}});
                  }
            if (mouth.size() != 2 || mouth[0] == mouth[1])
              continue;
            unsigned int borders = 0;
            for (const unsigned int w : mesh.neighbours(v))
              borders += mesh.edge_triangles(v, w).size() >= 3;
            pop.offset  = {Tangent(), out};
            pop.borders = {borders - 2, 2};
            rate_of(mesh, v, star, pop);
            return pop;
          }
      return VertexPop();
    }

    bool apply(LocalMesh &mesh, unsigned int v, const std::vector<unsigned int> &star, const VertexPop &pop,
               double separation)
    {
      std::vector<unsigned int> copy{v};
      for (unsigned int c = 1; c < pop.offset.size(); ++c)
        copy.push_back(mesh.add_vertex(mesh.x[v] + separation * pop.offset[c], v, LocalMesh::junction));
      mesh.x[v] += separation * pop.offset[0];
      for (unsigned int i = 0; i < star.size(); ++i)
        if (pop.side[i] > 0)
          {
            auto t = mesh.triangles[star[i]];
            std::replace(t.begin(), t.end(), v, copy[pop.side[i]]);
            mesh.set_triangle(star[i], t);
          }
      for (const auto &cut : pop.cuts)
        {
          // The new triangle runs along the edge it shares with its
          // reference the other way round (one orientation in a film);
          // its third vertex is the copy on the cut's other side.
          const auto        &tri  = mesh.triangles[cut.reference];
          const unsigned int at   = std::find(tri.begin(), tri.end(), cut.apex) - tri.begin();
          const bool         first = std::find(tri.begin(), tri.end(), copy[cut.copies[0]]) != tri.end();
          const unsigned int mine  = copy[cut.copies[first ? 0 : 1]];
          const unsigned int other = copy[cut.copies[first ? 1 : 0]];
          const bool                        apex_first = tri[(at + 1) % 3] == mine;
          const std::array<unsigned int, 3> t = apex_first ? std::array<unsigned int, 3>{{mine, cut.apex, other}}
                                                           : std::array<unsigned int, 3>{{cut.apex, mine, other}};
          mesh.add_triangle(t, mesh.regions[cut.reference], mesh.velocity[cut.reference]);
        }
      if (pop.new_film[0] >= 0)
        mesh.label_new_triangle(mesh.add_triangle({{copy[0], copy[1], copy[2]}}, pop.new_film, Tangent()),
                                pop.new_film);
      for (const unsigned int u : copy)
        mesh.moved(u);
      // Each copy is Plateau's point: four borders of three films; and
      // every edge about them agrees on its regions.
      for (unsigned int c = 0; c < copy.size(); ++c)
        {
          const unsigned int u       = copy[c];
          unsigned int       borders = 0;
          for (const unsigned int w : mesh.neighbours(u))
            {
              const unsigned int films = mesh.edge_triangles(u, w).size();
              if (films > 3 || films < 2)
                return false;
              borders += films == 3;
              if (!mesh.regions_agree(u, w))
                return false;
            }
          // (two where the triangle form opened one region into itself:
          // the copies are then points of ordinary borders)
          const bool opened = pop.offset.size() == 3 && pop.new_film[0] < 0;
          if (borders != (!pop.borders.empty() ? pop.borders[c] : opened ? 2u : 4u))
            return false;
          if (!mesh.star_clear(u))
            return false;
        }
      return true;
    }
  } // namespace

  unsigned int pop_junction_points(LocalMesh &mesh, double separation, const std::vector<VanishedBorder> &vanished,
                                   double radius)
  {
    unsigned int popped = 0;
    for (unsigned int v = 0; v < mesh.n_vertices(); ++v)
      {
        if (!mesh.vertex_alive(v) || mesh.kind[v] != LocalMesh::junction)
          continue;
        const std::vector<unsigned int> star  = mesh.triangles_at(v);
        const Cones                     cones = cones_at(mesh, v, star);
        std::vector<FilmFan>            fans;
        if (!fans_at(mesh, v, star, cones, fans))
          continue;
        if (const VertexPop wedge = retraction(mesh, v, star, fans); wedge.rate < 0)
          {
            for (const double fraction : {1., 0.3, 0.1, 0.03})
              {
                LocalMesh trial = mesh;
                if (apply(trial, v, star, wedge, fraction * separation))
                  {
                    mesh = std::move(trial);
                    mesh.classify();
                    ++popped;
                    --v; // v again: another wedge may reach it
                    break;
                  }
              }
            continue;
          }
        // Four borders and four regions is Plateau's point; five cones
        // pull apart into two such points on a new border of three films.
        if (cones.label.size() != 5)
          continue;
        // The one pair of cones that does not touch there.
        int          D = -1, E = -1;
        unsigned int apart_pairs = 0;
        for (int i = 0; i < 5; ++i)
          for (int j = i + 1; j < 5; ++j)
            if (std::none_of(fans.begin(), fans.end(), [&](const FilmFan &f) { return has(f.film, i) && has(f.film, j); }))
              {
                D = i;
                E = j;
                ++apart_pairs;
              }
        if (apart_pairs != 1)
          continue;
        const std::array<int, 2> DE{{std::min(cones.label[D], cones.label[E]), std::max(cones.label[D], cones.label[E])}};
        const bool came_together = std::any_of(vanished.begin(), vanished.end(), [&](const VanishedBorder &b) {
          return b.regions == DE && b.at.distance(mesh.x[v]) < radius;
        });
        const VertexPop apart = came_together ? VertexPop() : edge_form(mesh, v, star, fans, D, E);
        const VertexPop touch = triangle_form(mesh, v, star, fans, D, E, cones.label);
        const VertexPop &best = touch.rate < apart.rate ? touch : apart;
        if (!(best.rate < 0))
          continue;
        for (const double fraction : {1., 0.3, 0.1, 0.03})
          {
            LocalMesh trial = mesh;
            if (apply(trial, v, star, best, fraction * separation))
              {
                mesh = std::move(trial);
                ++popped;
                break;
              }
          }
      }
    if (popped > 0)
      mesh.classify();
    return popped;
  }
} // namespace lamella
