#pragma once
// Comparing two impact samples, A (n values, e.g. tens measured) and B (m
// values, e.g. thousands simulated). No deal.II here.
//
// Two-sample Kolmogorov-Smirnov: D = sup_x |F_A(x) - F_B(x)| over the
// empirical distribution functions. Asymptotic p-value (Kolmogorov's
// distribution with Stephens' small-sample correction):
//     n_e = n m / (n + m),  lambda = (sqrt(n_e) + 0.12 + 0.11/sqrt(n_e)) D,
//     p = Q(lambda) = 2 sum_{j>=1} (-1)^(j-1) exp(-2 j^2 lambda^2).
// Two-sample Anderson-Darling (Scholz and Stephens 1987, the version for
// ties, A2_akN): over the L distinct pooled values z_j with multiplicity l_j,
// B_j = l_1 + ... + l_j, B_aj = B_j - l_j/2, M_aij the count of sample i
// below z_j plus half of those equal to it, N = n + m:
//     A2 = (N-1)/N sum_i 1/n_i sum_j l_j/N (N M_aij - n_i B_aj)^2
//                                     / (B_aj (N - B_aj) - N l_j/4).
// The p-values used for decisions are permutation p-values of D and of A2:
// the pooled sample relabelled at random R times, p = (1 + #{stat >= obs}) /
// (1 + R): exact level alpha under the null for any n, m, ties included.
//
// Histograms side by side: percentages per bin (dynamics::make_histogram's
// bins) with pointwise 95 % bootstrap bands (each sample resampled with
// replacement, the 2.5 and 97.5 percentiles of each bin's percentage).
//
// Largest recorded value: the difference max_A - max_B with a bootstrap 95 %
// interval (both resampled), and, since the maximum grows with the sample
// size, max_A against the maximum of n values drawn without replacement from
// B (its median and 95 % interval over the resamples, and the share of them
// below max_A).
#include <cstdint>
#include <vector>

// Every function taking two samples throws std::invalid_argument if one is
// empty or holds a value that is not finite (a NaN would break the order the
// statistics are computed in; `usp measure` refuses such files first, with
// the row named).
namespace usp::measure
{
  double ks_statistic(std::vector<double> a, std::vector<double> b);
  double ks_asymptotic_p(double d, std::size_t n, std::size_t m);
  double ad_statistic(const std::vector<double> &a, const std::vector<double> &b);

  struct TwoSampleTest
  {
    double ks_d = 0, ks_p_asymptotic = 1, ks_p_permutation = 1;
    double ad_a2 = 0, ad_p_permutation = 1;
    unsigned permutations = 0;
  };
  /// permutations = 0: only the statistics and the asymptotic KS p-value.
  TwoSampleTest two_sample_test(const std::vector<double> &a,
                                const std::vector<double> &b,
                                unsigned permutations,
                                std::uint64_t seed);

  struct HistogramBands
  {
    double bin_width = 0;
    std::vector<double> lower_edge, percent, low, high; // %, 95 % pointwise band
  };
  /// Bins of `width` from 0 to at least `top`.
  HistogramBands bootstrap_histogram(const std::vector<double> &values,
                                     double width,
                                     double top,
                                     unsigned resamples,
                                     std::uint64_t seed);

  struct MaximumComparison
  {
    double max_a = 0, max_b = 0;
    double difference = 0, difference_low = 0, difference_high = 0; // bootstrap 95 %
    // max of n_a values drawn from B (without replacement):
    double b_at_size_a_median = 0, b_at_size_a_low = 0, b_at_size_a_high = 0;
    double matched_difference = 0; // max_a - b_at_size_a_median
    double share_below_max_a  = 0; // of the size-n_a maxima of B
  };
  MaximumComparison compare_maxima(const std::vector<double> &a,
                                   const std::vector<double> &b,
                                   unsigned resamples,
                                   std::uint64_t seed);

  /// Linear-interpolated quantile of v (copied and sorted), q in [0, 1].
  double quantile(std::vector<double> v, double q);
} // namespace usp::measure
