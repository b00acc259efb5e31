// The cell residual and tangent of the 3D small-strain solid, shared by the
// oblique-impact model (three_d/) and the multi-impact patch (patch/).
//
// Shape function i has component c_i and gradient g_i; its strain is
//     eps_i = sym(e_ci (x) g_i) + d_i / 3 1,
// with d_i = 0 for the pointwise volumetric strain (full integration) and
// d_i = vbar_i - g_i[c_i] for the cell mean (B-bar, mean dilatation),
// vbar_i = (1/|K|) int_K g_i[c_i] dV. So at a quadrature point
//     eps(u) = sym(grad u) + (theta_bar - tr grad u) / 3 1,  theta_bar = sum_i u_i vbar_i,
// and the cell contributions are
//     f_i  = sum_q sigma_q : eps_i,q w_q,
//     K_ij = sum_q eps_i,q : C_q : eps_j,q w_q,
// sigma_q and C_q = d sigma / d eps from the material at point q. The cell
// mean removes the volumetric locking of Q1 hexahedra in plastic flow
// (docs/theory_impact_3d.md, section 2a).
#ifndef USP_IMPACT_FE_SOLID_CELL_H
#define USP_IMPACT_FE_SOLID_CELL_H

#include <deal.II/fe/fe.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/vector.h>

#include <array>
#include <functional>
#include <vector>

#include "impact_fe/j2_plasticity.h"

namespace usp::impact_fe
{
  // The material at quadrature point q of the cell: the stress at strain eps,
  // and its tangent d sigma / d eps in 'tangent'.
  using CellStress = std::function<Tensor2(unsigned int q, const Tensor2 &eps, Tensor4 &tangent)>;

  class SolidCell
  {
  public:
    // fe: the vector-valued element (3 components).
    SolidCell(const dealii::FiniteElement<3> &fe, unsigned int n_q_points, bool mean_dilatation);

    // fe_values reinit'd on the cell, u_local the cell's displacement
    // coefficients; fills cell_f (f_i) and, if cell_matrix is not null, K_ij.
    void assemble(const dealii::FEValues<3> &fe_values,
                  const dealii::Vector<double> &u_local,
                  const CellStress &stress,
                  dealii::Vector<double> &cell_f,
                  dealii::FullMatrix<double> *cell_matrix);

  private:
    const unsigned int n, nq;
    std::vector<unsigned int> comp;
    const bool bbar;
    std::vector<dealii::Tensor<1, 3>> gq;
    std::vector<std::array<double, 9>> H;
    std::vector<double> vbar, dvol, Ai, Bj;
  };
} // namespace usp::impact_fe

#endif
