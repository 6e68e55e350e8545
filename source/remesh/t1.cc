#include <lamella/remesh/t1.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

namespace lamella
{
  namespace
  {
    using Edge = std::array<unsigned int, 2>;

    Edge edge_key(unsigned int a, unsigned int b) { return {{std::min(a, b), std::max(a, b)}}; }

    /// The valence of every edge between two vertices off the films'
    /// interiors (only there can three or more films meet).
    std::map<Edge, unsigned int> edge_valences(const LocalMesh &mesh)
    {
      std::map<Edge, unsigned int> valence;
      for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
        if (mesh.alive(t))
          for (unsigned int k = 0; k < 3; ++k)
            {
              const unsigned int a = mesh.triangles[t][k], b = mesh.triangles[t][(k + 1) % 3];
              if (mesh.kind[a] != LocalMesh::film && mesh.kind[b] != LocalMesh::film)
                ++valence[edge_key(a, b)];
            }
      return valence;
    }

    /// The four films on edge (a, b) in counter-clockwise order about a -> b,
    /// each with its unit direction away from the edge, and the region in
    /// the gap after each (between film k and film k + 1).
    struct EdgeFan
    {
      std::array<unsigned int, 4> triangle;
      std::array<Tangent, 4>      direction;
      std::array<int, 4>          gap;
    };

    EdgeFan fan_of(const LocalMesh &mesh, unsigned int a, unsigned int b)
    {
      const auto on_edge = mesh.edge_triangles(a, b);
      Tangent    e       = mesh.x[b] - mesh.x[a];
      e /= e.norm();
      const auto direction = [&](unsigned int t) {
        Tangent r = mesh.x[mesh.third(t, a, b)] - mesh.x[a];
        r -= (r * e) * e;
        return r / r.norm();
      };
      const Tangent reference = direction(on_edge[0]);
      // (angle in (-pi, pi] from the first, triangle, its normal turns
      // counter-clockwise: then the gap after it is its front region)
      std::vector<std::tuple<double, unsigned int, bool>> order;
      for (const unsigned int t : on_edge)
        {
          bool         ccw   = false;
          const double angle = mesh.angle_about(t, a, b, e, reference, ccw);
          order.emplace_back(angle > M_PI ? angle - 2 * M_PI : angle, t, ccw);
        }
      std::sort(order.begin(), order.end());
      EdgeFan fan;
      for (unsigned int k = 0; k < 4; ++k)
        {
          const auto [angle, t, ccw] = order[k];
          fan.triangle[k]            = t;
          fan.direction[k]           = direction(t);
          fan.gap[k]                 = mesh.regions[t][ccw ? 1 : 0];
        }
      return fan;
    }

    /// The pairing that pulls harder: films s, s+1 together (s = 0 or 1).
    unsigned int preferred_pairing(const EdgeFan &fan)
    {
      const double even = (fan.direction[0] + fan.direction[1]).norm() + (fan.direction[2] + fan.direction[3]).norm();
      const double odd  = (fan.direction[1] + fan.direction[2]).norm() + (fan.direction[3] + fan.direction[0]).norm();
      return even >= odd ? 0 : 1;
    }

    /// Pops one chain with pairing @p s (films s, s+1 of the first edge's
    /// fan stay, s+2, s+3 go to the copies; the new film separates gap s+1,
    /// between s+1 and s+2, from gap s+3). False if that pairing's new film
    /// would separate a region from itself or the result does not agree.
    bool pop_chain(LocalMesh &mesh, const std::vector<unsigned int> &chain, const EdgeFan &fan, unsigned int s,
                   double separation)
    {
      // Pairing s: films s, s+1 stay, s+2, s+3 go to the copies; the
      // new film separates gap s+1 (between s+1 and s+2) from gap s+3.
      const auto new_regions = [&](unsigned int s) {
        return std::array<int, 2>{{fan.gap[(s + 1) % 4], fan.gap[(s + 3) % 4]}};
      };
      // A new film with one region on both sides is none: the two pairs
      // just come apart (two sheets that touched along the chain).
      const std::array<int, 2> film_regions = new_regions(s);
      const bool               separate     = film_regions[0] == film_regions[1];
      // Group of every triangle on the chain: 0 stays, 1 goes to the copy.
      std::map<unsigned int, int> group;
      for (unsigned int k = 0; k < 4; ++k)
        group[fan.triangle[k]] = (k == s || k == (s + 1) % 4) ? 0 : 1;
      // The chain's ends stay themselves; inner vertices get copies.
      std::vector<unsigned int> copy = chain;
      std::vector<std::vector<unsigned int>> moving(chain.size());
      std::vector<dealii::Point<3>>          stay_at(chain.size()), copy_at(chain.size());
      for (unsigned int k = 1; k + 1 < chain.size(); ++k)
        {
          const unsigned int v = chain[k];
          Tangent            pull[2];
          for (const unsigned int t : mesh.edge_triangles(chain[k - 1], v))
            {
              const int g = group.at(t);
              for (const unsigned int f : mesh.fan_at(v, t))
                {
                  group[f] = g;
                  if (g == 1)
                    moving[k].push_back(f);
                }
              Tangent r = mesh.x[mesh.third(t, chain[k - 1], v)] - mesh.x[v];
              Tangent e = mesh.x[chain[k + 1]] - mesh.x[chain[k - 1]];
              e /= e.norm();
              r -= (r * e) * e;
              pull[g] += r / r.norm();
            }
          for (auto &p : pull)
            if (p.norm() > 0)
              p /= p.norm();
          stay_at[k] = mesh.x[v] + separation * pull[0];
          copy_at[k] = mesh.x[v] + separation * pull[1];
        }
      for (unsigned int k = 1; k + 1 < chain.size(); ++k)
        {
          copy[k]        = mesh.add_vertex(copy_at[k], chain[k], LocalMesh::border);
          mesh.x[chain[k]] = stay_at[k];
          for (const unsigned int t : moving[k])
            {
              auto v = mesh.triangles[t];
              std::replace(v.begin(), v.end(), chain[k], copy[k]);
              mesh.set_triangle(t, v);
            }
        }
      // The new film: a strip between the chain and its copy, tapering
      // to the chain's ends, at rest. Its sides take their regions from
      // the films next to it, so that labels and orientation agree.
      std::vector<unsigned int> strip;
      const auto add = [&](unsigned int a, unsigned int b, unsigned int c) {
        if (!separate && a != b && b != c && c != a)
          strip.push_back(mesh.add_triangle({{a, b, c}}, film_regions, Tangent()));
      };
      for (unsigned int k = 0; k + 1 < chain.size(); ++k)
        {
          add(chain[k], chain[k + 1], copy[k + 1]);
          add(chain[k], copy[k + 1], copy[k]);
        }
      for (const unsigned int t : strip)
        mesh.label_new_triangle(t, film_regions);
      // Every edge at the chain and its copies must still agree.
      std::vector<unsigned int> touched = chain;
      touched.insert(touched.end(), copy.begin(), copy.end());
      for (const unsigned int v : touched)
        mesh.moved(v);
      for (const unsigned int v : touched)
        {
          for (const unsigned int w : mesh.neighbours(v))
            if (!mesh.regions_agree(v, w))
              return false;
          if (!mesh.star_clear(v))
            return false;
        }
      return true;
    }
  } // namespace

  unsigned int close_pockets(LocalMesh &mesh, double size)
  {
    const auto outside = [&](unsigned int t) { return (mesh.regions[t][0] == 0) != (mesh.regions[t][1] == 0); };
    const auto small   = [&](unsigned int t, const dealii::Point<3> &centre) {
      for (unsigned int k = 0; k < 3; ++k)
        {
          const unsigned int a = mesh.triangles[t][k], b = mesh.triangles[t][(k + 1) % 3];
          if (!(mesh.length(a, b) < size && mesh.x[a].distance(centre) < size))
            return false;
        }
      return true;
    };
    unsigned int              closed = 0;
    std::vector<char>         seen(mesh.n_triangles(), 0);
    std::vector<unsigned int> shell;
    for (unsigned int seed = 0; seed < mesh.n_triangles(); ++seed)
      {
        if (!mesh.alive(seed) || seen[seed] || !outside(seed))
          continue;
        const dealii::Point<3> centre = mesh.x[mesh.triangles[seed][0]];
        if (!small(seed, centre))
          continue;
        // The triangles facing the outside joined to the seed by edges, as
        // long as they stay small and near it.
        shell.assign(1, seed);
        seen[seed]   = 1;
        bool pocket  = true;
        for (unsigned int i = 0; i < shell.size() && pocket; ++i)
          for (unsigned int k = 0; k < 3 && pocket; ++k)
            {
              const unsigned int a = mesh.triangles[shell[i]][k], b = mesh.triangles[shell[i]][(k + 1) % 3];
              unsigned int       on_shell = 0;
              for (const unsigned int t : mesh.edge_triangles(a, b))
                if (outside(t))
                  {
                    ++on_shell;
                    if (!seen[t])
                      {
                        seen[t] = 1;
                        shell.push_back(t);
                        pocket = small(t, centre);
                      }
                  }
              // Closed: every edge of a pocket's shell is on two of its triangles.
              pocket = pocket && on_shell == 2;
            }
        if (pocket && shell.size() >= 4 && mesh.close_pocket(shell))
          ++closed;
      }
    return closed;
  }

  unsigned int four_film_edges(const LocalMesh &mesh)
  {
    const auto valence = edge_valences(mesh);
    return std::count_if(valence.begin(), valence.end(), [](const auto &e) { return e.second == 4; });
  }

  std::array<int, 2> pop_film_regions(const LocalMesh &mesh, unsigned int a, unsigned int b)
  {
    const EdgeFan      fan = fan_of(mesh, a, b);
    const unsigned int s   = preferred_pairing(fan);
    const int          p = fan.gap[(s + 1) % 4], q = fan.gap[(s + 3) % 4];
    return {{std::min(p, q), std::max(p, q)}};
  }

  unsigned int pop_four_film_edges(LocalMesh &mesh, double separation)
  {
    // A chain's inner vertices have exactly two border edges, both of four
    // films; an edge between two other vertices is split first so that
    // every chain has an inner vertex to copy.
    const auto inner_of = [&](const std::map<Edge, unsigned int> &valence) {
      std::vector<unsigned int> fours(mesh.n_vertices(), 0), borders(mesh.n_vertices(), 0);
      for (const auto &[edge, count] : valence)
        for (const unsigned int v : edge)
          {
            if (count == 4)
              ++fours[v];
            if (count >= 3)
              ++borders[v];
          }
      std::vector<char> inner(mesh.n_vertices());
      for (unsigned int v = 0; v < mesh.n_vertices(); ++v)
        inner[v] = fours[v] == 2 && borders[v] == 2 && mesh.kind[v] != LocalMesh::wire;
      return inner;
    };
    {
      const auto valence = edge_valences(mesh);
      if (std::none_of(valence.begin(), valence.end(), [](const auto &e) { return e.second == 4; }))
        return 0;
      const auto inner   = inner_of(valence);
      for (const auto &[edge, count] : valence)
        if (count == 4 && !inner[edge[0]] && !inner[edge[1]])
          mesh.split(edge[0], edge[1]);
    }
    const auto valence = edge_valences(mesh);
    const auto inner   = inner_of(valence);
    std::map<unsigned int, std::vector<unsigned int>> four_neighbours;
    for (const auto &[edge, count] : valence)
      if (count == 4)
        {
          four_neighbours[edge[0]].push_back(edge[1]);
          four_neighbours[edge[1]].push_back(edge[0]);
        }

    unsigned int    popped = 0;
    std::set<Edge>  done;
    for (const auto &[start, next] : four_neighbours)
      {
        if (inner[start])
          continue;
        for (const unsigned int first : next)
          {
            if (done.count(edge_key(start, first)))
              continue;
            // Walk the chain start, first, ... to its other end.
            std::vector<unsigned int> chain{start, first};
            while (inner[chain.back()])
              {
                const auto        &nb   = four_neighbours[chain.back()];
                const unsigned int prev = chain[chain.size() - 2];
                chain.push_back(nb[0] == prev ? nb[1] : nb[0]);
              }
            for (unsigned int k = 0; k + 1 < chain.size(); ++k)
              done.insert(edge_key(chain[k], chain[k + 1]));
            if (chain.size() < 3 || chain.front() == chain.back())
              continue;

            // The pairing, from the first edge: films k, k+1 together when
            // they pull harder than the other pairs. A pop is made on a
            // copy of the mesh and kept only if the films around it still
            // agree on their regions (nearly tangent films can swap their
            // order when moved); else the other pairing, a smaller
            // separation, or the chain stays as it is (counted by
            // diagnostics.csv).
            const EdgeFan      fan       = fan_of(mesh, chain[0], chain[1]);
            const unsigned int preferred = preferred_pairing(fan);
            bool               ok        = false;
            for (const unsigned int s : {preferred, 1 - preferred})
              for (const double fraction : {1., 0.3, 0.1, 0.03})
                if (!ok)
                  {
                    LocalMesh trial = mesh;
                    if (pop_chain(trial, chain, fan, s, fraction * separation))
                      {
                        mesh = std::move(trial);
                        ok   = true;
                      }
                  }
            popped += ok;
          }
      }
    mesh.classify();
    return popped;
  }
} // namespace lamella
