#include <deal.II/base/exceptions.h>

#include <lamella/physics/surface_motion.h>
#include <lamella/remesh/intersections.h>
#include <lamella/remesh/local_mesh.h>

#include <algorithm>
#include <set>
#include <cmath>
#include <map>
#include <tuple>

namespace lamella
{
  LocalMesh::LocalMesh(const FilmState &state)
    : triangles(state.mesh.triangles)
    , x(state.mesh.vertices)
    , normal_velocity(state.normal_velocity)
    , velocity(state.velocity)
    , wire_edges(state.mesh.wire_edges)
    , default_wire_id(state.mesh.default_wire_id)
    , labelled(state.mesh.labelled())
    , triangle_alive(state.mesh.n_triangles(), 1)
    , star(state.mesh.n_vertices())
  {
    const unsigned int n = x.size();
    regions = labelled ? state.mesh.regions : std::vector<std::array<int, 2>>(triangles.size(), {{0, 0}});
    const auto copy = [&](const Vector &field) { vertex_fields.emplace_back(field.begin(), field.end()); };
    copy(state.thickness);
    copy(state.thickness_rate);
    if (state.pressure.size() == n)
      copy(state.pressure);
    for (unsigned int t = 0; t < triangles.size(); ++t)
      for (const unsigned int v : triangles[t])
        star[v].push_back(t);
    origin.resize(n);
    for (unsigned int i = 0; i < n; ++i)
      origin[i] = i;
    classify();
  }

  void LocalMesh::check_clearance()
  {
    clearance = true;
    double sum = 0;
    for (const auto &t : triangles)
      sum += x[t[0]].distance(x[t[1]]);
    cell = triangles.empty() ? 1 : std::max(sum / triangles.size(), 1e-300);
    std::size_t buckets = 1024;
    while (buckets < 8 * triangles.size())
      buckets *= 2;
    grid_head.assign(buckets, dealii::numbers::invalid_unsigned_int);
    grid_entry.clear();
    grid_entry.reserve(4 * buckets);
    for (unsigned int t = 0; t < triangles.size(); ++t)
      if (triangle_alive[t])
        enter_grid(t);
  }

  namespace
  {
    std::array<std::int64_t, 6> cell_range(const std::array<dealii::Point<3>, 3> &p, double cell)
    {
      std::array<std::int64_t, 6> r;
      for (unsigned int d = 0; d < 3; ++d)
        {
          const double lo = std::min({p[0][d], p[1][d], p[2][d]}), hi = std::max({p[0][d], p[1][d], p[2][d]});
          r[d]     = static_cast<std::int64_t>(std::floor(lo / cell));
          r[d + 3] = static_cast<std::int64_t>(std::floor(hi / cell));
        }
      return r;
    }

    std::uint64_t cell_key(std::int64_t i, std::int64_t j, std::int64_t k)
    {
      return (std::uint64_t(i) * 73856093u) ^ (std::uint64_t(j) * 19349663u) ^ (std::uint64_t(k) * 83492791u);
    }
  } // namespace

  void LocalMesh::enter_grid(unsigned int t)
  {
    if (!clearance)
      return;
    const auto &v = triangles[t];
    const auto  r = cell_range({{x[v[0]], x[v[1]], x[v[2]]}}, cell);
    for (auto i = r[0]; i <= r[3]; ++i)
      for (auto j = r[1]; j <= r[4]; ++j)
        for (auto k = r[2]; k <= r[5]; ++k)
          {
            unsigned int &head = grid_head[cell_key(i, j, k) & (grid_head.size() - 1)];
            grid_entry.push_back({{t, head}});
            head = grid_entry.size() - 1;
          }
  }

  bool LocalMesh::triangle_clear(unsigned int t) const
  {
    if (!clearance)
      return true;
    const auto                         &v = triangles[t];
    const std::array<dealii::Point<3>, 3> p = {{x[v[0]], x[v[1]], x[v[2]]}};
    const auto                          r = cell_range(p, cell);
    // Each candidate once: stamped with this query's number (no sort).
    if (stamp.size() < triangles.size())
      stamp.resize(triangles.size(), 0);
    ++query;
    std::vector<unsigned int> &seen = candidates;
    seen.clear();
    for (auto i = r[0]; i <= r[3]; ++i)
      for (auto j = r[1]; j <= r[4]; ++j)
        for (auto k = r[2]; k <= r[5]; ++k)
          for (unsigned int e = grid_head[cell_key(i, j, k) & (grid_head.size() - 1)];
               e != dealii::numbers::invalid_unsigned_int; e = grid_entry[e][1])
            if (const unsigned int s = grid_entry[e][0]; stamp[s] != query)
              {
                stamp[s] = query;
                seen.push_back(s);
              }
    for (const unsigned int s : seen)
      {
        if (s == t || !triangle_alive[s])
          continue;
        const auto                         &w = triangles[s];
        const std::array<dealii::Point<3>, 3> q = {{x[w[0]], x[w[1]], x[w[2]]}};
        // Boxes first (the grid's entries may be stale or only near).
        bool apart = false;
        for (unsigned int d = 0; d < 3 && !apart; ++d)
          apart = std::max({q[0][d], q[1][d], q[2][d]}) < std::min({p[0][d], p[1][d], p[2][d]}) ||
                  std::min({q[0][d], q[1][d], q[2][d]}) > std::max({p[0][d], p[1][d], p[2][d]});
        if (!apart && triangles_meet(v, p, w, q))
          return false;
      }
    return true;
  }

  void LocalMesh::moved(unsigned int v)
  {
    for (const unsigned int t : star[v])
      enter_grid(t);
  }

  bool LocalMesh::star_clear(unsigned int v) const
  {
    for (const unsigned int t : star[v])
      if (!triangle_clear(t))
        return false;
    return true;
  }

  void LocalMesh::classify()
  {
    std::vector<std::array<unsigned int, 2>> edges;
    for (unsigned int t = 0; t < triangles.size(); ++t)
      if (triangle_alive[t])
        for (unsigned int k = 0; k < 3; ++k)
          {
            const unsigned int a = triangles[t][k], b = triangles[t][(k + 1) % 3];
            edges.push_back({{std::min(a, b), std::max(a, b)}});
          }
    std::sort(edges.begin(), edges.end());
    std::vector<std::pair<std::array<unsigned int, 2>, unsigned int>> valence;
    for (unsigned int i = 0; i < edges.size();)
      {
        unsigned int j = i;
        while (j < edges.size() && edges[j] == edges[i])
          ++j;
        valence.emplace_back(edges[i], j - i);
        i = j;
      }
    std::vector<unsigned int> borders(x.size(), 0), wires(x.size(), 0);
    // A border vertex sits between two border edges of one valence (the same
    // films); anything else where borders meet or end is a junction point.
    std::vector<unsigned int> first_valence(x.size(), 0);
    std::vector<char>         mixed(x.size(), 0);
    for (const auto &[edge, count] : valence)
      for (const unsigned int v : edge)
        if (count == 1)
          ++wires[v];
        else if (count >= 3)
          {
            ++borders[v];
            if (first_valence[v] == 0)
              first_valence[v] = count;
            else if (first_valence[v] != count)
              mixed[v] = 1;
          }
    kind.assign(x.size(), film);
    for (unsigned int v = 0; v < x.size(); ++v)
      kind[v] = wires[v] > 0                     ? wire
                : borders[v] == 0                ? film
                : borders[v] == 2 && !mixed[v]   ? border
                                                 : junction;
  }

  std::vector<unsigned int> LocalMesh::edge_triangles(unsigned int a, unsigned int b) const
  {
    std::vector<unsigned int> out;
    for (const unsigned int t : star[a])
      if (triangles[t][0] == b || triangles[t][1] == b || triangles[t][2] == b)
        out.push_back(t);
    return out;
  }

  std::vector<unsigned int> LocalMesh::fan_at(unsigned int v, unsigned int seed) const
  {
    std::vector<unsigned int> fan{seed}, todo{seed};
    while (!todo.empty())
      {
        const unsigned int t = todo.back();
        todo.pop_back();
        for (const unsigned int w : triangles[t])
          if (const auto across = edge_triangles(v, w); w != v && across.size() == 2)
            for (const unsigned int s : across)
              if (std::find(fan.begin(), fan.end(), s) == fan.end())
                {
                  fan.push_back(s);
                  todo.push_back(s);
                }
      }
    return fan;
  }

  void LocalMesh::label_new_triangle(unsigned int t, const std::array<int, 2> &film)
  {
    for (unsigned int k = 0; k < 3; ++k)
      {
        const unsigned int a = triangles[t][k], b = triangles[t][(k + 1) % 3];
        const auto         on_edge = edge_triangles(a, b);
        // A border edge: its other triangles are the old films (the
        // strip's own edges carry no labels yet).
        if (on_edge.size() < 3)
          continue;
        Tangent e = x[b] - x[a];
        e /= e.norm();
        Tangent reference = x[third(t, a, b)] - x[a];
        reference -= (reference * e) * e;
        reference /= reference.norm();
        bool         t_ccw = false, n_ccw = false;
        angle_about(t, a, b, e, reference, t_ccw);
        unsigned int next = t;
        double       best = 4 * M_PI;
        for (const unsigned int s : on_edge)
          if (s != t)
            {
              bool         ccw   = false;
              const double angle = angle_about(s, a, b, e, reference, ccw);
              if (angle < best)
                {
                  best  = angle;
                  next  = s;
                  n_ccw = ccw;
                }
            }
        // The next triangle's clockwise side faces t.
        const int between = regions[next][n_ccw ? 0 : 1];
        const int other   = between == film[0] ? film[1] : film[0];
        regions[t]          = t_ccw ? std::array<int, 2>{{other, between}} : std::array<int, 2>{{between, other}};
        return;
      }
  }

  unsigned int LocalMesh::lowest_triangle_on(unsigned int a, unsigned int b) const
  {
    unsigned int lowest = dealii::numbers::invalid_unsigned_int;
    for (const unsigned int t : star[a])
      if (t < lowest && (triangles[t][0] == b || triangles[t][1] == b || triangles[t][2] == b))
        lowest = t;
    return lowest;
  }

  std::vector<unsigned int> LocalMesh::neighbours(unsigned int a) const
  {
    std::vector<unsigned int> out;
    for (const unsigned int t : star[a])
      for (const unsigned int v : triangles[t])
        if (v != a)
          out.push_back(v);
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  }

  double LocalMesh::quality(unsigned int t) const
  {
    const auto &v = triangles[t];
    return shape_quality(x[v[0]], x[v[1]], x[v[2]]);
  }

  Tangent LocalMesh::normal(unsigned int t) const
  {
    const auto &v = triangles[t];
    Tangent     n = dealii::cross_product_3d(x[v[1]] - x[v[0]], x[v[2]] - x[v[0]]);
    const double length = n.norm();
    return length > 0 ? n / length : n;
  }

  unsigned int LocalMesh::third(unsigned int t, unsigned int a, unsigned int b) const
  {
    for (const unsigned int v : triangles[t])
      if (v != a && v != b)
        return v;
    return a;
  }

  double LocalMesh::angle_about(unsigned int t, unsigned int a, unsigned int b, const Tangent &e,
                                const Tangent &reference, bool &normal_ccw) const
  {
    Tangent r = x[third(t, a, b)] - x[a];
    r -= (r * e) * e;
    normal_ccw         = normal(t) * dealii::cross_product_3d(e, r) > 0;
    const double angle = std::atan2(dealii::cross_product_3d(reference, r) * e, reference * r);
    return angle < 0 ? angle + 2 * M_PI : angle;
  }

  bool LocalMesh::regions_agree(unsigned int a, unsigned int b) const
  {
    const auto on_edge = edge_triangles(a, b);
    if (on_edge.size() < 2 || !labelled)
      return true;
    Tangent e = x[b] - x[a];
    e /= e.norm();
    Tangent reference = x[third(on_edge[0], a, b)] - x[a];
    reference -= (reference * e) * e;
    reference /= reference.norm();
    // (angle, region on the counter-clockwise side, on the clockwise side)
    std::vector<std::tuple<double, int, int>> order;
    for (const unsigned int t : on_edge)
      {
        bool         ccw   = false;
        const double angle = angle_about(t, a, b, e, reference, ccw);
        order.emplace_back(angle, regions[t][ccw ? 1 : 0], regions[t][ccw ? 0 : 1]);
      }
    std::sort(order.begin(), order.end());
    for (unsigned int k = 0; k < order.size(); ++k)
      if (std::get<1>(order[k]) != std::get<2>(order[(k + 1) % order.size()]))
        return false;
    return true;
  }

  double LocalMesh::worst_quality_at(unsigned int v) const
  {
    double worst = 1;
    for (const unsigned int t : star[v])
      worst = std::min(worst, quality(t));
    return worst;
  }

  bool LocalMesh::star_agrees(unsigned int v, bool borders_only) const
  {
    for (const unsigned int t : star[v])
      for (unsigned int k = 0; k < 3; ++k)
        {
          const unsigned int a = triangles[t][k], b = triangles[t][(k + 1) % 3];
          if (borders_only && (kind[a] == film || kind[b] == film))
            continue;
          if (!regions_agree(a, b))
            return false;
        }
    return true;
  }

  unsigned int LocalMesh::add_vertex(const dealii::Point<3> &p, unsigned int like, Kind k)
  {
    x.push_back(p);
    kind.push_back(k);
    star.emplace_back();
    origin.push_back(origin[like]);
    for (auto &field : vertex_fields)
      field.push_back(field[like]);
    if (!normal_velocity.empty())
      normal_velocity.push_back(normal_velocity[like]);
    return x.size() - 1;
  }

  unsigned int LocalMesh::add_triangle(const std::array<unsigned int, 3> &v, const std::array<int, 2> &r,
                                       const Tangent &u)
  {
    const unsigned int t = triangles.size();
    triangles.push_back(v);
    regions.push_back(r);
    velocity.push_back(u);
    triangle_alive.push_back(1);
    for (const unsigned int i : v)
      star[i].push_back(t);
    enter_grid(t);
    return t;
  }

  void LocalMesh::set_triangle(unsigned int t, const std::array<unsigned int, 3> &v)
  {
    for (const unsigned int i : triangles[t])
      star[i].erase(std::find(star[i].begin(), star[i].end(), t));
    triangles[t] = v;
    for (const unsigned int i : v)
      star[i].push_back(t);
    enter_grid(t);
  }

  void LocalMesh::remove_triangle(unsigned int t)
  {
    for (const unsigned int i : triangles[t])
      star[i].erase(std::find(star[i].begin(), star[i].end(), t));
    triangle_alive[t] = 0;
  }

  dealii::Point<3> LocalMesh::wire_middle(unsigned int a, unsigned int b) const
  {
    // The wire's curve through a, b and the next wire vertex beyond either
    // end (where the wire turns by less than 30 degrees there: a sharper
    // turn is a corner, where its curve ends), taken as the circle through
    // the three: the middle of its arc between a and b. A ring stays a
    // circle to round-off; a straight wire, or an edge between corners,
    // gets the edge's middle, on the input polyline.
    const dealii::Point<3> middle(0.5 * (x[a] + x[b]));
    for (const unsigned int v : {a, b})
      {
        std::vector<unsigned int> next;
        for (const unsigned int w : neighbours(v))
          if (w != a && w != b && edge_triangles(v, w).size() == 1)
            next.push_back(w);
        if (next.size() != 1)
          continue; // a wire's end, or where wires meet
        const unsigned int other = v == a ? b : a;
        const Tangent      in = x[v] - x[next[0]], out = x[other] - x[v];
        if (in * out < std::cos(M_PI / 6) * in.norm() * out.norm())
          continue; // a corner of the wire: its curve ends there
        const Tangent u = x[a] - x[next[0]], w = x[b] - x[next[0]];
        const Tangent n = dealii::cross_product_3d(u, w);
        if (n.norm() <= 1e-9 * u.norm() * w.norm())
          return middle;
        // Circumcentre of (next, a, b).
        const Tangent c = (u.norm_square() * dealii::cross_product_3d(w, n) + w.norm_square() * dealii::cross_product_3d(n, u)) /
                          (2 * n.norm_square());
        const dealii::Point<3> centre = x[next[0]] + c;
        Tangent                r      = middle - centre;
        return centre + (c.norm() / r.norm()) * r;
      }
    return middle;
  }

  unsigned int LocalMesh::split(unsigned int a, unsigned int b)
  {
    const auto on_edge = edge_triangles(a, b);
    if (on_edge.empty())
      return dealii::numbers::invalid_unsigned_int;
    dealii::Point<3> at(0.5 * (x[a] + x[b]));
    unsigned int     listed = dealii::numbers::invalid_unsigned_int; // its entry in wire_edges
    if (on_edge.size() == 1)
      {
        for (unsigned int w = 0; w < wire_edges.size() && listed == dealii::numbers::invalid_unsigned_int; ++w)
          if (std::minmax(wire_edges[w].vertices[0], wire_edges[w].vertices[1]) == std::minmax(a, b))
            listed = w;
        const auto id = listed == dealii::numbers::invalid_unsigned_int ? default_wire_id : wire_edges[listed].id;
        std::optional<dealii::Point<3>> on_curve;
        if (curves != nullptr)
          on_curve = curves->middle(id, x[a], x[b]);
        if (on_curve)
          at = *on_curve;
        else if (!wires_on_polyline)
          at = wire_middle(a, b);
      }
    const unsigned int m = add_vertex(at, a, on_edge.size() == 1 ? wire : on_edge.size() == 2 ? film : border);
    if (listed != dealii::numbers::invalid_unsigned_int)
      {
        // Both halves on the same wire (an unlisted edge keeps the default id).
        const auto id              = wire_edges[listed].id;
        wire_edges[listed].vertices = {{a, m}};
        wire_edges.push_back({{{m, b}}, id});
      }
    // The middle of the edge: the old P1 field's value there.
    for (auto &field : vertex_fields)
      field[m] = 0.5 * (field[a] + field[b]);
    if (!normal_velocity.empty())
      normal_velocity[m] = 0.5 * (normal_velocity[a] + normal_velocity[b]);
    for (const unsigned int t : on_edge)
      {
        // (.., a, .., b, ..) in either order: the half at a keeps t, the
        // half at b is new; both keep t's orientation, labels and velocity.
        std::array<unsigned int, 3> near_a = triangles[t], near_b = triangles[t];
        for (unsigned int k = 0; k < 3; ++k)
          {
            if (near_a[k] == b)
              near_a[k] = m;
            if (near_b[k] == a)
              near_b[k] = m;
          }
        set_triangle(t, near_a);
        add_triangle(near_b, regions[t], velocity[t]);
      }
    return m;
  }

  bool LocalMesh::film_corner_on(unsigned int a, unsigned int b) const
  {
    for (const unsigned int t : edge_triangles(a, b))
      if (const unsigned int c = third(t, a, b); edge_triangles(a, c).size() != 2 && edge_triangles(b, c).size() != 2)
        return true;
    return false;
  }

  bool LocalMesh::can_collapse(unsigned int a, unsigned int b, const dealii::Point<3> &p, double min_quality,
                               double max_length, bool zip) const
  {
    const auto on_edge = edge_triangles(a, b);
    if (on_edge.size() < 2)
      return false;
    // Which vertex may go where: a film vertex anywhere in its film; a
    // border vertex only along its border (the films on it go together)
    // into a border or junction vertex. Junctions and wires never go,
    // except in a zip (T1): two vertices of a film's borders, joined
    // across it.
    if (zip)
      {
        // Across a film (two of its border vertices), or along a Plateau
        // border between two junction points (a border that vanishes).
        const bool across = on_edge.size() == 2 && kind[a] != film && kind[b] != film;
        const bool along  = on_edge.size() >= 3 && kind[a] != film && kind[b] != film &&
                           ((kind[a] == junction && kind[b] == junction) || film_corner_on(a, b));
        if (!(across || along) || kind[a] == wire || kind[b] == wire)
          return false;
      }
    else if (kind[a] == film)
      {
        if (on_edge.size() != 2)
          return false;
      }
    else if (kind[a] == border)
      {
        if (on_edge.size() < 3 || (kind[b] != border && kind[b] != junction))
          return false;
      }
    else
      return false;
    // Link condition: the vertices joined to both a and b are exactly the
    // third vertices of the triangles on the edge (else the collapse pinches
    // the surface or merges two films).
    std::vector<unsigned int> apex;
    for (const unsigned int t : on_edge)
      apex.push_back(third(t, a, b));
    std::sort(apex.begin(), apex.end());
    if (std::adjacent_find(apex.begin(), apex.end()) != apex.end())
      return false;
    const auto na = neighbours(a), nb = neighbours(b);
    std::vector<unsigned int> common;
    std::set_intersection(na.begin(), na.end(), nb.begin(), nb.end(), std::back_inserter(common));
    if (common != apex)
      return false;
    // A border edge whose ends are both on borders to one apex closes a
    // loop of three borders (the opening a T1 left where a region met
    // itself): collapsed, two borders would lie on one edge.
    if (!zip && on_edge.size() >= 3)
      for (const unsigned int c : apex)
        if (edge_triangles(a, c).size() >= 3 && edge_triangles(b, c).size() >= 3)
          return false;
    // A triangle on the edge whose other two edges are both Plateau borders
    // (or wires) is a whole film corner: removing it would end a film
    // (a zip does so on purpose: the two borders become one).
    for (const unsigned int t : on_edge)
      {
        if (zip)
          break;
        const unsigned int c = third(t, a, b);
        if (edge_triangles(a, c).size() != 2 && edge_triangles(b, c).size() != 2)
          return false;
      }
    // The triangles that stay: no fold, no sliver worse than before, no
    // overlong edge, no duplicate.
    std::vector<std::array<unsigned int, 3>> made;
    for (const unsigned int v : {a, b})
      for (const unsigned int t : star[v])
        {
          if (std::find(on_edge.begin(), on_edge.end(), t) != on_edge.end())
            continue;
          std::array<dealii::Point<3>, 3> after;
          std::array<unsigned int, 3>     ids = triangles[t];
          for (unsigned int k = 0; k < 3; ++k)
            {
              if (ids[k] == a)
                ids[k] = b;
              after[k] = ids[k] == b ? p : x[ids[k]];
            }
          const Tangent n_after = dealii::cross_product_3d(after[1] - after[0], after[2] - after[0]);
          if (!(n_after * normal(t) > 0.5 * n_after.norm()))
            return false;
          const double q = shape_quality(after[0], after[1], after[2]);
          if (q < min_quality && q < quality(t))
            return false;
          for (unsigned int k = 0; k < 3; ++k)
            if (ids[k] == b && (after[(k + 1) % 3].distance(p) > max_length || after[(k + 2) % 3].distance(p) > max_length))
              return false;
          std::sort(ids.begin(), ids.end());
          made.push_back(ids);
        }
    std::sort(made.begin(), made.end());
    return std::adjacent_find(made.begin(), made.end()) == made.end();
  }

  bool LocalMesh::collapse(unsigned int a, unsigned int b, double min_quality, double max_length)
  {
    // Two film vertices meet half way, and two border vertices along their
    // border; otherwise b, the more constrained, stays where it is.
    return merge(a, b, kind[a] == kind[b], min_quality, max_length, false);
  }

  bool LocalMesh::zip(unsigned int a, unsigned int b, double min_quality, double max_length)
  {
    // Two border vertices across their film meet half way; a junction stays.
    if (kind[a] == junction && kind[b] != junction)
      std::swap(a, b);
    if (!merge(a, b, kind[a] == kind[b], min_quality, max_length, true))
      return false;
    classify_vertex(b);
    for (const unsigned int w : neighbours(b))
      classify_vertex(w);
    return true;
  }

  bool LocalMesh::can_zip(unsigned int a, unsigned int b, double min_quality, double max_length) const
  {
    if (kind[a] == junction && kind[b] != junction)
      std::swap(a, b);
    const bool             middle = kind[a] == kind[b];
    const dealii::Point<3> p      = middle ? dealii::Point<3>(0.5 * (x[a] + x[b])) : x[b];
    return can_collapse(a, b, p, min_quality, max_length, true);
  }

  void LocalMesh::classify_vertex(unsigned int v)
  {
    if (kind[v] == wire)
      return;
    unsigned int borders = 0, first = 0;
    bool         mixed   = false;
    for (const unsigned int w : neighbours(v))
      if (const unsigned int n = edge_triangles(v, w).size(); n >= 3)
        {
          ++borders;
          mixed = mixed || (first != 0 && n != first);
          first = n;
        }
    kind[v] = borders == 0 ? film : borders == 2 && !mixed ? border : junction;
  }

  bool LocalMesh::merge(unsigned int a, unsigned int b, bool middle, double min_quality, double max_length, bool zip)
  {
    const dealii::Point<3> p = middle ? dealii::Point<3>(0.5 * (x[a] + x[b])) : x[b];
    if (!can_collapse(a, b, p, min_quality, max_length, zip))
      return false;
    // What an undo needs.
    const auto             removed = edge_triangles(a, b);
    const dealii::Point<3> x_b     = x[b];
    std::vector<double>    fields_b;
    for (const auto &field : vertex_fields)
      fields_b.push_back(field[b]);
    const Tangent v_b = normal_velocity.empty() ? Tangent() : normal_velocity[b];
    const auto borders_at = [&](unsigned int v) {
      unsigned int n = 0;
      for (const unsigned int w : neighbours(v))
        n += edge_triangles(v, w).size() >= 3;
      return n;
    };
    // (a film vertex's edges have two films: merged, no edge at b gains one)
    const bool         check_borders  = !zip && kind[a] != film;
    const unsigned int borders_before = check_borders ? std::max(borders_at(a), borders_at(b)) : 0;

    if (middle)
      {
        for (auto &field : vertex_fields)
          field[b] = 0.5 * (field[a] + field[b]);
        if (!normal_velocity.empty())
          normal_velocity[b] = 0.5 * (normal_velocity[a] + normal_velocity[b]);
      }
    x[b] = p;
    for (const unsigned int t : removed)
      remove_triangle(t);
    const auto moved = std::vector<unsigned int>(star[a]);
    for (const unsigned int t : moved)
      {
        auto v = triangles[t];
        std::replace(v.begin(), v.end(), a, b);
        set_triangle(t, v);
      }
    this->moved(b);
    // An ordinary collapse never makes borders meet (two points of one
    // border joined across a T1's opening would make its five cones again).
    if (star_agrees(b) && star_clear(b) && (!check_borders || borders_at(b) <= borders_before))
      return true;
    // The films around b no longer agree on their regions (one moved past
    // another at a border): undone.
    for (const unsigned int t : moved)
      {
        auto v = triangles[t];
        std::replace(v.begin(), v.end(), b, a);
        set_triangle(t, v);
      }
    for (const unsigned int t : removed)
      {
        triangle_alive[t] = 1;
        for (const unsigned int i : triangles[t])
          star[i].push_back(t);
      }
    x[b] = x_b;
    for (unsigned int f = 0; f < vertex_fields.size(); ++f)
      vertex_fields[f][b] = fields_b[f];
    if (!normal_velocity.empty())
      normal_velocity[b] = v_b;
    return false;
  }

  bool LocalMesh::close_pocket(const std::vector<unsigned int> &shell)
  {
    const auto sort_unique = [](std::vector<unsigned int> &v) {
      std::sort(v.begin(), v.end());
      v.erase(std::unique(v.begin(), v.end()), v.end());
    };
    std::vector<unsigned int> corners;
    for (const unsigned int t : shell)
      corners.insert(corners.end(), triangles[t].begin(), triangles[t].end());
    sort_unique(corners);
    for (const unsigned int v : corners)
      if (kind[v] == wire)
        return false;
    // Undone as a whole: pockets are rare, a copy is cheap beside a remesh.
    const LocalMesh before(*this);
    const unsigned int k = corners.front();
    dealii::Point<3>   middle;
    for (const unsigned int v : corners)
      middle += x[v] / double(corners.size());
    // The fields at the point: the mean of the corners' samples (the
    // caller puts back the liquid the shell's triangles took with them).
    for (auto &field : vertex_fields)
      {
        double sum = 0;
        for (const unsigned int v : corners)
          sum += field[v];
        field[k] = sum / corners.size();
      }
    if (!normal_velocity.empty())
      {
        Tangent sum;
        for (const unsigned int v : corners)
          sum += normal_velocity[v];
        normal_velocity[k] = sum / double(corners.size());
      }
    x[k] = middle;
    for (const unsigned int t : shell)
      remove_triangle(t);
    // Every other triangle at a corner is re-pointed to k; one with two
    // corners (on an edge between them) degenerates and goes.
    std::vector<unsigned int> at_corners;
    for (const unsigned int v : corners)
      at_corners.insert(at_corners.end(), star[v].begin(), star[v].end());
    sort_unique(at_corners);
    for (const unsigned int t : at_corners)
      {
        auto         v     = triangles[t];
        unsigned int count = 0;
        for (auto &i : v)
          if (std::binary_search(corners.begin(), corners.end(), i))
            {
              i = k;
              ++count;
            }
        if (count > 1)
          remove_triangle(t);
        else
          set_triangle(t, v);
      }
    classify();
    moved(k);
    // No two triangles on the same three vertices, the films agree about
    // the point, nothing intersects.
    bool valid = kind[k] == junction && star_agrees(k) && star_clear(k);
    for (unsigned int i = 0; valid && i < star[k].size(); ++i)
      for (unsigned int j = i + 1; valid && j < star[k].size(); ++j)
        {
          auto a = triangles[star[k][i]], b = triangles[star[k][j]];
          std::sort(a.begin(), a.end());
          std::sort(b.begin(), b.end());
          valid = a != b;
        }
    if (!valid)
      *this = before;
    return valid;
  }

  bool LocalMesh::pinch(unsigned int a, unsigned int b, unsigned int c)
  {
    // a, b, c: border vertices joined pairwise by film edges of three
    // films that all bound one region R (R's cross-section there), not a
    // triangle of the mesh. Each chord has exactly its film's two
    // triangles; the six are R's corner about the three chords.
    const std::array<unsigned int, 3> corner{{a, b, c}};
    std::vector<unsigned int>         removed;
    std::set<int>                     shared;
    for (unsigned int k = 0; k < 3; ++k)
      {
        const unsigned int p = corner[k], q = corner[(k + 1) % 3];
        if (kind[p] != border)
          return false;
        const auto on = edge_triangles(p, q);
        if (on.size() != 2 || regions[on[0]] != regions[on[1]])
          return false;
        std::set<int> film(regions[on[0]].begin(), regions[on[0]].end());
        if (k == 0)
          shared = film;
        else
          {
            std::set<int> both;
            std::set_intersection(shared.begin(), shared.end(), film.begin(), film.end(),
                                  std::inserter(both, both.begin()));
            shared = both;
          }
        for (const unsigned int t : on)
          {
            if (third(t, p, q) == corner[(k + 2) % 3])
              return false;
            removed.push_back(t);
          }
      }
    std::sort(removed.begin(), removed.end());
    if (shared.size() != 1 || std::adjacent_find(removed.begin(), removed.end()) != removed.end())
      return false;
    // What stays, re-pointed to b at the middle of the three: no fold, no
    // duplicate.
    const dealii::Point<3> p((x[a] + x[b] + x[c]) / 3.);
    std::vector<unsigned int> moved;
    for (const unsigned int v : corner)
      for (const unsigned int t : star[v])
        if (!std::binary_search(removed.begin(), removed.end(), t) && std::find(moved.begin(), moved.end(), t) == moved.end())
          moved.push_back(t);
    std::vector<std::array<unsigned int, 3>> made;
    for (const unsigned int t : moved)
      {
        auto ids = triangles[t];
        std::array<dealii::Point<3>, 3> after;
        for (unsigned int k = 0; k < 3; ++k)
          {
            if (ids[k] == a || ids[k] == c)
              ids[k] = b;
            after[k] = ids[k] == b ? p : x[ids[k]];
          }
        if (std::count(ids.begin(), ids.end(), b) != 1)
          return false;
        const Tangent n_after = dealii::cross_product_3d(after[1] - after[0], after[2] - after[0]);
        if (!(n_after * normal(t) > 0.5 * n_after.norm()))
          return false;
        std::sort(ids.begin(), ids.end());
        made.push_back(ids);
      }
    std::sort(made.begin(), made.end());
    if (std::adjacent_find(made.begin(), made.end()) != made.end())
      return false;

    // What an undo needs.
    const std::array<dealii::Point<3>, 3> x_before{{x[a], x[b], x[c]}};
    std::vector<std::array<unsigned int, 3>> before;
    for (const unsigned int t : moved)
      before.push_back(triangles[t]);
    std::vector<double> fields_b;
    for (auto &field : vertex_fields)
      {
        fields_b.push_back(field[b]);
        field[b] = (field[a] + field[b] + field[c]) / 3;
      }
    const Tangent v_b = normal_velocity.empty() ? Tangent() : normal_velocity[b];
    if (!normal_velocity.empty())
      normal_velocity[b] = (normal_velocity[a] + normal_velocity[b] + normal_velocity[c]) / 3;
    x[b] = p;
    for (const unsigned int t : removed)
      remove_triangle(t);
    for (const unsigned int t : moved)
      {
        auto v = triangles[t];
        std::replace(v.begin(), v.end(), a, b);
        std::replace(v.begin(), v.end(), c, b);
        set_triangle(t, v);
      }
    this->moved(b);
    classify_vertex(b);
    for (const unsigned int w : neighbours(b))
      classify_vertex(w);
    if (star_agrees(b) && star_clear(b))
      return true;
    // The films about the point no longer agree on their regions: undone.
    for (unsigned int i = 0; i < moved.size(); ++i)
      set_triangle(moved[i], before[i]);
    for (const unsigned int t : removed)
      {
        triangle_alive[t] = 1;
        for (const unsigned int i : triangles[t])
          star[i].push_back(t);
      }
    for (unsigned int k = 0; k < 3; ++k)
      x[corner[k]] = x_before[k];
    for (unsigned int f = 0; f < vertex_fields.size(); ++f)
      vertex_fields[f][b] = fields_b[f];
    if (!normal_velocity.empty())
      normal_velocity[b] = v_b;
    for (const unsigned int v : corner)
      {
        this->moved(v);
        classify_vertex(v);
        for (const unsigned int w : neighbours(v))
          classify_vertex(w);
      }
    return false;
  }

  bool LocalMesh::flip(unsigned int a, unsigned int b, double min_normal_dot)
  {
    const auto on_edge = edge_triangles(a, b);
    if (on_edge.size() != 2 || regions[on_edge[0]] != regions[on_edge[1]])
      return false;
    // t1 = (a, b, c) and t2 = (b, a, d) in cyclic order (one film, one
    // orientation); they become (d, b, c) and (c, a, d).
    unsigned int t1 = on_edge[0], t2 = on_edge[1];
    const auto   follows = [&](unsigned int t, unsigned int p, unsigned int q) {
      for (unsigned int k = 0; k < 3; ++k)
        if (triangles[t][k] == p && triangles[t][(k + 1) % 3] == q)
          return true;
      return false;
    };
    if (!follows(t1, a, b))
      std::swap(t1, t2);
    if (!follows(t1, a, b) || !follows(t2, b, a))
      return false;
    const auto third = [&](unsigned int t) {
      for (const unsigned int v : triangles[t])
        if (v != a && v != b)
          return v;
      return a;
    };
    const unsigned int c = third(t1), d = third(t2);
    if (c == d || !edge_triangles(c, d).empty())
      return false;
    // A film vertex keeps at least three triangles.
    if ((kind[a] == film && star[a].size() <= 3) || (kind[b] == film && star[b].size() <= 3))
      return false;
    const Tangent n1 = normal(t1), n2 = normal(t2);
    if (!(n1 * n2 >= min_normal_dot))
      return false;
    const double before = std::min(quality(t1), quality(t2));
    const double after  = std::min(shape_quality(x[d], x[b], x[c]), shape_quality(x[c], x[a], x[d]));
    if (!(after > before * 1.01))
      return false;
    // The new triangles' normals must agree with the film's there.
    const Tangent mean = n1 + n2;
    const Tangent m1 = dealii::cross_product_3d(x[b] - x[d], x[c] - x[d]);
    const Tangent m2 = dealii::cross_product_3d(x[a] - x[c], x[d] - x[c]);
    if (!(m1 * mean > 0 && m2 * mean > 0))
      return false;
    const double  A1 = 0.5 * dealii::cross_product_3d(x[b] - x[a], x[c] - x[a]).norm();
    const double  A2 = 0.5 * dealii::cross_product_3d(x[a] - x[b], x[d] - x[b]).norm();
    const Tangent u  = (A1 * velocity[t1] + A2 * velocity[t2]) / (A1 + A2);
    const auto old1 = triangles[t1], old2 = triangles[t2];
    set_triangle(t1, {{d, b, c}});
    set_triangle(t2, {{c, a, d}});
    if (!star_agrees(c, true) || !star_agrees(d, true) || !triangle_clear(t1) || !triangle_clear(t2))
      {
        set_triangle(t1, old1);
        set_triangle(t2, old2);
        return false;
      }
    velocity[t1] = velocity[t2] = u;
    return true;
  }

  void LocalMesh::write(FilmState &state) const
  {
    std::vector<unsigned int> number(x.size(), dealii::numbers::invalid_unsigned_int);
    SurfaceMesh               mesh;
    mesh.default_wire_id = default_wire_id;
    state.vertex_origin.clear();
    for (unsigned int v = 0; v < x.size(); ++v)
      if (vertex_alive(v))
        {
          number[v] = mesh.vertices.size();
          mesh.vertices.push_back(x[v]);
          state.vertex_origin.push_back(origin[v]);
        }
    std::vector<Tangent> u;
    for (unsigned int t = 0; t < triangles.size(); ++t)
      if (triangle_alive[t])
        {
          mesh.triangles.push_back({{number[triangles[t][0]], number[triangles[t][1]], number[triangles[t][2]]}});
          if (labelled)
            mesh.regions.push_back(regions[t]);
          u.push_back(velocity[t]);
        }
    for (const auto &w : wire_edges)
      mesh.wire_edges.push_back({{{number[w.vertices[0]], number[w.vertices[1]]}}, w.id});
    const auto take = [&](const std::vector<double> &field, Vector &out) {
      out.reinit(mesh.n_vertices());
      for (unsigned int v = 0; v < x.size(); ++v)
        if (number[v] != dealii::numbers::invalid_unsigned_int)
          out[number[v]] = field[v];
    };
    take(vertex_fields[0], state.thickness);
    take(vertex_fields[1], state.thickness_rate);
    if (vertex_fields.size() > 2)
      take(vertex_fields[2], state.pressure);
    if (!normal_velocity.empty())
      {
        state.normal_velocity.assign(mesh.n_vertices(), Tangent());
        for (unsigned int v = 0; v < x.size(); ++v)
          if (number[v] != dealii::numbers::invalid_unsigned_int)
            state.normal_velocity[number[v]] = normal_velocity[v];
      }
    state.velocity = u;
    state.mesh     = std::move(mesh);
  }
} // namespace lamella
