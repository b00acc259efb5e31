// usp calibrate: bad input names the entry; the identifiability test (a
// chamber with hidden, known thresholds filmed by the virtual camera; the
// calibration recovers them within its stated uncertainty, and the
// uncertainty shrinks with the sample).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "calibration/calibrate.h"
#include "common/errors.h"
#include "coupling/chamber_stage.h"
#include "dynamics/simulation.h"
#include "measure/virtual_camera.h"

using namespace usp;
using namespace usp::calibration;

namespace
{
  const std::string chamber_scene = R"(
subsection Chamber
  set Length = 0.085
  set Width  = 0.036
  set Height = 0.045
end
subsection Shot
  set Number of shot = 45
  set Diameter = 0.003
end
subsection Run
  set End time = 2.5
  set Warm-up time = 0.5
end
)";

  std::string parameter_block(const std::string &lower, const std::string &entries = "")
  {
    return "subsection Calibration\n  subsection Parameter 1\n    set Name = V0\n    set Entries = " +
           (entries.empty() ? std::string("Restitution/V0 shot, Restitution/V0 wall, Restitution/V0 top, "
                                          "Restitution/V0 bot")
                            : entries) +
           "\n    set Lower bound = " + lower + "\n    set Upper bound = 3\n    set Scale = log\n  end\n";
  }

  std::string summary_target()
  {
    return "  subsection Target 1\n    set Quantity = mean normal velocity\n    set Value = 5\n    set "
           "Uncertainty = 0.2\n  end\nend\n";
  }

  void parse(dealii::ParameterHandler &prm, const std::string &text)
  {
    declare_calibration_parameters(prm);
    parse_parameters(prm, text, "test");
  }

  std::string error_of(const std::string &text)
  {
    dealii::ParameterHandler prm;
    try
      {
        parse(prm, text);
        parse_calibration_parameters(prm);
      }
    catch (const InputError &e)
      {
        return e.what();
      }
    return "";
  }

  // The hidden chamber filmed by one camera at 1000 Hz; the tracks cut
  // just after the N-th detected impact. Returns the CSV's path.
  std::string film_hidden_chamber(double v0, std::size_t n, const std::string &dir)
  {
    dealii::ParameterHandler prm;
    coupling::declare_chamber_parameters(prm);
    parse_parameters(prm, chamber_scene, "hidden");
    dynamics::ChamberParameters p = coupling::parse_chamber_parameters(prm);
    for (auto &law : p.restitution)
      law = dynamics::RestitutionLaw(law.c0(), v0);
    p.seed     = 4242; // not among the calibration's replica seeds
    p.end_time = 0.5 + 2.6 * n / 1000.0 + 0.05;
    dynamics::Simulation sim(p);
    sim.run_until(p.warm_up_time);
    measure::CameraSetup setup;
    setup.frame_rates = {1000};
    setup.noise       = 1e-5;
    setup.start       = p.warm_up_time;
    setup.end         = p.end_time;
    setup.seed        = 99;
    auto tracks       = measure::record(sim, setup)[0];
    measure::EstimatorSettings est;
    est.contact_height = p.height - p.shot_radius();
    auto impacts       = measure::detect_impacts(tracks, est);
    EXPECT_GE(impacts.size(), n);
    std::vector<double> times;
    for (const auto &i : impacts)
      times.push_back(i.time);
    std::sort(times.begin(), times.end());
    const double cut = times[n - 1] + 1.0e-3 + 1e-9;
    for (auto &t : tracks)
      {
        std::size_t keep = 0;
        while (keep < t.t.size() && t.t[keep] <= cut)
          ++keep;
        t.t.resize(keep);
        t.x.resize(keep);
        t.z.resize(keep);
        if (t.has_y())
          t.y.resize(keep);
      }
    tracks.erase(std::remove_if(tracks.begin(), tracks.end(), [](const auto &t) { return t.t.size() < 2; }),
                 tracks.end());
    const std::string path = dir + "/hidden_" + std::to_string(n) + ".csv";
    std::ofstream(path) << measure::tracks_csv(tracks, "hidden chamber, V0 = " + std::to_string(v0) + " m/s");
    return path;
  }
} // namespace

TEST(CalibrationInput, BadEntriesAndBoundsAreNamed)
{
  const std::string ok = chamber_scene + parameter_block("0.03") + summary_target();
  EXPECT_EQ(error_of(ok), "");

  auto msg = error_of(chamber_scene + parameter_block("0.03", "Restitution/V0 floor") + summary_target());
  EXPECT_NE(msg.find("Restitution/V0 floor"), std::string::npos) << msg;
  EXPECT_NE(msg.find("no such entry"), std::string::npos) << msg;

  msg = error_of(chamber_scene + parameter_block("0.03", "Bogus/V0 top") + summary_target());
  EXPECT_NE(msg.find("Bogus/V0 top"), std::string::npos) << msg;

  msg = error_of(chamber_scene + parameter_block("0.03", "Output/Flush interval") + summary_target());
  EXPECT_NE(msg.find("not in a chamber section"), std::string::npos) << msg;

  msg = error_of(chamber_scene + parameter_block("0.03", "Sonotrode/Sonotrode model") + summary_target());
  EXPECT_NE(msg.find("not a numeric entry"), std::string::npos) << msg;

  // V0 is declared in [1e-6, 1000]: a lower bound of 1e-9 is outside it.
  msg = error_of(chamber_scene + parameter_block("1e-9") + summary_target());
  EXPECT_NE(msg.find("Calibration/Parameter 1/Lower bound"), std::string::npos) << msg;
  EXPECT_NE(msg.find("outside the range of 'Restitution/V0 shot'"), std::string::npos) << msg;

  msg = error_of(chamber_scene + parameter_block("-1") + summary_target());
  EXPECT_NE(msg.find("log"), std::string::npos) << msg;

  msg = error_of(chamber_scene + parameter_block("0.03") + "end\n");
  EXPECT_NE(msg.find("no target"), std::string::npos) << msg;
}

TEST(CalibrationInput, IntegerEntriesAreRounded)
{
  dealii::ParameterHandler prm;
  parse(prm,
        chamber_scene + parameter_block("40", "Shot/Number of shot").replace(
                          parameter_block("40", "Shot/Number of shot").find("Upper bound = 3"), 15, "Upper bound = 50") +
          summary_target());
  const auto s = parse_calibration_parameters(prm);
  ASSERT_EQ(s.parameters.size(), 1u);
  EXPECT_TRUE(s.parameters[0].is_integer);
  apply_free_parameters(prm, s.parameters, {44.6});
  EXPECT_EQ(get_entry(prm, "Shot/Number of shot"), "45");
}

// The identifiability test. Hidden: V0 = 0.3 m/s on every surface. The
// calibration sees only the filmed tracks (46, then 2,000 impacts) and
// films its own chamber with the same camera and estimator.
TEST(Calibration, RecoversHiddenThresholdsAndUncertaintyShrinks)
{
  const double v0_true = 0.3;
  const std::string dir =
    (std::filesystem::temp_directory_path() / ("usp_calibration_test_" + std::to_string(::getpid()))).string();
  std::filesystem::create_directories(dir);
  double std_small = 0, std_large = 0;
  for (const std::size_t n : {std::size_t(46), std::size_t(2000)})
    {
      const std::string csv = film_hidden_chamber(v0_true, n, dir);
      const std::string text =
        chamber_scene + parameter_block("0.03") +
        "  set Replicas = 2\n  set Threads = 2\n  set Pre-scan points = 7\n  set Maximum evaluations = 12\n"
        "  set Bootstrap resamples = 200\n"
        "  subsection Target 1\n    set Quantity = impact set\n    subsection Impact set\n"
        "      set Tracks file = " + csv +
        "\n      set Frame rate = 1000\n      set Position noise = 1e-5\n    end\n  end\nend\n";
      dealii::ParameterHandler prm;
      parse(prm, text);
      const auto s = parse_calibration_parameters(prm);
      const auto r = calibrate(prm, s, 1, nullptr);
      const double fit = r.best[0], sd = r.std[0];
      std::printf("[ measured ] %zu measured impacts (%zu detected): V0 = %.4g +- %.3g m/s (true %.3g), %.2f sigma "
                  "off; A2 = %.3g; %zu chamber runs, %.1f s\n",
                  n, s.targets[0].measured.size(), fit, sd, v0_true, (fit - v0_true) / sd, r.terms[0],
                  r.chamber_runs, r.wall_seconds);
      EXPECT_GE(s.targets[0].measured.size(), n);
      EXPECT_LE(s.targets[0].measured.size(), n + n / 20 + 3);
      EXPECT_LE(std::abs(fit - v0_true), 2 * sd) << "recovered within two of its stated sigmas";
      (n == 46 ? std_small : std_large) = sd;
      // The entries are restored after the calibration.
      EXPECT_EQ(std::stod(get_entry(prm, "Restitution/V0 top")), 1.0);
    }
  EXPECT_LT(std_large, 0.5 * std_small) << "the uncertainty shrinks with the sample";
  std::filesystem::remove_all(dir);
}
