#pragma once
// Stage 5 of the pipeline (docs/architecture.md): the error budget of the
// averaged peak residual stress. Named relative contributions e_j
// (interpolation, sampling, discretisation, target model, shot model,
// oblique impacts left axisymmetric), summed one way,
//
//     E = sum_j e_j        (a contribution not estimated, NaN, counts 0),
//
// a conservative bound (the parts are not independent: no root-sum-square),
// printed one way.
#include <cmath>
#include <string>
#include <vector>

namespace usp::coupling
{
  class ErrorBudget
  {
  public:
    struct Contribution
    {
      std::string key;   // summary.json name (without _relative_error)
      std::string label; // in words, for report.md
      double value;      // relative (NaN: not estimated)
    };

    /// Adds a contribution (in the order they are summed and printed).
    void add(const std::string &key, const std::string &label, double value);
    /// E = sum of the estimated contributions.
    double total() const;
    /// The value of KEY (NaN if absent).
    double value(const std::string &key) const;
    const std::vector<Contribution> &contributions() const
    {
      return parts;
    }
    /// "label v, label v, ...; total E" for report.md.
    std::string text() const;

  private:
    std::vector<Contribution> parts;
  };
} // namespace usp::coupling
