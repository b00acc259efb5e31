// Reads a pipeline run folder and recomputes the impact-averaged profile
// independently of the pipeline's code: each impact's profile is
// interpolated from the two node profiles around its velocity, then the
// profiles are averaged. Must match averaged/sigma_rr_centre (and the
// print-averaged profile its own average); the cell profiles of the maps
// must add back to the averaged profile the run chose (stress_profile).
#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <string>

#include "common/hdf5_file.h"

static std::string run_folder;

class PipelineOutput : public ::testing::TestWithParam<std::string>
{
};

TEST_P(PipelineOutput, AverageRecomputedFromNodeProfiles)
{
  usp::H5Reader r(run_folder + "/pipeline.h5");
  const auto v     = r.read("impacts/normal_velocity");
  const auto nodes = r.read("nodes/velocity");
  std::size_t K, J;
  const auto profiles = r.read_matrix("nodes/" + GetParam(), K, J);
  const auto averaged = r.read("averaged/" + GetParam());
  ASSERT_EQ(K, nodes.size());
  ASSERT_EQ(J, averaged.size());
  ASSERT_GE(K, 2u);
  ASSERT_FALSE(v.empty());
  EXPECT_TRUE(std::is_sorted(nodes.begin(), nodes.end()));

  std::vector<double> mean(J, 0.0);
  for (const double x : v)
    {
      // Clamp to the node range, then linear interpolation.
      const double c = std::min(std::max(x, nodes.front()), nodes.back());
      std::size_t k  = 0;
      while (k + 2 < K && nodes[k + 1] < c)
        ++k;
      const double t = (c - nodes[k]) / (nodes[k + 1] - nodes[k]);
      for (std::size_t j = 0; j < J; ++j)
        mean[j] += ((1 - t) * profiles[k * J + j] + t * profiles[(k + 1) * J + j]) / v.size();
    }
  double scale = 0;
  for (const double s : averaged)
    scale = std::max(scale, std::abs(s));
  ASSERT_GT(scale, 1e6) << "the averaged profile carries no residual stress at all";
  for (std::size_t j = 0; j < J; ++j)
    EXPECT_NEAR(averaged[j], mean[j], 1e-9 * scale) << "depth index " << j;

  // The weights stored beside the nodes give the same average.
  const auto w = r.read("nodes/weight");
  for (std::size_t j = 0; j < J; ++j)
    {
      double s = 0;
      for (std::size_t k = 0; k < K; ++k)
        s += w[k] * profiles[k * J + j];
      EXPECT_NEAR(s, averaged[j], 1e-9 * scale);
    }
}

INSTANTIATE_TEST_SUITE_P(Profiles,
                         PipelineOutput,
                         ::testing::Values(std::string("sigma_rr_centre"),
                                           std::string("sigma_rr_print_average")));

TEST(PipelineMaps, CellAveragesAddBackToTheSampleAverage)
{
  usp::H5Reader r(run_folder + "/pipeline.h5");
  if (!r.has("maps/impacts"))
    GTEST_SKIP() << "no maps in this run";
  std::size_t ny, nx, cells, J;
  const auto impacts  = r.read_matrix("maps/impacts", ny, nx);
  const auto profiles = r.read_matrix("maps/sigma_rr", cells, J);
  const auto averaged = r.read(r.attribute("averaged_profile_dataset"));
  ASSERT_EQ(cells, nx * ny);
  ASSERT_EQ(J, averaged.size());
  double n = 0, scale = 0;
  for (const double c : impacts)
    n += c;
  EXPECT_EQ(n, r.read("impacts/normal_velocity").size()) << "every impact lands in one cell";
  for (const double s : averaged)
    scale = std::max(scale, std::abs(s));
  for (std::size_t j = 0; j < J; ++j)
    {
      double s = 0;
      for (std::size_t c = 0; c < cells; ++c)
        s += impacts[c] * profiles[c * J + j] / n;
      EXPECT_NEAR(s, averaged[j], 1e-9 * scale) << "depth index " << j;
    }
}

int main(int argc, char **argv)
{
  ::testing::InitGoogleTest(&argc, argv);
  if (argc < 2)
    {
      std::fprintf(stderr, "usage: %s RUN_FOLDER\n", argv[0]);
      return 2;
    }
  run_folder = argv[1];
  return RUN_ALL_TESTS();
}
