#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/work_stream.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/numerics/vector_tools.h>

#include <lamella/base/errors.h>
#include <lamella/fem/surface_fem.h>

namespace lamella
{
  namespace
  {
    struct Scratch
    {
      Scratch(const dealii::Mapping<2, 3> &mapping, const dealii::FiniteElement<2, 3> &fe,
              const dealii::Quadrature<2> &quadrature)
        : fe_values(mapping, fe, quadrature,
                    dealii::update_values | dealii::update_gradients |
                      dealii::update_JxW_values | dealii::update_normal_vectors)
      {}
      Scratch(const Scratch &other)
        : fe_values(other.fe_values.get_mapping(), other.fe_values.get_fe(),
                    other.fe_values.get_quadrature(), other.fe_values.get_update_flags())
      {}
      dealii::FEValues<2, 3> fe_values;
    };

    struct Copy
    {
      dealii::FullMatrix<double>                   mass = dealii::FullMatrix<double>(3, 3);
      dealii::FullMatrix<double>                   stiffness = dealii::FullMatrix<double>(3, 3);
      std::vector<dealii::types::global_dof_index> dof_indices = std::vector<dealii::types::global_dof_index>(3);
    };
  } // namespace

  SurfaceFEM::SurfaceFEM(const SurfaceMesh &mesh)
    : surface(&mesh), fe(1), map(std::make_unique<dealii::MappingFE<2, 3>>(dealii::FE_SimplexP<2, 3>(1)))
  {
    const EdgeIncidence edges(mesh);
    if (has_non_manifold_edges(edges))
      {
        sheets         = std::make_unique<SheetSplit>(split_into_sheets(mesh, edges));
        junction_graph = std::make_unique<JunctionGraph>(mesh);
        master.assign(sheets->master.begin() + mesh.n_vertices(), sheets->master.end());
      }
    const SurfaceMesh &sheet = sheet_mesh();
    build_triangulation(sheet, tria);
    dofs.reinit(tria);
    dofs.distribute_dofs(fe);

    // Tie dof i to sheet vertex i, so the model's mesh and the FE fields
    // share their numbering (the masters come first).
    std::vector<dealii::types::global_dof_index> vertex_of(dofs.n_dofs());
    std::vector<dealii::types::global_dof_index> cell_dofs(3);
    for (const auto &cell : dofs.active_cell_iterators())
      {
        const unsigned int t = cell->active_cell_index();
        cell->get_dof_indices(cell_dofs);
        for (unsigned int k = 0; k < 3; ++k)
          {
            AssertThrow(cell->vertex_index(k) == sheet.triangles[t][k],
                        dealii::ExcMessage("triangulation does not follow the mesh order"));
            vertex_of[cell_dofs[k]] = cell->vertex_index(k);
          }
      }
    dofs.renumber_dofs(vertex_of);

    // The glue: each junction copy equals its master.
    for (unsigned int c = 0; c < master.size(); ++c)
      {
        glue.add_line(n_dofs() + c);
        glue.add_entry(n_dofs() + c, master[c], 1.);
      }
    glue.close();

    // The operators live on the masters: the condensed pattern of the
    // sheets' couplings.
    dealii::DynamicSparsityPattern dsp(n_dofs());
    for (const auto &tri : mesh.triangles)
      for (const unsigned int i : tri)
        for (const unsigned int j : tri)
          dsp.add(i, j);
    sparsity.copy_from(dsp);
    assemble();
  }

  void SurfaceFEM::to_sheets(const Vector &field, Vector &sheet_field) const
  {
    sheet_field.reinit(n_sheet_dofs());
    for (unsigned int i = 0; i < n_dofs(); ++i)
      sheet_field[i] = field[i];
    glue.distribute(sheet_field);
  }

  void SurfaceFEM::assemble()
  {
    mass.reinit(sparsity);
    stiffness.reinit(sparsity);
    area.assign(n_cells(), 0.);
    normal.assign(n_cells(), Tangent());
    grad_phi.assign(n_cells(), {});

    const auto worker = [this](const typename dealii::DoFHandler<2, 3>::active_cell_iterator &cell,
                               Scratch &scratch, Copy &copy) {
      auto &fv = scratch.fe_values;
      fv.reinit(cell);
      const unsigned int t = cell->active_cell_index();
      copy.mass      = 0;
      copy.stiffness = 0;
      double cell_area = 0;
      for (unsigned int q = 0; q < fv.n_quadrature_points; ++q)
        {
          cell_area += fv.JxW(q);
          for (unsigned int i = 0; i < 3; ++i)
            for (unsigned int j = 0; j < 3; ++j)
              {
                copy.mass(i, j) += fv.shape_value(i, q) * fv.shape_value(j, q) * fv.JxW(q);
                copy.stiffness(i, j) += fv.shape_grad(i, q) * fv.shape_grad(j, q) * fv.JxW(q);
              }
        }
      // P1 on flat triangles: gradients and normal are constant per cell.
      area[t]   = cell_area;
      normal[t] = fv.normal_vector(0);
      for (unsigned int i = 0; i < 3; ++i)
        grad_phi[t][i] = fv.shape_grad(i, 0);
      // Condensed onto the masters: copy = master with weight 1.
      cell->get_dof_indices(copy.dof_indices);
      for (auto &d : copy.dof_indices)
        d = master_of(d);
    };
    const auto copier = [this](const Copy &copy) {
      for (unsigned int i = 0; i < 3; ++i)
        for (unsigned int j = 0; j < 3; ++j)
          {
            mass.add(copy.dof_indices[i], copy.dof_indices[j], copy.mass(i, j));
            stiffness.add(copy.dof_indices[i], copy.dof_indices[j], copy.stiffness(i, j));
          }
    };
    dealii::WorkStream::run(dofs.begin_active(), dofs.end(), worker, copier,
                            Scratch(*map, fe, dealii::QGaussSimplex<2>(2)), Copy());

    lumped.reinit(n_dofs());
    for (unsigned int i = 0; i < n_dofs(); ++i)
      for (auto it = mass.begin(i); it != mass.end(i); ++it)
        lumped[i] += it->value();
  }

  void SurfaceFEM::gradient(const Vector &field, std::vector<Tangent> &grad) const
  {
    grad.resize(n_cells());
    for (unsigned int t = 0; t < n_cells(); ++t)
      {
        const auto &v = surface->triangles[t];
        grad[t] = field[v[0]] * grad_phi[t][0] + field[v[1]] * grad_phi[t][1] +
                  field[v[2]] * grad_phi[t][2];
      }
  }

  void SurfaceFEM::divergence(const std::vector<Tangent> &w, Vector &out) const
  {
    out.reinit(n_dofs());
    for (unsigned int t = 0; t < n_cells(); ++t)
      for (unsigned int k = 0; k < 3; ++k)
        out[surface->triangles[t][k]] -= area[t] * (w[t] * grad_phi[t][k]);
  }

  double SurfaceFEM::total_area() const
  {
    double sum = 0;
    for (const double a : area)
      sum += a;
    return sum;
  }

  double SurfaceFEM::enclosed_volume() const
  {
    double volume = 0;
    for (unsigned int t = 0; t < n_cells(); ++t)
      {
        const auto &v = surface->triangles[t];
        const auto  centroid =
          (surface->vertices[v[0]] + surface->vertices[v[1]] + surface->vertices[v[2]]) / 3.;
        volume += area[t] * (centroid * normal[t]) / 3.;
      }
    return volume;
  }

  double SurfaceFEM::integrate(const Vector &field) const
  {
    return lumped * field;
  }

  void SurfaceFEM::interpolate(const dealii::Function<3> &f, Vector &field) const
  {
    field.reinit(n_dofs());
    for (unsigned int i = 0; i < n_dofs(); ++i)
      field[i] = f.value(surface->vertices[i]);
  }

  double SurfaceFEM::l2_error(const Vector &field, const dealii::Function<3> &f) const
  {
    Vector sheet_field;
    to_sheets(field, sheet_field);
    Vector cellwise(n_cells());
    dealii::VectorTools::integrate_difference(*map, dofs, sheet_field, f, cellwise,
                                              dealii::QGaussSimplex<2>(3),
                                              dealii::VectorTools::L2_norm);
    return dealii::VectorTools::compute_global_error(tria, cellwise,
                                                     dealii::VectorTools::L2_norm);
  }

  std::vector<unsigned int>
  SurfaceFEM::wire_vertices(const std::set<dealii::types::boundary_id> &ids) const
  {
    std::vector<bool> on(n_dofs(), false);
    for (const auto &w : surface->wire_edges)
      if (ids.empty() || ids.count(w.id))
        on[w.vertices[0]] = on[w.vertices[1]] = true;
    std::vector<unsigned int> out;
    for (unsigned int i = 0; i < n_dofs(); ++i)
      if (on[i])
        out.push_back(i);
    return out;
  }

  std::vector<unsigned int> SurfaceFEM::border_vertices() const
  {
    std::vector<bool> on(n_dofs(), false);
    if (junction_graph)
      for (const auto &b : junction_graph->border_edges)
        on[b.vertices[0]] = on[b.vertices[1]] = true;
    std::vector<unsigned int> out;
    for (unsigned int i = 0; i < n_dofs(); ++i)
      if (on[i])
        out.push_back(i);
    return out;
  }
} // namespace lamella
