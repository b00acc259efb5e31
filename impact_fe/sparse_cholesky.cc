// CHOLMOD supernodal Cholesky with a reused symbolic analysis
// (sparse_cholesky.h). The deal.II matrix is stored by rows; its lower
// triangle by rows is the upper triangle by columns, which is what CHOLMOD
// reads for a symmetric matrix (stype = 1).
#include "impact_fe/sparse_cholesky.h"

#include <cholmod.h>

#include <algorithm>
#include <chrono>
#include <numeric>
#include <stdexcept>

namespace usp::impact_fe
{
  struct SparseCholesky::Impl
  {
    cholmod_common common;
    cholmod_sparse *A     = nullptr;
    cholmod_factor *L     = nullptr;
    const void *pattern   = nullptr; // the analysed sparsity pattern
    std::size_t n_entries = 0;
    // position in the matrix's row-wise iteration order of each stored
    // value of A (upper triangle by columns)
    std::vector<std::size_t> gather;
    std::vector<double> all_values;

    Impl()
    {
      cholmod_start(&common);
      common.supernodal = CHOLMOD_SUPERNODAL;
      common.print      = 0;
    }
    ~Impl()
    {
      release();
      cholmod_finish(&common);
    }
    void release()
    {
      if (L)
        cholmod_free_factor(&L, &common);
      if (A)
        cholmod_free_sparse(&A, &common);
      pattern = nullptr;
    }

    void analyse(const dealii::SparseMatrix<double> &M)
    {
      release();
      const std::size_t n = M.m();
      std::vector<int> col_ptr(n + 1, 0);
      std::vector<int> row_index;
      gather.clear();
      std::size_t position = 0;
      std::vector<std::pair<int, std::size_t>> row; // (column, position)
      for (std::size_t i = 0; i < n; ++i)
        {
          row.clear();
          for (auto it = M.begin(i); it != M.end(i); ++it, ++position)
            if (it->column() <= i)
              row.emplace_back(int(it->column()), position);
          std::sort(row.begin(), row.end());
          for (const auto &e : row)
            {
              row_index.push_back(e.first);
              gather.push_back(e.second);
            }
          col_ptr[i + 1] = int(row_index.size());
        }
      n_entries = position;
      all_values.resize(n_entries);
      A = cholmod_allocate_sparse(n, n, row_index.size(), 1, 1, 1, CHOLMOD_REAL, &common);
      std::copy(col_ptr.begin(), col_ptr.end(), static_cast<int *>(A->p));
      std::copy(row_index.begin(), row_index.end(), static_cast<int *>(A->i));
      L = cholmod_analyze(A, &common);
      if (!L)
        throw std::runtime_error("CHOLMOD: the symbolic analysis failed");
      pattern = &M.get_sparsity_pattern();
    }
  };

  SparseCholesky::SparseCholesky()
    : impl(std::make_unique<Impl>())
  {}

  SparseCholesky::~SparseCholesky() = default;

  double SparseCholesky::factor_entries() const
  {
    return impl->common.lnz;
  }

  double SparseCholesky::factorization_flops() const
  {
    return impl->common.fl;
  }

  bool SparseCholesky::factorize(const dealii::SparseMatrix<double> &M)
  {
    const auto start = std::chrono::steady_clock::now();
    if (impl->pattern != &M.get_sparsity_pattern() || impl->n_entries != M.n_nonzero_elements())
      impl->analyse(M);
    std::size_t position = 0;
    for (std::size_t i = 0; i < M.m(); ++i)
      for (auto it = M.begin(i); it != M.end(i); ++it)
        impl->all_values[position++] = it->value();
    double *x = static_cast<double *>(impl->A->x);
    for (std::size_t k = 0; k < impl->gather.size(); ++k)
      x[k] = impl->all_values[impl->gather[k]];
    cholmod_factorize(impl->A, impl->L, &impl->common);
    ok = impl->common.status == CHOLMOD_OK && impl->L->minor == impl->L->n;
    factorize_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return ok;
  }

  void SparseCholesky::solve(dealii::Vector<double> &x, const dealii::Vector<double> &b)
  {
    const auto start = std::chrono::steady_clock::now();
    cholmod_dense *B = cholmod_allocate_dense(b.size(), 1, b.size(), CHOLMOD_REAL, &impl->common);
    std::copy(b.begin(), b.end(), static_cast<double *>(B->x));
    cholmod_dense *X = cholmod_solve(CHOLMOD_A, impl->L, B, &impl->common);
    x.reinit(b.size(), true);
    std::copy(static_cast<double *>(X->x), static_cast<double *>(X->x) + b.size(), x.begin());
    cholmod_free_dense(&X, &impl->common);
    cholmod_free_dense(&B, &impl->common);
    solve_seconds +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
} // namespace usp::impact_fe
