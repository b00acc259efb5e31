#include "measure/comparison.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>

#include "dynamics/simulation.h" // uniform01: portable random numbers
#include "dynamics/statistics.h"

namespace usp::measure
{
  namespace
  {
    // Pooled sorted values with the label of each (0: A, 1: B) and the
    // statistics computed in one pass over that order.
    struct Pooled
    {
      std::vector<double> value;
      std::vector<std::uint8_t> label;
      std::size_t n = 0, m = 0;
    };

    Pooled pool(const std::vector<double> &a, const std::vector<double> &b)
    {
      Pooled p;
      p.n = a.size();
      p.m = b.size();
      std::vector<std::pair<double, std::uint8_t>> all;
      all.reserve(a.size() + b.size());
      for (double x : a)
        all.emplace_back(x, 0);
      for (double x : b)
        all.emplace_back(x, 1);
      std::sort(all.begin(), all.end());
      for (const auto &[v, l] : all)
        {
          p.value.push_back(v);
          p.label.push_back(l);
        }
      return p;
    }

    double ks_pass(const Pooled &p, const std::vector<std::uint8_t> &label)
    {
      const double fa = 1.0 / p.n, fb = 1.0 / p.m;
      double ca = 0, cb = 0, d = 0;
      const std::size_t N = p.value.size();
      for (std::size_t i = 0; i < N;)
        {
          std::size_t j = i;
          // j advances at least once: a value unequal to itself (NaN,
          // refused by require_samples) cannot stall the pass.
          for (; j < N && (j == i || p.value[j] == p.value[i]); ++j)
            (label[j] ? cb : ca) += 1;
          d = std::max(d, std::fabs(ca * fa - cb * fb));
          i = j;
        }
      return d;
    }

    double ad_pass(const Pooled &p, const std::vector<std::uint8_t> &label)
    {
      const double N     = static_cast<double>(p.value.size());
      const double ni[2] = {static_cast<double>(p.n), static_cast<double>(p.m)};
      double Bj = 0, M[2] = {0, 0}, sum[2] = {0, 0};
      const std::size_t n_all = p.value.size();
      for (std::size_t i = 0; i < n_all;)
        {
          std::size_t j = i;
          double f[2]   = {0, 0};
          for (; j < n_all && (j == i || p.value[j] == p.value[i]); ++j)
            f[label[j]] += 1;
          const double l   = f[0] + f[1];
          const double Baj = Bj + 0.5 * l;
          const double den = Baj * (N - Baj) - N * l / 4.0;
          if (den > 0)
            for (int s = 0; s < 2; ++s)
              {
                const double Maj = M[s] + 0.5 * f[s];
                const double num = N * Maj - ni[s] * Baj;
                sum[s] += l / N * num * num / den;
              }
          Bj += l;
          M[0] += f[0];
          M[1] += f[1];
          i = j;
        }
      return (N - 1) / N * (sum[0] / ni[0] + sum[1] / ni[1]);
    }

    void require_samples(const std::vector<double> &a, const std::vector<double> &b)
    {
      if (a.empty() || b.empty())
        throw std::invalid_argument("two-sample comparison: a sample is empty");
      for (const auto *v : {&a, &b})
        for (std::size_t i = 0; i < v->size(); ++i)
          if (!std::isfinite((*v)[i]))
            throw std::invalid_argument("two-sample comparison: value " + std::to_string(i) + " of sample " +
                                        (v == &a ? "A" : "B") + " is not finite");
    }
  } // namespace

  double ks_statistic(std::vector<double> a, std::vector<double> b)
  {
    require_samples(a, b);
    const Pooled p = pool(a, b);
    return ks_pass(p, p.label);
  }

  double ks_asymptotic_p(double d, std::size_t n, std::size_t m)
  {
    const double ne     = static_cast<double>(n) * m / (static_cast<double>(n) + m);
    const double lambda = (std::sqrt(ne) + 0.12 + 0.11 / std::sqrt(ne)) * d;
    if (lambda < 0.2)
      return 1.0;
    double p = 0;
    for (int j = 1; j <= 200; ++j)
      {
        const double term = std::exp(-2.0 * j * j * lambda * lambda);
        p += (j % 2 ? 2.0 : -2.0) * term;
        if (term < 1e-16)
          break;
      }
    return std::clamp(p, 0.0, 1.0);
  }

  double ad_statistic(const std::vector<double> &a, const std::vector<double> &b)
  {
    require_samples(a, b);
    const Pooled p = pool(a, b);
    return ad_pass(p, p.label);
  }

  TwoSampleTest two_sample_test(const std::vector<double> &a,
                                const std::vector<double> &b,
                                unsigned permutations,
                                std::uint64_t seed)
  {
    require_samples(a, b);
    TwoSampleTest t;
    const Pooled p    = pool(a, b);
    t.ks_d            = ks_pass(p, p.label);
    t.ad_a2           = ad_pass(p, p.label);
    t.ks_p_asymptotic = ks_asymptotic_p(t.ks_d, a.size(), b.size());
    t.permutations    = permutations;
    if (permutations == 0)
      return t;
    std::mt19937_64 rng(seed);
    std::vector<std::uint8_t> label = p.label;
    std::size_t ks_ge = 0, ad_ge = 0;
    // Relative tolerance: equal statistics computed in another order.
    const double tol = 1e-12;
    for (unsigned r = 0; r < permutations; ++r)
      {
        // Fisher-Yates with portable uniform numbers.
        for (std::size_t i = label.size() - 1; i > 0; --i)
          {
            const auto j = static_cast<std::size_t>(dynamics::uniform01(rng) * (i + 1));
            std::swap(label[i], label[std::min(j, i)]);
          }
        ks_ge += ks_pass(p, label) >= t.ks_d * (1 - tol);
        ad_ge += ad_pass(p, label) >= t.ad_a2 - tol * std::fabs(t.ad_a2);
      }
    t.ks_p_permutation = (1.0 + ks_ge) / (1.0 + permutations);
    t.ad_p_permutation = (1.0 + ad_ge) / (1.0 + permutations);
    return t;
  }

  double quantile(std::vector<double> v, double q)
  {
    if (v.empty())
      return 0;
    std::sort(v.begin(), v.end());
    const double x      = q * (v.size() - 1);
    const std::size_t i = static_cast<std::size_t>(std::floor(x));
    return i + 1 < v.size() ? v[i] + (x - i) * (v[i + 1] - v[i]) : v.back();
  }

  HistogramBands bootstrap_histogram(const std::vector<double> &values,
                                     double width,
                                     double top,
                                     unsigned resamples,
                                     std::uint64_t seed)
  {
    HistogramBands h;
    const auto base      = dynamics::make_histogram(values, width, top);
    h.bin_width          = width;
    h.lower_edge         = base.lower_edge;
    h.percent            = base.percent;
    const std::size_t nb = h.percent.size();
    h.low                = h.percent;
    h.high               = h.percent;
    if (values.empty() || resamples == 0)
      return h;
    std::mt19937_64 rng(seed);
    std::vector<std::vector<double>> per_bin(nb, std::vector<double>(resamples));
    const std::size_t n = values.size();
    const double norm   = 100.0 / n;
    std::vector<double> counts(nb);
    for (unsigned r = 0; r < resamples; ++r)
      {
        std::fill(counts.begin(), counts.end(), 0.0);
        for (std::size_t i = 0; i < n; ++i)
          {
            const double v = values[std::min(n - 1, static_cast<std::size_t>(dynamics::uniform01(rng) * n))];
            const auto k   = std::min(nb - 1, static_cast<std::size_t>(std::max(0.0, std::floor(v / width))));
            counts[k] += norm;
          }
        for (std::size_t k = 0; k < nb; ++k)
          per_bin[k][r] = counts[k];
      }
    for (std::size_t k = 0; k < nb; ++k)
      {
        h.low[k]  = quantile(per_bin[k], 0.025);
        h.high[k] = quantile(per_bin[k], 0.975);
      }
    return h;
  }

  MaximumComparison compare_maxima(const std::vector<double> &a,
                                   const std::vector<double> &b,
                                   unsigned resamples,
                                   std::uint64_t seed)
  {
    require_samples(a, b);
    MaximumComparison c;
    c.max_a          = *std::max_element(a.begin(), a.end());
    c.max_b          = *std::max_element(b.begin(), b.end());
    c.difference     = c.max_a - c.max_b;
    c.difference_low = c.difference_high = c.difference;
    c.b_at_size_a_median = c.b_at_size_a_low = c.b_at_size_a_high = c.max_b;
    if (resamples == 0)
      return c;
    std::mt19937_64 rng(seed);
    auto boot_max = [&](const std::vector<double> &v) {
      double mx = -HUGE_VAL;
      for (std::size_t i = 0; i < v.size(); ++i)
        mx =
          std::max(mx,
                   v[std::min(v.size() - 1, static_cast<std::size_t>(dynamics::uniform01(rng) * v.size()))]);
      return mx;
    };
    std::vector<double> diff(resamples), sub(resamples);
    for (unsigned r = 0; r < resamples; ++r)
      diff[r] = boot_max(a) - boot_max(b);
    c.difference_low  = quantile(diff, 0.025);
    c.difference_high = quantile(diff, 0.975);
    // Maximum of n_a values of B without replacement (partial Fisher-Yates).
    const std::size_t k        = std::min(a.size(), b.size());
    std::vector<double> pool_b = b;
    std::size_t below          = 0;
    for (unsigned r = 0; r < resamples; ++r)
      {
        double mx = -HUGE_VAL;
        for (std::size_t i = 0; i < k; ++i)
          {
            const std::size_t j =
              i + std::min(pool_b.size() - i - 1,
                           static_cast<std::size_t>(dynamics::uniform01(rng) * (pool_b.size() - i)));
            std::swap(pool_b[i], pool_b[j]);
            mx = std::max(mx, pool_b[i]);
          }
        sub[r] = mx;
        below += mx < c.max_a;
      }
    c.b_at_size_a_median = quantile(sub, 0.5);
    c.b_at_size_a_low    = quantile(sub, 0.025);
    c.b_at_size_a_high   = quantile(sub, 0.975);
    c.matched_difference = c.max_a - c.b_at_size_a_median;
    c.share_below_max_a  = static_cast<double>(below) / resamples;
    return c;
  }
} // namespace usp::measure
