// The 3D target block and its contact surface, shared by the oblique-impact
// model (three_d/impact_3d.cc) and the multi-impact patch
// (patch/patch_model.cc): the graded octree mesh, the dofs and constraints,
// the surface nodes a shot may touch, the normal contact rule and the end of
// contact inside the last time step.
//
// Mesh: the box [p0, p1] in a few coarse cubes of edge 2^K h, refined K times
// where a cell of edge s lies within 'layers' x s of the fine box
// [fine_lo, fine_hi] (and s > 1.5 h): uniform cubes of edge h in the fine
// box, cubes doubling in size away from it, hanging nodes condensed by
// AffineConstraints.
// Normal contact at surface node i (rigid sphere, lower surface z_s):
//     g_i = z_s(X_i, Y_i) - u_z,i >= 0,  P_i = -f_int,z,i >= 0,  g_i P_i = 0,
// by a primal-dual active set: a free node enters when it penetrates
// (g_i < 0), an active one stays while it pushes (P_i > 0) or penetrates;
// late in a Newton loop (after 3 changes per surface node) a node that
// would change keeps its state (it flip-flops, its share of the force is
// round-off).
// End of contact inside the last step (as the axisymmetric model): F^(2/3)
// is linear in delta through the two last loaded states (a, b), so
//     delta_sep = d_b - F_b^(2/3) (d_a - d_b) / (F_a^(2/3) - F_b^(2/3)),
//     tau = (delta_sep - d_b) / v_b  in [0, t - t_b],
// and the impulse over tau of F_b (1 - s)^(3/2) is 0.4 F_b tau.
#ifndef USP_IMPACT_FE_CONTACT_BLOCK_H
#define USP_IMPACT_FE_CONTACT_BLOCK_H

#include <deal.II/base/index_set.h>
#include <deal.II/base/point.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/component_mask.h>
#include <deal.II/fe/mapping_q1.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>

#include <functional>
#include <map>
#include <utility>
#include <vector>

namespace usp::impact_fe
{
  /// Refines the box [p0, p1] (in 'repetitions' coarse cells, colorized
  /// boundary ids 0-5) K times towards the fine box [fine_lo, fine_hi].
  void make_graded_block(dealii::parallel::distributed::Triangulation<3> &triangulation,
                         const std::vector<unsigned int> &repetitions,
                         const dealii::Point<3> &p0,
                         const dealii::Point<3> &p1,
                         const dealii::Point<3> &fine_lo,
                         const dealii::Point<3> &fine_hi,
                         double h,
                         int K,
                         int layers);

  /// The vector-valued dofs (already distributed) of the block: owned and
  /// locally relevant index sets, hanging-node constraints, the Newton
  /// matrix on its sparsity pattern and the three translations (the AMG
  /// near-null space).
  struct BlockDofs
  {
    dealii::IndexSet owned, relevant;
    dealii::AffineConstraints<double> hanging;
    std::vector<std::vector<bool>> constant_modes;
  };
  void setup_block_dofs(const dealii::DoFHandler<3> &dof_handler,
                        MPI_Comm comm,
                        BlockDofs &dofs,
                        dealii::TrilinosWrappers::SparseMatrix &system_matrix);

  /// Homogeneous Dirichlet rows: every dof of 'keep' on the boundary 'id'
  /// whose component is in the mask and that is not a hanging node, added
  /// to 'rows' (value 0).
  void add_homogeneous_dirichlet(const dealii::DoFHandler<3> &dof_handler,
                                 dealii::types::boundary_id id,
                                 const dealii::ComponentMask &mask,
                                 const dealii::IndexSet &keep,
                                 const dealii::AffineConstraints<double> &hanging,
                                 std::map<dealii::types::global_dof_index, double> &rows);

  /// A surface node of the contact: its x, y, z dofs, reference position
  /// and whether this rank owns it (its z dof).
  struct ContactNode
  {
    dealii::types::global_dof_index dof[3];
    dealii::Point<3> x;
    bool owned;
  };
  /// The locally relevant, not hanging nodes of the face 'top_id' for which
  /// inside(x) holds, in the order of their z dofs.
  std::vector<ContactNode> contact_nodes(const dealii::DoFHandler<3> &dof_handler,
                                         dealii::types::boundary_id top_id,
                                         const dealii::IndexSet &owned,
                                         const dealii::AffineConstraints<double> &hanging,
                                         const std::function<bool(const dealii::Point<3> &)> &inside);

  /// The normal contact rule (see above): whether node i is active in this
  /// iteration; 'late' keeps a node's state.
  inline bool in_contact(bool contact, bool was_active, double gap, double P, bool late)
  {
    const bool now = contact && (was_active ? (P > 0 || gap < 0) : gap < 0);
    return late ? was_active : now;
  }

  /// The time tau (s) after the last loaded state b at which the contact
  /// ends, from the histories of time, force and penetration (their last
  /// entry the first unloaded state at time t) and the velocity v_b at b.
  double time_to_separation(const std::vector<double> &time_s,
                            const std::vector<double> &force_N,
                            const std::vector<double> &penetration_m,
                            double v_b);
} // namespace usp::impact_fe

#endif
