// The pipeline's arithmetic: profile measures, hat-function weights.
#include <cmath>
#include <gtest/gtest.h>

#include "coupling/pipeline.h"

using namespace usp::coupling;

TEST(ProfileMetrics, AnalyticProfile)
{
  // sigma(z) = -S sin(pi z / d) for z < d, then a tensile tail: peak -S at
  // d/2, zero crossing at d, compressive integral -2 S d / pi.
  const double S = 300e6, d = 400e-6;
  std::vector<double> z, s;
  for (int i = 0; i <= 2000; ++i)
    {
      z.push_back(i * 1e-6);
      s.push_back(z.back() < d ? -S * std::sin(M_PI * z.back() / d)
                               : 50e6 * std::sin(M_PI * (z.back() - d) / d));
    }
  const auto m = profile_metrics(z, s);
  EXPECT_NEAR(m.peak_stress_Pa, -S, 1e-6 * S);
  EXPECT_NEAR(m.depth_of_peak_m, d / 2, 1e-6);
  EXPECT_NEAR(m.compressive_depth_m, d, 1e-6);
  EXPECT_NEAR(m.compressive_integral_N_m, -2 * S * d / M_PI, 1e-5 * 2 * S * d / M_PI);
}

TEST(ProfileMetrics, NoCompressionGivesZeros)
{
  const auto m = profile_metrics({0, 1e-4, 2e-4}, {1, 2, 3});
  EXPECT_EQ(m.peak_stress_Pa, 0);
  EXPECT_EQ(m.compressive_depth_m, 0);
}

TEST(NodeWeights, ReproduceLinearFunctionsExactly)
{
  // Hat functions reproduce any function linear in v: sum W_k f(v_k) =
  // mean f(V_i) exactly, whatever the nodes.
  const std::vector<double> nodes = {0.1, 0.5, 1.7, 2.0, 4.5};
  const std::vector<double> v     = {0.3, 0.5, 0.51, 1.0, 1.99, 2.2, 4.4, 4.5};
  const auto w                    = node_weights(nodes, v);
  double sum = 0, fw = 0, fmean = 0;
  for (std::size_t k = 0; k < nodes.size(); ++k)
    {
      sum += w[k];
      fw += w[k] * (3 * nodes[k] - 1);
    }
  for (const double x : v)
    fmean += (3 * x - 1) / v.size();
  EXPECT_NEAR(sum, 1.0, 1e-14);
  EXPECT_NEAR(fw, fmean, 1e-13);
}

TEST(NodeWeights, ClampsOutsideTheNodes)
{
  const auto w = node_weights({1.0, 2.0}, {0.5, 3.0});
  EXPECT_DOUBLE_EQ(w[0], 0.5);
  EXPECT_DOUBLE_EQ(w[1], 0.5);
  const auto [k, lambda] = locate({1.0, 2.0, 3.0}, 2.5);
  EXPECT_EQ(k, 1u);
  EXPECT_DOUBLE_EQ(lambda, 0.5);
}
