// The pipeline's arithmetic: profile measures, hat-function weights.
#include <cmath>
#include <gtest/gtest.h>
#include <random>

#include "coupling/oblique_impacts.h"
#include "coupling/pipeline.h"
#include "impact_fe/three_d/angle_criterion.h"

using namespace usp::coupling;

TEST(ProfileMetrics, AnalyticProfile)
{
  // sigma(z) = -S sin(pi z / d) for z < d, then a tensile tail: peak -S at
  // d/2, zero crossing at d, compressive integral -2 S d / pi; tensile below.
  const double S = 300e6, d = 400e-6;
  std::vector<double> z, s;
  for (int i = 0; i <= 2000; ++i)
    {
      z.push_back(i * 1e-6);
      s.push_back(z.back() < d ? -S * std::sin(M_PI * z.back() / d)
                               : 50e6 * std::sin(M_PI * (z.back() - d) / (8 * d)));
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

// ---------------------------------------------------------------------
// Sample maps on synthetic records.
#include <random>

#include "coupling/sample_maps.h"

namespace
{
  NodeTable two_nodes()
  {
    // Profiles linear in V between two nodes; print diameter 0.2 to 0.6 mm.
    NodeTable t;
    t.velocity = {1.0, 5.0};
    for (int j = 0; j <= 50; ++j)
      t.depth.push_back(j * 1e-5);
    std::vector<double> a, b;
    for (const double z : t.depth)
      {
        a.push_back(-100e6 * std::exp(-z / 1e-4) + 10e6);
        b.push_back(-300e6 * std::exp(-z / 2e-4) + 20e6);
      }
    t.sigma          = {a, b};
    t.print_diameter = {0.2e-3, 0.6e-3};
    return t;
  }

  ImpactRecord random_record(std::size_t n, double length, double width, double x_max, unsigned seed)
  {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<> ux(0, x_max), uy(0, width), uv(1.0, 5.0), ua(0, 90);
    ImpactRecord r;
    for (std::size_t i = 0; i < n; ++i)
      {
        r.x.push_back(ux(rng));
        r.y.push_back(uy(rng));
        r.normal_velocity.push_back(uv(rng));
        r.angle_deg.push_back(ua(rng));
      }
    (void)length;
    return r;
  }
} // namespace

TEST(SampleMaps, UniformRecordGivesFlatMapsWithinTheNoise)
{
  const double L = 0.08, B = 0.04, T = 10;
  const auto rec   = random_record(64000, L, B, L, 1);
  const auto table = two_nodes();
  const auto m     = compute_sample_maps(rec, L, B, T, 0.01, table, 30, 0.98, 0, 1);
  ASSERT_EQ(m.nx, 8u);
  ASSERT_EQ(m.ny, 4u);
  // 2000 impacts per cell: Poisson noise 1/sqrt(2000) = 2.2 %.
  const auto h = heterogeneity(m.density, std::vector<double>(m.impacts.size(), 1.0));
  EXPECT_LT(h.coefficient_of_variation, 3 / std::sqrt(2000.0));
  EXPECT_GT(h.coefficient_of_variation, 0.2 / std::sqrt(2000.0)) << "no noise at all: not random?";
  EXPECT_NEAR(h.max, 2000 / (0.01 * 0.01 * T) * 1.1, 2000 / (0.01 * 0.01 * T) * 0.2);
  const auto hv = heterogeneity(m.mean_velocity, m.impacts);
  EXPECT_LT(hv.coefficient_of_variation, 0.02);
  for (const int f : m.too_few)
    EXPECT_EQ(f, 0);
}

TEST(SampleMaps, AllImpactsInOneHalf)
{
  const double L = 0.08, B = 0.04, T = 10;
  const auto rec = random_record(32000, L, B, L / 2, 2);
  const auto m   = compute_sample_maps(rec, L, B, T, 0.01, two_nodes(), 30, 0.98, 0, 1);
  for (std::size_t iy = 0; iy < m.ny; ++iy)
    for (std::size_t ix = 0; ix < m.nx; ++ix)
      {
        const std::size_t c = iy * m.nx + ix;
        if (ix < m.nx / 2)
          {
            EXPECT_NEAR(m.impacts[c], 2000, 5 * std::sqrt(2000.0));
            // Avrami with <a^2> = (0.1^2 + 0.1 * 0.3 + 0.3^2) / 3 mm^2 for a uniform in [0.1, 0.3] mm.
            const double a2 = (0.01 + 0.03 + 0.09) / 3 * 1e-6;
            EXPECT_NEAR(m.coverage[c], 1 - std::exp(-m.impacts[c] * M_PI * a2 / 1e-4), 0.01);
            EXPECT_EQ(m.too_few[c], 0);
          }
        else
          {
            EXPECT_EQ(m.impacts[c], 0);
            EXPECT_EQ(m.coverage[c], 0);
            EXPECT_TRUE(std::isinf(m.time_to_coverage[c]));
            EXPECT_EQ(m.too_few[c], 1);
          }
      }
}

TEST(SampleMaps, CellAveragesAddBackToTheWholeSampleAverage)
{
  const double L = 0.08, B = 0.04;
  const auto rec   = random_record(5000, L, B, L, 3);
  const auto table = two_nodes();
  const auto m     = compute_sample_maps(rec, L, B, 1, 0.013, table, 30, 0.98, 0, 1);
  const auto w     = node_weights(table.velocity, rec.normal_velocity);
  for (std::size_t j = 0; j < table.depth.size(); ++j)
    {
      double whole = 0, from_cells = 0;
      for (std::size_t k = 0; k < w.size(); ++k)
        whole += w[k] * table.sigma[k][j];
      for (std::size_t c = 0; c < m.profiles.size(); ++c)
        from_cells += m.impacts[c] * m.profiles[c][j] / rec.size();
      EXPECT_NEAR(from_cells, whole, 1e-6 * 300e6);
    }
  // Coverage follows Avrami for the known print areas.
  double printed = 0;
  for (const double v : rec.normal_velocity)
    {
      const double a = 0.5 * (0.2e-3 + (v - 1) / 4 * 0.4e-3);
      printed += M_PI * a * a;
    }
  double mean_cov = 0;
  for (std::size_t c = 0; c < m.coverage.size(); ++c)
    mean_cov += m.coverage[c] / m.coverage.size();
  EXPECT_NEAR(mean_cov, 1 - std::exp(-printed / (L * B)), 0.03);
}

TEST(PaintedCoverage, UniformPrintsFollowAvramiClusteredOnesDoNot)
{
  // Uniform random centres, constant print radius a, N pi a^2 / S = 1:
  // the painted share must be 1 - exp(-1) = 0.632 (edge strips of width a
  // lose a few tenths of a per cent; pixels of a/4).
  const double L = 0.05, B = 0.05, d = 0.4e-3, a = d / 2;
  const std::size_t N = static_cast<std::size_t>(std::round(L * B / (M_PI * a * a)));
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> ux(0, L), uy(0, B);
  std::vector<double> x(N), y(N), dd(N, d);
  for (std::size_t i = 0; i < N; ++i)
    {
      x[i] = ux(rng);
      y[i] = uy(rng);
    }
  double pixel     = 0;
  const auto share = paint_coverage(x, y, dd, L, B, 5, 5, a / 4, &pixel);
  EXPECT_NEAR(pixel, a / 4, 0.05 * a);
  EXPECT_NEAR(share.back(), 1 - std::exp(-1.0), 0.01);
  double mean_of_cells = 0;
  for (std::size_t c = 0; c + 1 < share.size(); ++c)
    mean_of_cells += share[c] / 25;
  EXPECT_NEAR(mean_of_cells, share.back(), 1e-12); // equal cells
  for (std::size_t c = 0; c + 1 < share.size(); ++c)
    EXPECT_NEAR(share[c], 1 - std::exp(-1.0), 0.05); // about 800 prints per cell

  // One print: its area on the pixel grid.
  const auto one = paint_coverage({0.02}, {0.03}, {2e-3}, L, B, 1, 1, 1e-4);
  EXPECT_NEAR(one.back(), M_PI * 1e-6 / (L * B), 0.02 * M_PI * 1e-6 / (L * B));

  // All prints on one spot: the painted coverage is one print, far below
  // Avrami's 0.632 for the same printed area.
  const std::vector<double> px(N, 0.025), py(N, 0.025);
  const auto clustered = paint_coverage(px, py, dd, L, B, 5, 5, a / 4);
  EXPECT_LT(clustered.back(), 1e-4);
  // A print straddling the edge is clipped to the sample.
  const auto edge = paint_coverage({0.0}, {0.025}, {2e-3}, L, B, 1, 1, 1e-4);
  EXPECT_NEAR(edge.back(), 0.5 * M_PI * 1e-6 / (L * B), 0.03 * M_PI * 1e-6 / (L * B));
}

// The measured correction table (docs/theory_impact_3d.md section 4): its
// nodes, linear in theta and in the speed between the 4 and 10 m/s rows,
// clamped outside, and the 5 % thresholds it gives (29 and 36.5 deg).
TEST(ObliqueImpacts, CorrectionTableInterpolatesInAngleAndSpeed)
{
  using namespace usp::impact_fe::three_d;
  EXPECT_DOUBLE_EQ(averaged_peak_correction(0, 4), 1.0);
  EXPECT_NEAR(averaged_peak_correction(30, 4), 1 - 0.0541, 1e-12);
  EXPECT_NEAR(averaged_peak_correction(30, 10), 1 - 0.0326, 1e-12);
  EXPECT_NEAR(averaged_peak_correction(37.5, 4), 1 - 0.5 * (0.0541 + 0.0850), 1e-12);
  EXPECT_NEAR(averaged_peak_correction(30, 7), 1 - 0.5 * (0.0541 + 0.0326), 1e-12);
  EXPECT_DOUBLE_EQ(averaged_peak_correction(45, 2), averaged_peak_correction(45, 4));
  EXPECT_DOUBLE_EQ(averaged_peak_correction(45, 16), averaged_peak_correction(45, 10));
  EXPECT_DOUBLE_EQ(averaged_peak_correction(85, 4), averaged_peak_correction(75, 4));
  EXPECT_NEAR(threshold_angle_deg(4, 0.05), 29.0, 0.5);
  EXPECT_NEAR(threshold_angle_deg(10, 0.05), 36.5, 0.5);
  EXPECT_FALSE(three_d_needed(20, 4, 0.05));
  EXPECT_TRUE(three_d_needed(45, 10, 0.05));
}

TEST(ObliqueImpacts, AxisymmetricModelCarriesTheTableError)
{
  // Model = axisymmetric: no 3D run; the error of treating every impact by
  // its normal velocity is the mean |C - 1| of the correction table measured
  // in 3D (impact_fe/three_d/angle_criterion.h: C = 0.9459 at 30 deg). Half
  // the impacts normal (C = 1), half at 30 deg and a speed of 4 m/s: 0.027.
  ObliqueParameters op;
  op.three_d = false;
  ImpactRecord record;
  for (int i = 0; i < 10; ++i)
    {
      const double theta = i % 2 ? 30.0 : 0.0;
      record.angle_deg.push_back(theta);
      record.normal_velocity.push_back(4.0 * std::cos(theta * M_PI / 180));
      record.x.push_back(0);
      record.y.push_back(0);
    }
  const usp::impact_fe::ImpactParameters ip;
  const ObliqueCorrection c = compute_oblique_correction(op, ip, record, true, 1.0, "key", "", "", {});
  EXPECT_EQ(c.impacts_three_d, 0u);
  EXPECT_EQ(c.impacts_axisymmetric, 10u);
  EXPECT_NEAR(c.below_threshold_error, 0.5 * (1 - 0.9459), 0.002);
  EXPECT_EQ(c.runs_computed, 0);
  for (const double x : c.averaged_change)
    EXPECT_EQ(x, 0.0);
}
