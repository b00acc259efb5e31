// The 3D small-strain solid cell (solid_cell.h): residual and tangent, with
// the optional mean-dilatation volumetric strain.
#include "impact_fe/solid_cell.h"

namespace usp::impact_fe
{
  using namespace dealii;

  SolidCell::SolidCell(const FiniteElement<3> &fe, unsigned int n_q_points, bool mean_dilatation)
      : n(fe.n_dofs_per_cell())
      , nq(n_q_points)
      , comp(n)
      , bbar(mean_dilatation)
      , gq(n * nq)
      , H(n)
      , vbar(n)
      , dvol(n)
      , Ai(n)
      , Bj(n)
  {
    for (unsigned int i = 0; i < n; ++i)
      comp[i] = fe.system_to_component_index(i).first;
  }

  void SolidCell::assemble(const FEValues<3> &fe_values,
                           const Vector<double> &u_local,
                           const CellStress &stress,
                           Vector<double> &cell_f,
                           FullMatrix<double> *cell_matrix)
  {
    cell_f = 0;
    if (cell_matrix)
      *cell_matrix = 0;
    for (unsigned int q = 0; q < nq; ++q)
      for (unsigned int i = 0; i < n; ++i)
        gq[q * n + i] = fe_values.shape_grad_component(i, q, comp[i]);
    double theta_bar = 0;
    if (bbar)
      {
        double volume = 0;
        std::fill(vbar.begin(), vbar.end(), 0.0);
        for (unsigned int q = 0; q < nq; ++q)
          {
            volume += fe_values.JxW(q);
            for (unsigned int i = 0; i < n; ++i)
              vbar[i] += gq[q * n + i][comp[i]] * fe_values.JxW(q);
          }
        for (unsigned int i = 0; i < n; ++i)
          {
            vbar[i] /= volume;
            theta_bar += u_local(i) * vbar[i];
          }
      }
    double C[3][3][3][3];
    Tensor4 tangent;
    for (unsigned int q = 0; q < nq; ++q)
      {
        const double w              = fe_values.JxW(q);
        const Tensor<1, 3> *const g = &gq[q * n];
        Tensor<2, 3> grad_u;
        for (unsigned int i = 0; i < n; ++i)
          {
            grad_u[comp[i]] += u_local(i) * g[i];
            if (bbar)
              dvol[i] = vbar[i] - g[i][comp[i]];
          }
        Tensor2 eps = symmetrize(grad_u);
        if (bbar)
          {
            const double dt3 = (theta_bar - trace(grad_u)) / 3;
            for (int a = 0; a < 3; ++a)
              eps[a][a] += dt3;
          }
        const Tensor2 sigma   = stress(q, eps, tangent);
        const double tr_sigma = trace(sigma);
        for (unsigned int i = 0; i < n; ++i)
          {
            double fi = 0;
            for (int a = 0; a < 3; ++a)
              fi += sigma[comp[i]][a] * g[i][a];
            if (bbar)
              fi += tr_sigma * dvol[i] / 3;
            cell_f(i) += fi * w;
          }
        if (!cell_matrix)
          continue;
        for (int a = 0; a < 3; ++a)
          for (int bb = 0; bb < 3; ++bb)
            for (int c = 0; c < 3; ++c)
              for (int d = 0; d < 3; ++d)
                C[a][bb][c][d] = tangent[a][bb][c][d];
        // K_ij = g_i[a] C[c_i][a][c_j][b] g_j[b]
        for (unsigned int j = 0; j < n; ++j)
          for (int ci = 0; ci < 3; ++ci)
            for (int a = 0; a < 3; ++a)
              {
                const double *Cc = C[ci][a][comp[j]];
                H[j][3 * ci + a] = (Cc[0] * g[j][0] + Cc[1] * g[j][1] + Cc[2] * g[j][2]) * w;
              }
        FullMatrix<double> &K = *cell_matrix;
        for (unsigned int i = 0; i < n; ++i)
          {
            const int o = 3 * comp[i];
            for (unsigned int j = 0; j < n; ++j)
              K(i, j) += g[i][0] * H[j][o] + g[i][1] * H[j][o + 1] + g[i][2] * H[j][o + 2];
          }
        if (bbar)
          {
            // + d_j/3 g_i[a] C[c_i][a][k][k] + d_i/3 C[k][k][c_j][b] g_j[b] + d_i d_j/9 C[k][k][l][l]
            double CII = 0;
            for (int kk = 0; kk < 3; ++kk)
              for (int l = 0; l < 3; ++l)
                CII += C[kk][kk][l][l];
            for (unsigned int i = 0; i < n; ++i)
              {
                Ai[i] = 0;
                Bj[i] = 0;
                for (int a = 0; a < 3; ++a)
                  for (int kk = 0; kk < 3; ++kk)
                    {
                      Ai[i] += g[i][a] * C[comp[i]][a][kk][kk];
                      Bj[i] += C[kk][kk][comp[i]][a] * g[i][a];
                    }
              }
            // two rank-one updates: (w A_i/3) d_j + (w d_i/3) (B_j + d_j CII/3)
            for (unsigned int i = 0; i < n; ++i)
              {
                Ai[i] *= w / 3;
                Bj[i] += dvol[i] * CII / 3;
              }
            for (unsigned int i = 0; i < n; ++i)
              {
                double *row     = &K(i, 0);
                const double ai = Ai[i], di = w * dvol[i] / 3;
                for (unsigned int j = 0; j < n; ++j)
                  row[j] += ai * dvol[j] + di * Bj[j];
              }
          }
      }
  }
} // namespace usp::impact_fe
