#pragma once
// Sparse Cholesky factorisation A = L L^T of a symmetric positive definite
// deal.II SparseMatrix (CHOLMOD, supernodal), with the symbolic analysis
// (fill-reducing ordering, elimination tree, supernodes) done once per
// sparsity pattern and reused by every numeric factorisation.
//
// Why: the impact model factorises its tangent once per Newton iteration,
// a hundred times per impact, always on the same pattern. The consistent
// tangent of associative J2 plasticity with isotropic hardening (and the
// Newmark matrix K + M/(beta dt^2)) is symmetric; Dirichlet and contact
// constraints eliminated symmetrically keep it so. A Cholesky factor has
// half the entries of an LU factor, and the reused analysis saves the
// ordering on every call.
//
// factorize() returns false when the matrix is not positive definite
// (CHOLMOD reports the failing column); the caller then uses an LU.
#include <deal.II/lac/sparse_matrix.h>
#include <deal.II/lac/vector.h>

#include <memory>
#include <vector>

namespace usp::impact_fe
{
  class SparseCholesky
  {
  public:
    SparseCholesky();
    ~SparseCholesky();
    SparseCholesky(const SparseCholesky &) = delete;
    SparseCholesky &operator=(const SparseCholesky &) = delete;

    /// Numeric factorisation of A (the analysis is redone only when A's
    /// sparsity pattern is not the one analysed before). False if A is not
    /// positive definite; the factor is then unusable.
    bool factorize(const dealii::SparseMatrix<double> &A);
    /// x = A^-1 b with the last successful factorisation.
    void solve(dealii::Vector<double> &x, const dealii::Vector<double> &b);
    bool factorized() const
    {
      return ok;
    }
    /// Entries of L and floating point operations of one factorisation
    /// (from the analysis).
    double factor_entries() const;
    double factorization_flops() const;
    /// Accumulated wall time of the numeric factorisations and of the solves, s.
    double factorize_seconds = 0, solve_seconds = 0;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl;
    bool ok = false;
  };
} // namespace usp::impact_fe
