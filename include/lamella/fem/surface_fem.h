#pragma once

#include <deal.II/base/function.h>
#include <deal.II/base/tensor.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/mapping_fe.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/sparse_matrix.h>
#include <deal.II/lac/sparsity_pattern.h>
#include <deal.II/lac/vector.h>

#include <lamella/mesh/junction_graph.h>
#include <lamella/mesh/sheets.h>
#include <lamella/mesh/surface_mesh.h>

#include <array>
#include <set>
#include <vector>

namespace lamella
{
  using Vector  = dealii::Vector<double>;
  using Tangent = dealii::Tensor<1, 3>;

  /// P1 thickness-like fields and P0 tangent fields on a triangulated
  /// surface (MODEL.md section 1). Degree of freedom i is mesh vertex i, cell
  /// t is mesh triangle t. Assembled once per mesh (both cores), used by
  /// every stage.
  ///
  /// A foam (a mesh with Plateau borders) goes to deal.II as manifold sheets
  /// (MODEL.md section 5): the DoFHandler lives on the sheets, where every
  /// junction vertex has one copy per film; AffineConstraints glue each copy
  /// to its master (copy = master), and the operators are condensed onto the
  /// masters, i.e. onto the model's vertices. So P1 fields stay continuous
  /// across a junction, the assembled K is the non-manifold Laplacian (the
  /// sum over all films at a junction), and every stage sees one value per
  /// model vertex as on a manifold mesh. A manifold mesh builds no sheets,
  /// constraints or junction graph.
  class SurfaceFEM
  {
  public:
    explicit SurfaceFEM(const SurfaceMesh &mesh);

    const SurfaceMesh                   &mesh() const { return *surface; }
    /// deal.II's side: the sheets' triangulation and P1 DoFHandler (sheet
    /// dof = sheet vertex; the first n_dofs() are the model's vertices).
    const dealii::Triangulation<2, 3>   &triangulation() const { return tria; }
    const dealii::DoFHandler<2, 3>      &dof_handler() const { return dofs; }
    /// copy = master for every junction copy (empty on a manifold mesh).
    const dealii::AffineConstraints<double> &constraints() const { return glue; }
    unsigned int n_sheet_dofs() const { return dofs.n_dofs(); }
    /// The model vertex a sheet vertex copies (itself below n_dofs()).
    unsigned int master_of(unsigned int sheet_vertex) const
    {
      return sheet_vertex < n_dofs() ? sheet_vertex : master[sheet_vertex - n_dofs()];
    }
    /// A field on the model's vertices as a sheet-dof vector (copies set
    /// from their masters by the constraints), for DataOut and deal.II's
    /// error integration.
    void to_sheets(const Vector &field, Vector &sheet_field) const;

    /// The foam's structure, or null on a manifold mesh.
    const SheetSplit    *sheet_split() const { return sheets.get(); }
    const JunctionGraph *junctions() const { return junction_graph.get(); }
    /// The mesh deal.II and the tracer see: the sheets of a foam, else the mesh.
    const SurfaceMesh   &sheet_mesh() const { return sheets ? sheets->mesh : *surface; }
    const dealii::Mapping<2, 3>         &mapping() const { return *map; }
    const dealii::SparsityPattern       &sparsity_pattern() const { return sparsity; }
    /// P1 degrees of freedom: one per model vertex.
    unsigned int n_dofs() const { return surface->n_vertices(); }
    unsigned int n_cells() const { return tria.n_active_cells(); }

    /// Consistent P1 mass M, lumped (barycentric) mass diag, stiffness K
    /// (the cotangent Laplace-Beltrami).
    const dealii::SparseMatrix<double> &mass_matrix() const { return mass; }
    const Vector                       &lumped_mass() const { return lumped; }
    const dealii::SparseMatrix<double> &stiffness_matrix() const { return stiffness; }

    /// G: P1 -> P0, the gradient in each triangle's plane.
    void gradient(const Vector &field, std::vector<Tangent> &grad) const;
    /// D(w)_i = -sum_T |T| w_T . grad(phi_i)|_T; D = -G^T A, D G = -K.
    void divergence(const std::vector<Tangent> &w, Vector &out) const;

    const std::vector<double>  &cell_areas() const { return area; }
    const std::vector<Tangent> &cell_normals() const { return normal; }
    const std::array<Tangent, 3> &shape_gradients(unsigned int cell) const
    {
      return grad_phi[cell];
    }
    const std::array<unsigned int, 3> &cell_dofs(unsigned int cell) const
    {
      return surface->triangles[cell];
    }

    double total_area() const;
    /// (1/3) sum_T |T| x_T . n_T: exact for the polyhedron when it is closed.
    double enclosed_volume() const;
    /// int f dA = 1^T M f.
    double integrate(const Vector &field) const;

    /// Nodal interpolation of f at the vertices.
    void interpolate(const dealii::Function<3> &f, Vector &field) const;
    /// || field - f ||_{L2(surface)}, by quadrature of degree 4.
    double l2_error(const Vector &field, const dealii::Function<3> &f) const;

    /// Vertices on wires with any of the given ids (all wires if empty).
    std::vector<unsigned int>
    wire_vertices(const std::set<dealii::types::boundary_id> &ids) const;
    /// Vertices on Plateau borders (empty on a manifold mesh).
    std::vector<unsigned int> border_vertices() const;

    /// Recomputes M, K, areas, normals and gradients from the current vertex
    /// positions (same connectivity), on all cores; the sparsity pattern
    /// and where each triangle's entries go are kept.
    void assemble();

    /// After the model mesh's vertices moved: moves the triangulation's
    /// (and the sheets') vertices in place to match, then assemble().
    void move_vertices();

  private:
    const SurfaceMesh                         *surface;
    std::unique_ptr<SheetSplit>                sheets;
    std::unique_ptr<JunctionGraph>             junction_graph;
    std::vector<unsigned int>                  master; ///< of the copies, n_dofs() onwards
    dealii::AffineConstraints<double>          glue;
    dealii::Triangulation<2, 3>                tria;
    dealii::FE_SimplexP<2, 3>                  fe;
    std::unique_ptr<dealii::MappingFE<2, 3>>   map;
    dealii::DoFHandler<2, 3>                   dofs;
    dealii::SparsityPattern                    sparsity;
    dealii::SparseMatrix<double>               mass, stiffness;
    Vector                                     lumped;
    std::vector<double>                        area;
    std::vector<Tangent>                       normal;
    std::vector<std::array<Tangent, 3>>        grad_phi;
    /// Assembly: triangle t's entry (k, j) at position entry[9t + 3k + j]
    /// of the pattern's values; corners (3t + k) of vertex i at
    /// corner[corner_begin[i] ..].
    std::vector<unsigned int>                  entry, corner_begin, corner;
    std::vector<double>                        mass_values, stiffness_values;
  };
} // namespace lamella
