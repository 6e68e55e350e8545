// Mesh source "bubble cluster": spheres fused by gmsh's OpenCASCADE boolean
// fragments into a foam whose films carry region labels.

#include <deal.II/base/patterns.h>
#include <deal.II/base/utilities.h>

#include <lamella/base/errors.h>
#include <lamella/mesh/gmsh_session.h>
#include <lamella/mesh/mesh_source.h>

#include <gmsh.h>

#include <cmath>
#include <limits>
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

    /// The bubble a point of air belongs to: the smallest sphere containing
    /// it (so where spheres overlap, the smaller bubble bulges into the
    /// larger, as a higher-pressure bubble does), 0 outside all.
    int region_at(const std::vector<Sphere> &spheres, const dealii::Point<3> &p)
    {
      int    region = 0;
      double best   = std::numeric_limits<double>::infinity();
      for (unsigned int i = 0; i < spheres.size(); ++i)
        if (p.distance(spheres[i].center) < spheres[i].radius && spheres[i].radius < best)
          {
            best   = spheres[i].radius;
            region = i + 1;
          }
      return region;
    }

    /// N spheres in one connected cluster: each new one overlaps a random
    /// earlier one, and no sphere holds another's centre.
    std::vector<Sphere> random_cluster(unsigned int n, const dealii::Point<3> &center, double r_min, double r_max,
                                       unsigned int seed)
    {
      std::mt19937                           random(seed);
      std::uniform_real_distribution<double> uniform(0, 1), radius(r_min, r_max);
      std::normal_distribution<double>       normal;
      std::vector<Sphere>                    spheres{{center, radius(random)}};
      for (unsigned int attempt = 0; spheres.size() < n; ++attempt)
        {
          if (attempt > 1000 * n)
            throw InputError("could not place " + std::to_string(n) +
                             " bubbles without one holding another's centre; widen the radius range");
          const Sphere        &host = spheres[unsigned(uniform(random) * spheres.size()) % spheres.size()];
          dealii::Tensor<1, 3> u;
          for (unsigned int d = 0; d < 3; ++d)
            u[d] = normal(random);
          u /= u.norm();
          const double r = radius(random);
          const Sphere s{host.center + (0.75 * (host.radius + r)) * u, r};
          bool         fits = true;
          for (const auto &o : spheres)
            {
              const double d = s.center.distance(o.center);
              fits           = fits && d > 1.05 * std::max(o.radius, s.radius) && d > std::abs(o.radius - s.radius);
            }
          if (fits)
            spheres.push_back(s);
        }
      return spheres;
    }
  } // namespace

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
                        "overlap, the air belongs to the smaller one. Empty: place Number of "
                        "bubbles at random.");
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
    }

    SurfaceMesh create() const override
    {
      GmshSession session;
      SurfaceMesh mesh;
      try
        {
          gmsh::vectorpair volumes;
          for (unsigned int i = 0; i < spheres.size(); ++i)
            volumes.emplace_back(3, gmsh::model::occ::addSphere(spheres[i].center[0], spheres[i].center[1],
                                                                spheres[i].center[2], spheres[i].radius));
          if (volumes.size() > 1)
            {
              gmsh::vectorpair                fragments;
              std::vector<gmsh::vectorpair> map;
              gmsh::model::occ::fragment({volumes[0]}, gmsh::vectorpair(volumes.begin() + 1, volumes.end()),
                                         fragments, map);
            }
          gmsh::model::occ::synchronize();
          gmsh::option::setNumber("Mesh.MeshSizeMax", mesh_size);
          gmsh::option::setNumber("Mesh.MeshSizeMin", 0.5 * mesh_size);
          gmsh::model::mesh::generate(2);
        }
      catch (...)
        {
          throw InputError("bubble cluster: gmsh failed: " + GmshSession::last_error("unknown error"));
        }

      std::unordered_map<std::size_t, unsigned int> index;
      {
        std::vector<std::size_t> tags;
        std::vector<double>      x, parametric;
        gmsh::model::mesh::getNodes(tags, x, parametric);
        for (unsigned int i = 0; i < tags.size(); ++i)
          {
            index[tags[i]] = mesh.vertices.size();
            mesh.vertices.emplace_back(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
          }
      }
      // Each fragment surface separates two regions; probing just behind
      // and in front of one of its triangles tells which. A surface with
      // the same bubble on both sides (inside an overlap) is no film.
      gmsh::vectorpair surfaces;
      gmsh::model::getEntities(surfaces, 2);
      for (const auto &[dim, tag] : surfaces)
        {
          std::vector<std::size_t> element_tags, nodes;
          gmsh::model::mesh::getElementsByType(2, element_tags, nodes, tag);
          if (nodes.empty())
            continue;
          const auto &p = mesh.vertices;
          const std::array<unsigned int, 3> first{{index.at(nodes[0]), index.at(nodes[1]), index.at(nodes[2])}};
          dealii::Tensor<1, 3> n = dealii::cross_product_3d(p[first[1]] - p[first[0]], p[first[2]] - p[first[0]]);
          n /= n.norm();
          const dealii::Point<3> c = (p[first[0]] + p[first[1]] + p[first[2]]) / 3.;
          const double           probe = 1e-3 * mesh_size;
          const std::array<int, 2> regions{{region_at(spheres, c - probe * n), region_at(spheres, c + probe * n)}};
          if (regions[0] == regions[1])
            continue;
          for (unsigned int e = 0; e + 3 <= nodes.size(); e += 3)
            {
              mesh.triangles.push_back({{index.at(nodes[e]), index.at(nodes[e + 1]), index.at(nodes[e + 2])}});
              mesh.regions.push_back(regions);
            }
        }
      return mesh;
    }

  private:
    std::vector<Sphere> spheres;
    double              mesh_size = 0.005;
  };

  LAMELLA_REGISTER(MeshSource, BubbleClusterSource, "bubble cluster",
                   "spheres fused by gmsh into a labelled foam, subsection Bubble cluster.")
} // namespace lamella
