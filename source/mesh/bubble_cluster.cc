// Mesh source "bubble cluster": spheres fused by gmsh's OpenCASCADE boolean
// fragments into a foam whose films carry region labels.

#include <deal.II/base/patterns.h>
#include <deal.II/base/utilities.h>

#include <lamella/base/errors.h>
#include <lamella/mesh/gmsh_session.h>
#include <lamella/mesh/mesh_source.h>

#include <gmsh.h>

#include <cmath>
#include <algorithm>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <unordered_map>

namespace lamella
{
  namespace
  {
    struct Sphere
    {
      dealii::Point<3> center;
      double           radius;
    };

    /// N spheres in one compact cluster: each new one overlaps an earlier
    /// one, holds no other's centre, and is the closest to the first bubble
    /// of a few random candidates (a heap of bubbles rather than a chain).
    std::vector<Sphere> random_cluster(unsigned int n, const dealii::Point<3> &center, double r_min, double r_max,
                                       unsigned int seed)
    {
      std::mt19937                           random(seed);
      std::uniform_real_distribution<double> uniform(0, 1), radius(r_min, r_max);
      std::normal_distribution<double>       normal;
      std::vector<Sphere>                    spheres{{center, radius(random)}};
      const auto fits = [&](const Sphere &s) {
        for (const auto &o : spheres)
          {
            // No centre inside another bubble, and no near-tangency (it
            // makes sliver fragments gmsh cannot resolve).
            const double d = s.center.distance(o.center), touch = o.radius + s.radius;
            if (!(d > 1.05 * std::max(o.radius, s.radius)) || std::abs(d - touch) < 0.05 * touch)
              return false;
          }
        return true;
      };
      unsigned int attempts = 0;
      while (spheres.size() < n)
        {
          Sphere best{center, 0};
          double best_distance = std::numeric_limits<double>::infinity();
          for (unsigned int candidate = 0; candidate < 16; ++candidate)
            {
              if (++attempts > 2000 * n)
                throw InputError("could not place " + std::to_string(n) +
                                 " bubbles without one holding another's centre; widen the radius range");
              const Sphere        &host = spheres[unsigned(uniform(random) * spheres.size()) % spheres.size()];
              dealii::Tensor<1, 3> u;
              for (unsigned int d = 0; d < 3; ++d)
                u[d] = normal(random);
              u /= u.norm();
              const double r = radius(random);
              const Sphere s{host.center + (0.75 * (host.radius + r)) * u, r};
              if (fits(s) && s.center.distance(center) < best_distance)
                {
                  best          = s;
                  best_distance = s.center.distance(center);
                }
            }
          if (best.radius > 0)
            spheres.push_back(best);
        }
      return spheres;
    }

    /// A cluster of bubbles: spheres listed in the scene or placed at random
    /// from a seed, fused by gmsh (OpenCASCADE boolean fragments) and meshed;
    /// each film gets the regions it separates.
    class BubbleClusterSource : public MeshSource
    {
    public:
      static void declare_parameters(dealii::ParameterHandler &prm)
      {
        prm.enter_subsection("Bubble cluster");
        prm.declare_entry("Bubbles", "", dealii::Patterns::Anything(),
                          "Spheres 'x, y, z, r' [m] separated by ';' (e.g. '0, 0, 0, 0.03; "
                          "0.04, 0, 0, 0.025'); bubble k (from 1) is region k. Where spheres "
                          "overlap, see Overlaps. A sphere listed twice is refused. Empty: place "
                          "Number of bubbles at random.");
        prm.declare_entry("Overlaps", "smaller bubble", dealii::Patterns::Selection("smaller bubble|radical plane"),
                          "Who owns the air where two spheres overlap. 'smaller bubble': all of it "
                          "(the film between them is a cap of the smaller sphere, meeting the other "
                          "two films at 180 degrees: far from equilibrium). 'radical plane': the lens "
                          "is split by the plane through the spheres' intersection circle (a flat film "
                          "between them; the power diagram of the spheres), near the equilibrium of a "
                          "double bubble whose centres are sqrt(r1^2 + r2^2 - r1 r2) apart.");
        prm.declare_entry("Number of bubbles", "10", dealii::Patterns::Integer(1, 1000),
                          "Random cluster: how many bubbles (each overlaps an earlier one).");
        prm.declare_entry("Radius range", "0.02, 0.035",
                          dealii::Patterns::List(dealii::Patterns::Double(0), 2, 2),
                          "Random cluster: radii drawn uniformly from this range [m].");
        prm.declare_entry("Center", "0, 0, 0", dealii::Patterns::List(dealii::Patterns::Double(), 3, 3),
                          "Random cluster: centre of the first bubble [m].");
        prm.declare_entry("Seed", "1", dealii::Patterns::Integer(0), "Random cluster: the random seed.");
        prm.declare_entry("Mesh size", "0.005", dealii::Patterns::Double(0),
                          "Target edge length of gmsh's triangles [m].");
        prm.leave_subsection();
      }

      void parse_parameters(Parameters &prm) override
      {
        Subsection s(prm, "Bubble cluster");
        mesh_size = prm.get_positive("Mesh size");
        radical_planes = prm.get("Overlaps") == "radical plane";
        const std::string listed = prm.get("Bubbles");
        if (!listed.empty())
          {
            for (const auto &item : dealii::Utilities::split_string_list(listed, ';'))
              {
                const auto parts = dealii::Utilities::split_string_list(item, ',');
                std::array<double, 4> v{};
                bool ok = parts.size() == 4;
                for (unsigned int k = 0; ok && k < 4; ++k)
                  {
                    std::istringstream in(parts[k]);
                    ok = bool(in >> v[k]) && std::isfinite(v[k]);
                  }
                if (!ok || !(v[3] > 0))
                  prm.fail("Bubbles", "'" + item + "' is not 'x, y, z, r' with r > 0");
                spheres.push_back({dealii::Point<3>(v[0], v[1], v[2]), v[3]});
              }
          }
        else
          {
            const auto range = prm.get_list("Radius range");
            const double r0 = std::stod(range[0]), r1 = std::stod(range[1]);
            if (!(r0 > 0 && r1 >= r0))
              prm.fail("Radius range", "expected 0 < r_min <= r_max");
            const auto c = prm.get_list("Center");
            try
              {
                spheres = random_cluster(prm.get_integer("Number of bubbles"),
                                         dealii::Point<3>(std::stod(c[0]), std::stod(c[1]), std::stod(c[2])), r0, r1,
                                         prm.get_integer("Seed"));
              }
            catch (const InputError &e)
              {
                prm.fail("Number of bubbles", e.what());
              }
          }
        for (const auto &sphere : spheres)
          if (mesh_size > 0.5 * sphere.radius)
            prm.fail("Mesh size", "larger than half the smallest bubble's radius");
        // gmsh's fragments of two equal spheres have no film between them;
        // its complaint would name its own surfaces, not the bubbles.
        for (unsigned int i = 0; i < spheres.size(); ++i)
          for (unsigned int j = i + 1; j < spheres.size(); ++j)
            if (difference(i, j) <= 1e-9 * std::max(spheres[i].radius, spheres[j].radius))
              prm.fail("Bubbles", "bubbles " + std::to_string(i + 1) + " and " + std::to_string(j + 1) +
                                    " are the same sphere: one bubble, listed twice");
      }

      SurfaceMesh create() const override
      {
        GmshSession session;
        SurfaceMesh mesh;
        // gmsh 4.8 fails on some small patches that hold a sphere's seam or
        // pole ("impossible to mesh periodic surface"); spheres turned at
        // random put those elsewhere. A few tries, deterministic from the
        // sphere list.
        std::mt19937 random(spheres.size());
        std::string  error;
        // The spheres each fragment volume lies in; the bubble that owns it;
        // the radical-plane disks' pieces with the pair of spheres of each.
        std::map<int, std::vector<unsigned int>> inside;
        std::map<int, int>                       owner;
        std::map<int, dealii::Point<3>>          centre;
        std::map<int, std::pair<unsigned int, unsigned int>> disk_of;
        // 'smaller bubble': the smallest sphere a fragment lies in owns it.
        const auto region_of = [&](const std::vector<unsigned int> &set) {
          int    region = 0;
          double best   = std::numeric_limits<double>::infinity();
          for (const unsigned int i : set)
            if (spheres[i].radius < best)
              {
                best   = spheres[i].radius;
                region = i + 1;
              }
          return region;
        };
        for (unsigned int attempt = 0; attempt < 4; ++attempt)
          {
            gmsh::clear();
            gmsh::model::add("cluster");
            try
              {
                std::uniform_real_distribution<double> uniform(-1, 1);
                gmsh::vectorpair                       volumes;
                for (const auto &sphere : spheres)
                  {
                    const auto &c   = sphere.center;
                    const int   tag = gmsh::model::occ::addSphere(c[0], c[1], c[2], sphere.radius);
                    gmsh::model::occ::rotate({{3, tag}}, c[0], c[1], c[2], uniform(random), uniform(random),
                                             uniform(random) + 1e-3, M_PI * uniform(random));
                    volumes.emplace_back(3, tag);
                  }
                inside.clear();
                disk_of.clear();
                // Radical planes: a disk through each overlapping pair's
                // intersection circle, wider than it (on the plane, points
                // are inside both spheres or outside both, so the part
                // beyond the circle is in the air and removed after the
                // fragments are made).
                gmsh::vectorpair                                 tools(volumes.begin() + 1, volumes.end());
                std::vector<std::pair<unsigned int, unsigned int>> pairs;
                for (unsigned int i = 0; radical_planes && i < spheres.size(); ++i)
                  for (unsigned int j = i + 1; j < spheres.size(); ++j)
                    {
                      const double ri = spheres[i].radius, rj = spheres[j].radius;
                      const double d  = spheres[i].center.distance(spheres[j].center);
                      if (!(d < ri + rj && d > std::abs(ri - rj)))
                        continue;
                      const dealii::Tensor<1, 3> n = (spheres[j].center - spheres[i].center) / d;
                      const double           t = (d * d + ri * ri - rj * rj) / (2 * d), ring = std::sqrt(ri * ri - t * t);
                      const dealii::Point<3> o = spheres[i].center + t * n;
                      const int              disk = gmsh::model::occ::addDisk(0, 0, 0, 1.3 * ring, 1.3 * ring);
                      const dealii::Tensor<1, 3> axis = dealii::cross_product_3d(dealii::Tensor<1, 3>({0, 0, 1}), n);
                      if (axis.norm() > 1e-12)
                        gmsh::model::occ::rotate({{2, disk}}, 0, 0, 0, axis[0], axis[1], axis[2],
                                                 std::acos(std::clamp(n[2], -1., 1.)));
                      else if (n[2] < 0)
                        gmsh::model::occ::rotate({{2, disk}}, 0, 0, 0, 1, 0, 0, M_PI);
                      gmsh::model::occ::translate({{2, disk}}, o[0], o[1], o[2]);
                      tools.emplace_back(2, disk);
                      pairs.emplace_back(i, j);
                    }
                if (volumes.size() > 1)
                  {
                    gmsh::vectorpair              fragments;
                    std::vector<gmsh::vectorpair> map;
                    gmsh::model::occ::fragment({volumes[0]}, tools, fragments, map);
                    for (unsigned int i = 0; i < map.size(); ++i)
                      for (const auto &[dim, tag] : map[i])
                        if (dim == 3)
                          inside[tag].push_back(i);
                        else if (dim == 2 && i >= volumes.size())
                          disk_of[tag] = pairs[i - volumes.size()];
                  }
                else
                  inside[volumes[0].second] = {0};
                gmsh::model::occ::synchronize();
                for (const auto &[tag, pair] : disk_of)
                  {
                    std::vector<int> up, down;
                    gmsh::model::getAdjacencies(2, tag, up, down);
                    if (up.empty())
                      gmsh::model::occ::remove({{2, tag}}, true);
                  }
                gmsh::model::occ::synchronize();
                owner.clear();
                for (const auto &[tag, set] : inside)
                  {
                    if (!radical_planes || set.size() == 1)
                      {
                        owner[tag] = region_of(set);
                        continue;
                      }
                    // Pieces of a lens are convex: their centre of mass is
                    // inside, on their side of every radical plane.
                    double x, y, z;
                    gmsh::model::occ::getCenterOfMass(3, tag, x, y, z);
                    unsigned int best = set[0];
                    for (const unsigned int i : set)
                      if (power(i, dealii::Point<3>(x, y, z)) < power(best, dealii::Point<3>(x, y, z)))
                        best = i;
                    owner[tag]  = best + 1;
                    centre[tag] = dealii::Point<3>(x, y, z);
                  }
                gmsh::option::setNumber("Mesh.MeshSizeMax", mesh_size);
              }
            catch (...)
              {
                throw InputError("bubble cluster: gmsh failed: " + GmshSession::last_error("unknown error"));
              }
            error = GmshSession::generate(2);
            if (error.empty())
              break;
          }
        if (!error.empty())
          throw InputError("bubble cluster: gmsh could not mesh it: " + error);

        const std::unordered_map<std::size_t, unsigned int> index = GmshSession::append_nodes(mesh.vertices);
        // Each fragment surface separates two fragment volumes (or one from
        // the outside), whose sets of enclosing spheres differ by the sphere
        // the surface lies on; its regions are those of the two volumes (the
        // smallest sphere enclosing each). A surface with the same bubble on
        // both sides, inside an overlap, is no film. Topology from gmsh's
        // fragment map, so small patches are labelled as surely as large ones.
        gmsh::vectorpair surfaces;
        gmsh::model::getEntities(surfaces, 2);
        for (const auto &[dim, tag] : surfaces)
          {
            std::vector<std::size_t> element_tags, nodes;
            gmsh::model::mesh::getElementsByType(2, element_tags, nodes, tag);
            if (nodes.empty())
              continue;
            std::vector<int> up, down;
            gmsh::model::getAdjacencies(dim, tag, up, down);
            const auto        &p      = mesh.vertices;
            const auto         corner = [&](unsigned int e) { return index.at(nodes[e]); };
            if (disk_of.count(tag))
              {
                // A piece of a radical plane between two lens pieces: its
                // normal points out of the one whose centre lies behind it.
                if (up.size() != 2 || owner.at(up[0]) == owner.at(up[1]))
                  continue;
                for (unsigned int e = 0; e + 3 <= nodes.size(); e += 3)
                  {
                    const std::array<unsigned int, 3> tri{{corner(e), corner(e + 1), corner(e + 2)}};
                    const dealii::Tensor<1, 3>        n =
                      dealii::cross_product_3d(p[tri[1]] - p[tri[0]], p[tri[2]] - p[tri[0]]);
                    const bool first_behind = n * (centre.at(up[0]) - p[tri[0]]) < 0;
                    mesh.triangles.push_back(tri);
                    mesh.regions.push_back(first_behind ? std::array<int, 2>{{owner.at(up[0]), owner.at(up[1])}}
                                                        : std::array<int, 2>{{owner.at(up[1]), owner.at(up[0])}});
                  }
                continue;
              }
            std::vector<unsigned int> a = up.empty() ? std::vector<unsigned int>() : inside[up[0]];
            std::vector<unsigned int> b = up.size() < 2 ? std::vector<unsigned int>() : inside[up[1]];
            std::sort(a.begin(), a.end());
            std::sort(b.begin(), b.end());
            std::vector<unsigned int> crossed;
            std::set_symmetric_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(crossed));
            if (crossed.size() != 1)
              throw InputError("bubble cluster: gmsh's surface " + std::to_string(tag) +
                               " does not separate two fragments of one sphere" + closest_pair());
            const unsigned int k = crossed[0];
            const bool         a_inside = std::binary_search(a.begin(), a.end(), k);
            const auto         owner_of = [&](unsigned int side) { return side < up.size() ? owner.at(up[side]) : 0; };
            const int          inner = owner_of(a_inside ? 0 : 1), outer = owner_of(a_inside ? 1 : 0);
            const Sphere      &on     = spheres[k];
            if (inner == outer)
              continue;
            for (unsigned int e = 0; e + 3 <= nodes.size(); e += 3)
              {
                const std::array<unsigned int, 3> tri{{corner(e), corner(e + 1), corner(e + 2)}};
                const dealii::Tensor<1, 3>        n =
                  dealii::cross_product_3d(p[tri[1]] - p[tri[0]], p[tri[2]] - p[tri[0]]);
                const bool outward = n * (p[tri[0]] - on.center) > 0;
                mesh.triangles.push_back(tri);
                mesh.regions.push_back(outward ? std::array<int, 2>{{inner, outer}} : std::array<int, 2>{{outer, inner}});
              }
          }
        // Labels gmsh's slivers got wrong are found here, where the
        // bubbles to blame are known.
        try
          {
            validate_and_orient(mesh, "bubble cluster");
          }
        catch (const InputError &e)
          {
            throw InputError(e.what() + closest_pair());
          }
        return mesh;
      }

    private:
      std::vector<Sphere> spheres;
      double              mesh_size      = 0.005;
      bool                radical_planes = false;

      /// How far spheres i and j are from coinciding: the distance of the
      /// centres plus that of the radii (0: the same sphere).
      double difference(unsigned int i, unsigned int j) const
      {
        return spheres[i].center.distance(spheres[j].center) + std::abs(spheres[i].radius - spheres[j].radius);
      }

      /// For a cluster gmsh meshed wrongly: the two bubbles whose surfaces
      /// come closest to touching or to coinciding (slivers gmsh cannot
      /// resolve), as advice naming the bubbles.
      std::string closest_pair() const
      {
        double       closest = std::numeric_limits<double>::infinity();
        unsigned int a = 0, b = 0;
        for (unsigned int i = 0; i < spheres.size(); ++i)
          for (unsigned int j = i + 1; j < spheres.size(); ++j)
            {
              const double d = spheres[i].center.distance(spheres[j].center), ri = spheres[i].radius,
                           rj = spheres[j].radius;
              const double gap = std::min(std::abs(d - (ri + rj)), std::abs(std::abs(ri - rj) - d));
              if (gap < closest)
                {
                  closest = gap;
                  a       = i;
                  b       = j;
                }
            }
        if (spheres.size() < 2)
          return "";
        std::ostringstream msg;
        msg << "; bubbles " << a + 1 << " and " << b + 1 << " come closest to touching or coinciding (their "
            << "surfaces within " << closest << " m of it, Mesh size " << mesh_size
            << " m): move them apart or refine the Mesh size";
        return msg.str();
      }

      /// |x - c|^2 - r^2: negative inside; the smallest owns x in the power
      /// diagram, whose faces are the radical planes.
      double power(unsigned int i, const dealii::Point<3> &x) const
      {
        return x.distance_square(spheres[i].center) - spheres[i].radius * spheres[i].radius;
      }
    };
  } // namespace

  LAMELLA_REGISTER(MeshSource, BubbleClusterSource, "bubble cluster",
                   "spheres fused by gmsh into a labelled foam, subsection Bubble cluster.")
} // namespace lamella
