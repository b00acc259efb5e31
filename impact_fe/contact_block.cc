// The 3D target block and its contact surface (contact_block.h).
#include "impact_fe/contact_block.h"

#include <deal.II/base/function.h>
#include <deal.II/base/utilities.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/lac/trilinos_sparsity_pattern.h>
#include <deal.II/numerics/vector_tools.h>

#include <algorithm>
#include <cmath>

namespace usp::impact_fe
{
  using namespace dealii;

  void make_graded_block(parallel::distributed::Triangulation<3> &triangulation,
                         const std::vector<unsigned int> &repetitions,
                         const Point<3> &p0,
                         const Point<3> &p1,
                         const Point<3> &fine_lo,
                         const Point<3> &fine_hi,
                         double h,
                         int K,
                         int layers)
  {
    GridGenerator::subdivided_hyper_rectangle(triangulation, repetitions, p0, p1, true);
    const double half_width = 0.5 * (p1[0] - p0[0]);
    for (int level = 0; level < K; ++level)
      {
        for (const auto &cell : triangulation.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              const double s = cell->extent_in_direction(0);
              const auto bb  = cell->bounding_box().get_boundary_points();
              double d2      = 0;
              for (int k = 0; k < 3; ++k)
                {
                  const double gap = std::max({0.0, fine_lo[k] - bb.second[k], bb.first[k] - fine_hi[k]});
                  d2 += gap * gap;
                }
              if (std::sqrt(d2) < layers * s * (1 - 1e-9) + 1e-12 * half_width && s > 1.5 * h)
                cell->set_refine_flag();
            }
        triangulation.execute_coarsening_and_refinement();
      }
  }

  void setup_block_dofs(const DoFHandler<3> &dof_handler,
                        MPI_Comm comm,
                        BlockDofs &d,
                        TrilinosWrappers::SparseMatrix &system_matrix)
  {
    d.owned = dof_handler.locally_owned_dofs();
    DoFTools::extract_locally_relevant_dofs(dof_handler, d.relevant);
    d.hanging.clear();
    d.hanging.reinit(d.relevant);
    DoFTools::make_hanging_node_constraints(dof_handler, d.hanging);
    d.hanging.close();
    TrilinosWrappers::SparsityPattern sp(d.owned, d.owned, d.relevant, comm);
    DoFTools::make_sparsity_pattern(dof_handler, sp, d.hanging, false, Utilities::MPI::this_mpi_process(comm));
    sp.compress();
    system_matrix.reinit(sp);
    DoFTools::extract_constant_modes(dof_handler, ComponentMask(), d.constant_modes);
  }

  void add_homogeneous_dirichlet(const DoFHandler<3> &dof_handler,
                                 types::boundary_id id,
                                 const ComponentMask &mask,
                                 const IndexSet &keep,
                                 const AffineConstraints<double> &hanging,
                                 std::map<types::global_dof_index, double> &rows)
  {
    std::map<types::global_dof_index, double> bv;
    VectorTools::interpolate_boundary_values(
      MappingQ1<3>(), dof_handler, id, Functions::ZeroFunction<3>(3), bv, mask);
    for (const auto &kv : bv)
      if (keep.is_element(kv.first) && !hanging.is_constrained(kv.first))
        rows[kv.first] = 0;
  }

  std::vector<ContactNode> contact_nodes(const DoFHandler<3> &dof_handler,
                                         types::boundary_id top_id,
                                         const IndexSet &owned,
                                         const AffineConstraints<double> &hanging,
                                         const std::function<bool(const Point<3> &)> &inside)
  {
    const FiniteElement<3> &fe = dof_handler.get_fe();
    std::map<types::global_dof_index, Point<3>> support;
    DoFTools::map_dofs_to_support_points(MappingQ1<3>(), dof_handler, support);
    std::map<types::global_dof_index, ContactNode> nodes; // by z dof
    std::vector<types::global_dof_index> fdofs(fe.n_dofs_per_face());
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (!cell->is_artificial())
        for (const auto f : cell->face_indices())
          if (cell->face(f)->at_boundary() && cell->face(f)->boundary_id() == top_id)
            {
              cell->face(f)->get_dof_indices(fdofs);
              std::map<unsigned int, ContactNode> by_base;
              for (unsigned int i = 0; i < fdofs.size(); ++i)
                {
                  const auto ci                    = fe.face_system_to_component_index(i);
                  by_base[ci.second].dof[ci.first] = fdofs[i];
                }
              for (auto &kv : by_base)
                {
                  ContactNode n = kv.second;
                  n.x           = support.at(n.dof[2]);
                  n.owned       = owned.is_element(n.dof[2]);
                  if (inside(n.x) && !hanging.is_constrained(n.dof[2]))
                    nodes[n.dof[2]] = n;
                }
            }
    std::vector<ContactNode> out;
    for (const auto &kv : nodes)
      out.push_back(kv.second);
    return out;
  }

  double time_to_separation(const std::vector<double> &time_s,
                            const std::vector<double> &force_N,
                            const std::vector<double> &penetration_m,
                            double v_b)
  {
    const std::size_t nh = force_N.size();
    const double t_b = time_s[nh - 2], d_b = penetration_m[nh - 2], F_b = force_N[nh - 2];
    double tau = time_s.back() - t_b;
    if (nh >= 3 && force_N[nh - 3] > F_b && F_b > 0)
      {
        const double d_a = penetration_m[nh - 3], F_a = force_N[nh - 3];
        const double ka = std::pow(F_a, 2.0 / 3.0), kb = std::pow(F_b, 2.0 / 3.0);
        const double d_sep = d_b - kb * (d_a - d_b) / (ka - kb);
        if (v_b < 0)
          tau = std::min(std::max((d_sep - d_b) / v_b, 0.0), time_s.back() - t_b);
      }
    return tau;
  }
} // namespace usp::impact_fe
