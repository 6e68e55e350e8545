#include <deal.II/base/patterns.h>
#include <deal.II/base/utilities.h>
#include <deal.II/lac/vector.h>

#include <lamella/mesh/generators.h>
#include <lamella/mesh/mesh_source.h>
#include <lamella/mesh/readers.h>
#include <lamella/mesh/region_labels.h>

#include <cmath>
#include <filesystem>

namespace lamella
{
  namespace
  {
    dealii::Tensor<1, 3> parse_vector(Parameters &prm, const std::string &entry)
    {
      const auto parts = prm.get_list(entry);
      if (parts.size() != 3)
        prm.fail(entry, "expected three comma-separated numbers");
      dealii::Tensor<1, 3> v;
      for (unsigned int d = 0; d < 3; ++d)
        v[d] = dealii::Utilities::string_to_double(parts[d]);
      return v;
    }

    const char *vector_pattern = "three numbers x, y, z";
  } // namespace

  /// A flat rectangle in any orientation, e.g. a vertical film on a frame.
  class RectangleSource : public MeshSource
  {
  public:
    static void declare_parameters(dealii::ParameterHandler &prm)
    {
      prm.enter_subsection("Rectangle");
      prm.declare_entry("Origin", "0, 0, 0",
                        dealii::Patterns::List(dealii::Patterns::Double(), 3, 3),
                        std::string("Corner of the rectangle [m]; ") + vector_pattern + ".");
      prm.declare_entry("First edge", "0.1, 0, 0",
                        dealii::Patterns::List(dealii::Patterns::Double(), 3, 3),
                        "Edge vector from the origin along the first side [m].");
      prm.declare_entry("Second edge", "0, 0, 0.1",
                        dealii::Patterns::List(dealii::Patterns::Double(), 3, 3),
                        "Edge vector from the origin along the second side [m] "
                        "(the default makes a vertical film).");
      prm.declare_entry("Subdivisions", "16, 16",
                        dealii::Patterns::List(dealii::Patterns::Integer(1, 100000), 2, 2),
                        "Squares along the first and second edge (two triangles each).");
      prm.declare_entry("Wire ids", "1, 1, 1, 1",
                        dealii::Patterns::List(dealii::Patterns::Integer(0, 255), 4, 4),
                        "Wire (boundary) ids of the four sides, in the order: the first "
                        "edge itself, the side opposite the second edge, the side "
                        "opposite the first edge, the second edge itself.");
      prm.leave_subsection();
    }

    void parse_parameters(Parameters &prm) override
    {
      Subsection s(prm, "Rectangle");
      origin = dealii::Point<3>(parse_vector(prm, "Origin"));
      edge_u = parse_vector(prm, "First edge");
      edge_v = parse_vector(prm, "Second edge");
      if (dealii::cross_product_3d(edge_u, edge_v).norm() <=
          1e-12 * edge_u.norm() * edge_v.norm())
        prm.fail("Second edge", "the two edges are parallel or zero");
      const auto n = prm.get_list("Subdivisions");
      n_u          = std::stoi(n[0]);
      n_v          = std::stoi(n[1]);
      const auto ids = prm.get_list("Wire ids");
      for (unsigned int k = 0; k < 4; ++k)
        side_ids[k] = std::stoi(ids[k]);
    }

    SurfaceMesh create() const override
    {
      return rectangle(origin, edge_u, edge_v, n_u, n_v, side_ids);
    }

  private:
    dealii::Point<3>                           origin;
    dealii::Tensor<1, 3>                       edge_u, edge_v;
    unsigned int                               n_u = 1, n_v = 1;
    std::array<dealii::types::boundary_id, 4> side_ids{};
  };

  /// A geodesic sphere, the closed bubble.
  class IcosphereSource : public MeshSource
  {
  public:
    static void declare_parameters(dealii::ParameterHandler &prm)
    {
      prm.enter_subsection("Icosphere");
      prm.declare_entry("Center", "0, 0, 0",
                        dealii::Patterns::List(dealii::Patterns::Double(), 3, 3),
                        "Centre of the sphere [m].");
      prm.declare_entry("Radius", "0.05", dealii::Patterns::Double(0),
                        "Radius [m].");
      prm.declare_entry("Refinement level", "4", dealii::Patterns::Integer(0, 10),
                        "Level L: each icosahedron edge split into 2^L parts, "
                        "10*4^L+2 vertices (L=4: 2562, L=6: 40962, L=8: 655362).");
      prm.declare_entry("Subdivisions", "0", dealii::Patterns::Integer(0, 4000),
                        "If > 0: each icosahedron edge split into this many parts "
                        "instead (any f, 10 f^2 + 2 vertices; f = 320 gives 1,024,002).");
      prm.leave_subsection();
    }

    void parse_parameters(Parameters &prm) override
    {
      Subsection s(prm, "Icosphere");
      center = dealii::Point<3>(parse_vector(prm, "Center"));
      radius = prm.get_positive("Radius");
      const unsigned int subdivisions = prm.get_integer("Subdivisions");
      frequency = subdivisions > 0 ? subdivisions : 1u << prm.get_integer("Refinement level");
    }

    SurfaceMesh create() const override
    {
      return icosphere(center, radius, frequency);
    }

  private:
    dealii::Point<3> center;
    double           radius    = 1;
    unsigned int     frequency = 1;
  };

  /// A mesh file: gmsh .geo (meshed by gmsh) or .msh, or Wavefront .obj.
  class FileSource : public MeshSource
  {
  public:
    static void declare_parameters(dealii::ParameterHandler &prm)
    {
      prm.enter_subsection("File");
      prm.declare_entry("File name", "", dealii::Patterns::Anything(),
                        "Path of a .geo, .msh or .obj file, relative to the working "
                        "directory or to the parameter file's folder. gmsh physical "
                        "curve tags become wire ids.");
      prm.declare_entry("Scale", "1", dealii::Patterns::Double(0),
                        "Factor applied to the coordinates (e.g. 0.001 for a mesh in mm).");
      prm.declare_entry("Mesh size factor", "1", dealii::Patterns::Double(0),
                        "For a .geo: gmsh's element sizes times this (Mesh.MeshSizeFactor), e.g. "
                        "0.5, 0.25 for a convergence study with the wires meshed exactly.");
      prm.declare_entry("Face labels", "", dealii::Patterns::Anything(),
                        "For an .obj foam: a face-label file (the authors' format: the number "
                        "of regions, the number of faces, then one line 'a b' per face in the "
                        "OBJ's order, the face's normal pointing out of region a into b; 0 is "
                        "the outside air; bubbles numbered 1..N without gaps; no lines beyond "
                        "the declared faces). Empty: no labels (a manifold surface). gmsh files "
                        "label their surfaces by physical surfaces named 'regions A B' (a "
                        "malformed one, 'regions 1', is refused).");
      prm.leave_subsection();
    }

    void parse_parameters(Parameters &prm) override
    {
      Subsection s(prm, "File");
      file_name = prm.resolve_path(prm.get("File name"));
      if (file_name.empty())
        prm.fail("File name", "no mesh file given");
      if (!std::filesystem::is_regular_file(file_name))
        prm.fail("File name", "no such file");
      scale = prm.get_positive("Scale");
      size_factor = prm.get_positive("Mesh size factor");
      labels_name = prm.resolve_path(prm.get("Face labels"));
      if (!labels_name.empty() && !std::filesystem::is_regular_file(labels_name))
        prm.fail("Face labels", "no such file");
      if (!labels_name.empty() && std::filesystem::path(file_name).extension() != ".obj")
        prm.fail("Face labels", "face-label files go with .obj meshes (gmsh files name physical surfaces)");
    }

    SurfaceMesh create() const override
    {
      SurfaceMesh mesh = read_mesh(file_name, size_factor);
      if (!labels_name.empty())
        mesh.regions = read_face_labels(labels_name, mesh.n_triangles());
      for (auto &v : mesh.vertices)
        v *= scale;
      validate_and_orient(mesh, file_name);
      return mesh;
    }

  private:
    std::string file_name, labels_name;
    double      scale = 1, size_factor = 1;
  };

  LAMELLA_REGISTER(MeshSource, RectangleSource, "rectangle",
                   "a flat rectangle, subsection Rectangle.")
  LAMELLA_REGISTER(MeshSource, IcosphereSource, "icosphere",
                   "a geodesic sphere, subsection Icosphere.")
  LAMELLA_REGISTER(MeshSource, FileSource, "file",
                   "a gmsh .geo/.msh or Wavefront .obj file, subsection File.")

  void declare_mesh_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("Mesh");
    prm.declare_entry("Source", "rectangle",
                      dealii::Patterns::Selection(Registry<MeshSource>::names()),
                      "Where the surface comes from." +
                        Registry<MeshSource>::documentation());
    prm.declare_entry("Displacement", "0; 0; 0", dealii::Patterns::Anything(),
                      "Moves every vertex of the mesh as made (and refined) by this vector [m]: "
                      "three muParser expressions of x, y, z separated by ';' (e.g. a deformed "
                      "bubble, or a shape perturbation to watch relax). Constants from Initial "
                      "conditions/Function constants.");
    prm.declare_entry("Global refinements", "0", dealii::Patterns::Integer(0, 12),
                      "Times every triangle is split into four after the mesh is "
                      "made (flat splits: new vertices are not projected).");
    Registry<MeshSource>::declare_all(prm);
    prm.leave_subsection();
  }

  SurfaceMesh create_mesh(Parameters &prm)
  {
    Subsection  s(prm, "Mesh");
    auto        source = Registry<MeshSource>::create(prm.get("Source"));
    source->parse_parameters(prm);
    SurfaceMesh mesh = source->create();
    validate_and_orient(mesh, "mesh source '" + prm.get("Source") + "'");
    if (const unsigned int times = prm.get_integer("Global refinements"); times > 0)
      {
        refine_uniformly(mesh, times);
        validate_and_orient(mesh, "refined mesh");
      }
    // Every closed component is a bubble (its air volume is what normal
    // motion keeps); a foam comes labelled.
    label_components(mesh);
    if (!is_zero_expression(prm.get("Displacement")))
      {
        std::map<std::string, double> constants;
        prm.leave(); // Mesh -> Initial conditions -> Mesh
        {
          Subsection c(prm, "Initial conditions");
          constants = parse_constants(prm, "Function constants");
        }
        prm.enter("Mesh");
        const auto   displacement = parse_expression(prm, "Displacement", constants, 3);
        dealii::Vector<double> d(3);
        for (auto &x : mesh.vertices)
          {
            displacement->vector_value(x, d);
            for (unsigned int k = 0; k < 3; ++k)
              x[k] += d[k];
          }
        try
          {
            validate_and_orient(mesh, "displaced mesh");
          }
        catch (const InputError &e)
          {
            prm.fail("Displacement", e.what());
          }
      }
    return mesh;
  }
} // namespace lamella
