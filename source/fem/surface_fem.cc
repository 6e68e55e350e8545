#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/parallel.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/numerics/vector_tools.h>

#include <lamella/base/errors.h>
#include <lamella/fem/surface_fem.h>

namespace lamella
{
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
    mass.reinit(sparsity);
    stiffness.reinit(sparsity);

    // Each triangle's 3x3 entries as positions in the pattern's values,
    // and the corners at each vertex (for a race-free row-wise sum).
    entry.resize(9 * n_cells());
    corner_begin.assign(n_dofs() + 1, 0);
    for (unsigned int t = 0; t < n_cells(); ++t)
      for (unsigned int k = 0; k < 3; ++k)
        {
          ++corner_begin[mesh.triangles[t][k] + 1];
          for (unsigned int j = 0; j < 3; ++j)
            entry[9 * t + 3 * k + j] = sparsity(mesh.triangles[t][k], mesh.triangles[t][j]);
        }
    for (unsigned int i = 0; i < n_dofs(); ++i)
      corner_begin[i + 1] += corner_begin[i];
    corner.resize(3 * n_cells());
    std::vector<unsigned int> fill(corner_begin.begin(), corner_begin.end() - 1);
    for (unsigned int t = 0; t < n_cells(); ++t)
      for (unsigned int k = 0; k < 3; ++k)
        corner[fill[mesh.triangles[t][k]]++] = 3 * t + k;
    assemble();
  }

  void SurfaceFEM::move_vertices()
  {
    const auto &x = surface->vertices;
    if (sheets)
      for (unsigned int v = 0; v < sheets->mesh.n_vertices(); ++v)
        sheets->mesh.vertices[v] = x[master_of(v)];
    for (const auto &cell : tria.active_cell_iterators())
      for (unsigned int k = 0; k < 3; ++k)
        cell->vertex(k) = x[master_of(cell->vertex_index(k))];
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
    const unsigned int nt = n_cells();
    area.resize(nt);
    normal.resize(nt);
    grad_phi.resize(nt);
    mass_values.assign(sparsity.n_nonzero_elements(), 0.);
    stiffness_values.assign(sparsity.n_nonzero_elements(), 0.);

    // P1 on a flat triangle, in closed form (what FEValues computes, at a
    // tenth of the cost, which matters once the surface moves every step):
    // grad phi_k = n x (x_{k+2} - x_{k+1}) / 2|T|, K_ij = |T| grad phi_i .
    // grad phi_j, M_ij = |T| (1 + delta_ij) / 12.
    dealii::parallel::apply_to_subranges(
      0u, nt,
      [this](unsigned int begin, unsigned int end) {
        const auto &x = surface->vertices;
        for (unsigned int t = begin; t < end; ++t)
          {
            const auto   &v = surface->triangles[t];
            const Tangent n = dealii::cross_product_3d(x[v[1]] - x[v[0]], x[v[2]] - x[v[0]]);
            const double  twice_area = n.norm();
            area[t]                  = 0.5 * twice_area;
            normal[t]                = n / twice_area;
            for (unsigned int k = 0; k < 3; ++k)
              grad_phi[t][k] = dealii::cross_product_3d(normal[t], x[v[(k + 2) % 3]] - x[v[(k + 1) % 3]]) / twice_area;
          }
      },
      1024);

    // Summed row by row (each row only from its own corners: no races),
    // into the values of the fixed sparsity pattern.
    dealii::parallel::apply_to_subranges(
      0u, n_dofs(),
      [this](unsigned int begin, unsigned int end) {
        for (unsigned int i = begin; i < end; ++i)
          for (unsigned int c = corner_begin[i]; c < corner_begin[i + 1]; ++c)
            {
              const unsigned int t = corner[c] / 3, k = corner[c] % 3;
              for (unsigned int j = 0; j < 3; ++j)
                {
                  const unsigned int e = entry[9 * t + 3 * k + j];
                  mass_values[e] += area[t] * (k == j ? 2. : 1.) / 12;
                  stiffness_values[e] += area[t] * (grad_phi[t][k] * grad_phi[t][j]);
                }
            }
      },
      1024);
    dealii::parallel::apply_to_subranges(
      0u, n_dofs(),
      [this](unsigned int begin, unsigned int end) {
        for (unsigned int i = begin; i < end; ++i)
          {
            // Matrix iterators walk a row in the pattern's storage order.
            std::size_t e = sparsity.begin(i)->global_index();
            for (auto m = mass.begin(i), k = stiffness.begin(i); m != mass.end(i); ++m, ++k, ++e)
              {
                m->value() = mass_values[e];
                k->value() = stiffness_values[e];
              }
          }
      },
      1024);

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
