// Tests of measure/: the estimator against exact parabolas, the CSV reader's
// errors, the two-sample tests' level and power, the bootstrap bands, the
// PGM coverage, and the virtual camera on a real simulation.
#include <cmath>
#include <gtest/gtest.h>
#include <random>
#include <regex>

#include "common/errors.h"
#include "dynamics/simulation.h"
#include "measure/comparison.h"
#include "measure/coverage_image.h"
#include "measure/tracks.h"
#include "measure/virtual_camera.h"

using namespace usp::measure;

namespace
{
  constexpr double g  = 9.81;
  constexpr double zc = 0.359; // contact plane of a 2 mm shot under a sample at 0.36 m

  // A shot rising to the contact plane at t_c with velocity (vx, vy, vz),
  // bouncing with (ex vx, ex vy, -e vz); frames every dt from t = 0.
  Track bouncing_track(double tc, double vx, double vy, double vz, double e, double dt, int frames, bool y3)
  {
    Track t;
    t.id = 7;
    for (int k = 0; k < frames; ++k)
      {
        const double tk = k * dt, s = tk - tc;
        const double wx = s < 0 ? vx : 0.8 * vx, wy = s < 0 ? vy : 0.8 * vy, wz = s < 0 ? vz : -e * vz;
        t.t.push_back(tk);
        t.x.push_back(0.04 + wx * s);
        t.z.push_back(zc + wz * s - 0.5 * g * s * s);
        if (y3)
          t.y.push_back(0.018 + wy * s);
      }
    return t;
  }

  EstimatorSettings settings(Estimator e)
  {
    EstimatorSettings s;
    s.gravity            = g;
    s.contact_height     = zc;
    s.detection_distance = 1e-5;
    s.estimator          = e;
    return s;
  }

  // Expects an InputError whose message matches `pattern`.
  template <typename F>
  void expect_input_error(F f, const std::string &pattern)
  {
    try
      {
        f();
        ADD_FAILURE() << "no InputError, expected one matching '" << pattern << "'";
      }
    catch (const usp::InputError &e)
      {
        EXPECT_TRUE(std::regex_search(e.what(), std::regex(pattern)))
          << e.what() << "\n  vs '" << pattern << "'";
      }
  }
} // namespace

// The impact falls anywhere inside a frame interval (phase 0.001 to 1): the
// ballistic estimator recovers Vz, the angle, time and point exactly; the
// two-frame one is off by exactly g (t_c - t_mid), in [g dt/2, 3 g dt/2].
TEST(Estimator, ImpactBetweenFramesExactParabolas)
{
  const double dt = 1e-3, vz = 1.7, vx = 0.6, vy = -0.45, e = 0.55;
  double mean_bias  = 0;
  const int n_phase = 200;
  for (int i = 0; i < n_phase; ++i)
    {
      const double phase = (i + 0.5) / n_phase; // (t_c - t_k) / dt
      const double tc    = 20 * dt + phase * dt;
      for (bool y3 : {false, true})
        {
          const Track tr = bouncing_track(tc, vx, vy, vz, e, dt, 40, y3);
          const auto b   = detect_impacts(tr, settings(Estimator::ballistic));
          ASSERT_EQ(b.size(), 1u) << "phase " << phase;
          EXPECT_NEAR(b[0].normal_velocity, vz, 1e-8);
          EXPECT_NEAR(b[0].time, tc, 1e-10);
          EXPECT_NEAR(b[0].x, 0.04, 1e-10);
          EXPECT_NEAR(b[0].vx, vx, 1e-8);
          EXPECT_NEAR(b[0].rebound_velocity, e * vz, 1e-8);
          const double vt = y3 ? std::hypot(vx, vy) : std::fabs(vx);
          EXPECT_NEAR(b[0].angle_deg, std::atan(vt / vz) * 180 / M_PI, 1e-6);
          if (y3)
            {
              EXPECT_NEAR(b[0].y, 0.018, 1e-10);
            }

          const auto t = detect_impacts(tr, settings(Estimator::two_frame));
          ASSERT_EQ(t.size(), 1u);
          const double t_mid = 20 * dt - 0.5 * dt; // frames 19, 20
          const double bias  = t[0].normal_velocity - vz;
          EXPECT_NEAR(bias, g * (tc - t_mid), 1e-8);
          EXPECT_GE(bias, 0.5 * g * dt - 1e-9);
          EXPECT_LE(bias, 1.5 * g * dt + 1e-9);
          if (!y3)
            {
              mean_bias += bias / n_phase;
            }
        }
    }
  // Uniform phase: mean bias g dt.
  EXPECT_NEAR(mean_bias, g * dt, 1e-3 * g * dt);
}

// An impact exactly on a frame and one just after a frame, at a coarse frame
// rate (a large step): still one impact, exact.
TEST(Estimator, ImpactOnAFrameAndCoarseFrames)
{
  for (double tc : {0.2, 0.2 + 1e-9, 0.2 + 0.02 - 1e-9})
    {
      const Track tr = bouncing_track(tc, 0.3, 0, 2.5, 0.5, 0.02, 20, false);
      const auto b   = detect_impacts(tr, settings(Estimator::ballistic));
      ASSERT_EQ(b.size(), 1u) << tc;
      EXPECT_NEAR(b[0].normal_velocity, 2.5, 1e-6);
      EXPECT_NEAR(b[0].time, tc, 1e-8);
    }
}

// A free flight whose apex is 3 mm below the contact plane is no impact.
TEST(Estimator, ApexBelowTheSampleIsNoImpact)
{
  Track t;
  const double v0 = std::sqrt(2 * g * 0.1);
  for (int k = 0; k < 400; ++k)
    {
      const double s = k * 5e-4;
      t.t.push_back(s);
      t.x.push_back(0.01 + 0.1 * s);
      t.z.push_back(zc - 0.003 - 0.1 + v0 * s - 0.5 * g * s * s);
    }
  EXPECT_TRUE(detect_impacts(t, settings(Estimator::ballistic)).empty());
  EXPECT_TRUE(detect_impacts(t, settings(Estimator::two_frame)).empty());
}

// Noise sigma on every coordinate: the two-frame Vz spreads with
// sqrt(2) sigma / dt around g dt (+ its phase spread); the ballistic one is
// centred on the true value.
TEST(Estimator, NoisyTracksWithinTheoreticalSpread)
{
  const double dt = 1e-3, sigma = 2e-5, vz = 2.0;
  std::mt19937_64 rng(11);
  std::vector<double> err2, errb;
  for (int i = 0; i < 3000; ++i)
    {
      const double tc = 20 * dt + usp::dynamics::uniform01(rng) * dt;
      Track tr        = bouncing_track(tc, 0.5, 0, vz, 0.5, dt, 40, false);
      for (std::size_t k = 0; k < tr.t.size(); ++k)
        {
          tr.x[k] += sigma * usp::dynamics::standard_normal(rng);
          tr.z[k] += sigma * usp::dynamics::standard_normal(rng);
        }
      EstimatorSettings s  = settings(Estimator::two_frame);
      s.detection_distance = 5 * sigma;
      const auto a         = detect_impacts(tr, s);
      s.estimator          = Estimator::ballistic;
      const auto b         = detect_impacts(tr, s);
      ASSERT_EQ(a.size(), 1u);
      ASSERT_EQ(b.size(), 1u);
      err2.push_back(a[0].normal_velocity - vz);
      errb.push_back(b[0].normal_velocity - vz);
    }
  auto mean_sd = [](const std::vector<double> &v, double &m, double &sd) {
    m = sd = 0;
    for (double x : v)
      m += x / v.size();
    for (double x : v)
      sd += (x - m) * (x - m) / (v.size() - 1);
    sd = std::sqrt(sd);
  };
  double m2, s2, mb, sb;
  mean_sd(err2, m2, s2);
  mean_sd(errb, mb, sb);
  const double noise_sd = std::sqrt(2.0) * sigma / dt; // 0.028 m/s
  const double phase_sd = g * dt / std::sqrt(12.0);    // uniform over [g dt/2, 3 g dt/2]
  const double sd2      = std::hypot(noise_sd, phase_sd);
  EXPECT_NEAR(s2, sd2, 0.06 * sd2);
  EXPECT_NEAR(m2, g * dt, 4 * sd2 / std::sqrt(3000.0));
  EXPECT_NEAR(mb, 0.0, 4 * sb / std::sqrt(3000.0));
  EXPECT_LT(sb, 1.6 * noise_sd); // extrapolation adds little
}

TEST(TracksCsv, ReadsFramesAndRoundTrips)
{
  const std::string text =
    "# film 7\nframe, track, x, z, y, brightness\n0,1,1.0,2.0,3.0,9\n1,1,1.5,2.5,3.5,9\n\n"
    "0,2,4,5,6,1\n2,2,4,6,6,1 # a comment\n";
  CsvOptions o;
  o.frame_rate     = 100;
  o.position_scale = 1e-3;
  const auto tr    = parse_tracks_csv(text, "film.csv", o);
  ASSERT_EQ(tr.size(), 2u);
  EXPECT_EQ(tr[0].id, 1);
  ASSERT_TRUE(tr[0].has_y());
  EXPECT_DOUBLE_EQ(tr[0].t[1], 0.01);
  EXPECT_DOUBLE_EQ(tr[0].x[1], 1.5e-3);
  EXPECT_DOUBLE_EQ(tr[1].z[1], 6e-3);
  EXPECT_EQ(tr[1].line[1], 7u);
  const auto again = parse_tracks_csv(tracks_csv(tr, "round trip"), "again", CsvOptions{});
  ASSERT_EQ(again.size(), 2u);
  EXPECT_NEAR(again[1].t[1], 0.02, 1e-15);
  EXPECT_NEAR(again[0].y[0], 3e-3, 1e-15);
}

TEST(TracksCsv, MalformedInputNamesTheLine)
{
  const CsvOptions o;
  expect_input_error([&] { parse_tracks_csv("track,time,x\n1,0,1\n", "a.csv", o); },
                     "a.csv line 1: .*lacks the column.* z");
  expect_input_error([&] { parse_tracks_csv("# c\ntrack,x,z\n", "a.csv", o); },
                     "a.csv line 2: .*time \\(or frame\\)");
  expect_input_error([&] { parse_tracks_csv("track,time,x,z\n1,0,1,2\n1,0.1,1\n", "b.csv", o); },
                     "b.csv line 3: expected 4 comma-separated fields.*found 3");
  expect_input_error([&] { parse_tracks_csv("track,time,x,z\n1,0,1,2\n1,0.1,abc,2\n", "c.csv", o); },
                     "c.csv line 3: 'abc' in column 'x' is not a finite number");
  expect_input_error([&] { parse_tracks_csv("track,time,x,z\n1,0,1,2\n1,0.1,1,2\n2,0.1,1,2\n", "d.csv", o); },
                     "d.csv line 4: track 2 has a single point");
  expect_input_error([&] { parse_tracks_csv("track,time,x,z\n1,0,1,2\n1,0,1,2\n", "e.csv", o); },
                     "e.csv line 3: track 1: time .* does not increase .*line 2");
  expect_input_error([&] { parse_tracks_csv("track,time,x,z\n1.5,0,1,2\n", "f.csv", o); },
                     "f.csv line 2: '1.5' in column 'track' is not an integer");
  expect_input_error([&] { parse_tracks_csv("track,frame,x,z\n1,0,1,2\n", "g.csv", o); },
                     "g.csv line 1: a 'frame' column needs the camera's frame rate");
  expect_input_error([&] { parse_tracks_csv("\n# nothing\n", "h.csv", o); }, "h.csv: no header line");
  expect_input_error([&] { parse_tracks_csv("track,time,x,z\n", "i.csv", o); },
                     "i.csv line 1: a header but no data");
}

// A file in mm read as m: 1000 times the speed. 100 m/s is above any
// peening shot (a few m/s in the chamber): refused, naming the unit entry
// and the two lines; the same file read in mm passes.
TEST(TracksCsv, ImplausibleSpeedNamesTheUnitEntry)
{
  const std::string mm = "track,time,x,z\n3,0,40,300\n3,0.001,40.5,303\n3,0.002,41,306\n";
  CsvOptions o;
  expect_input_error([&] { parse_tracks_csv(mm, "mm.csv", o); },
                     "mm.csv line 3: track 3 moves at 3041 m/s since line 2, above 100 m/s.*in mm\\? "
                     "\\(entry 'Measure/Tracks/Position unit' = m");
  o.position_scale = 1e-3;
  EXPECT_EQ(parse_tracks_csv(mm, "mm.csv", o).size(), 1u);
  // A wrong frame rate is the other suspect when frames are given.
  CsvOptions f;
  f.frame_rate = 1e6;
  expect_input_error([&] { parse_tracks_csv("track,frame,x,z\n1,0,0.04,0.3\n1,1,0.04,0.301\n", "f.csv", f); },
                     "f.csv line 3: .*1000 m/s.*Measure/Camera/Frame rate");
}

// A NaN or inf in a sample: refused by the library (never a hang in the
// tie loop of the KS and AD passes, never a p-value from inf).
TEST(TwoSample, NonFiniteValuesAreRefused)
{
  const double nan = std::nan(""), inf = HUGE_VAL;
  for (double bad : {nan, inf, -inf})
    {
      const std::vector<double> a{1, 2, bad, 3}, b{1.5, 2.5, 3.5, 4.5};
      EXPECT_THROW(two_sample_test(a, b, 0, 1), std::invalid_argument);
      EXPECT_THROW(two_sample_test(b, a, 99, 1), std::invalid_argument);
      EXPECT_THROW(ks_statistic(a, b), std::invalid_argument);
      EXPECT_THROW(ad_statistic(b, a), std::invalid_argument);
      EXPECT_THROW(compare_maxima(a, b, 10, 1), std::invalid_argument);
    }
}

TEST(TwoSample, StatisticsAgainstHandValues)
{
  // A = {1, 2, 3}, B = {2.5, 4, 5, 6}: F_A - F_B is largest at x = 3: 1 - 1/4.
  EXPECT_DOUBLE_EQ(ks_statistic({1, 2, 3}, {2.5, 4, 5, 6}), 0.75);
  EXPECT_DOUBLE_EQ(ks_statistic({1, 2}, {1, 2}), 0.0);
  // Kolmogorov's Q(1.3581) = 0.05 (the 5 % critical value); large n: no correction.
  EXPECT_NEAR(ks_asymptotic_p(1.3581 / std::sqrt(5e7), 1e8, 1e8), 0.05, 2e-4);
  // Anderson-Darling A2_akN written out directly (Scholz and Stephens
  // 1987, eq. 7) on a sample with ties.
  const std::vector<double> a{1, 2, 2, 3, 7}, b{2, 4, 4, 5, 6, 8, 9};
  const std::vector<double> z{1, 2, 3, 4, 5, 6, 7, 8, 9};
  const double N = 12;
  double sum     = 0;
  for (const auto *s : {&a, &b})
    {
      double inner = 0;
      for (double zj : z)
        {
          double l = 0, B = 0, M = 0, f = 0;
          for (const auto *t : {&a, &b})
            for (double x : *t)
              {
                l += x == zj;
                B += x <= zj;
              }
          for (double x : *s)
            {
              M += x < zj;
              f += x == zj;
            }
          const double Ba = B - l / 2, Ma = M + f / 2, n = s->size();
          inner += l / N * std::pow(N * Ma - n * Ba, 2) / (Ba * (N - Ba) - N * l / 4);
        }
      sum += inner / s->size();
    }
  EXPECT_NEAR(ad_statistic(a, b), (N - 1) / N * sum, 1e-12);
}

// Power: two clearly different distributions (exponential means 1 and 3
// m/s, 80 against 1000 values: D = 0.385 against the 5 % critical 0.158,
// 4 standard deviations of D apart) are rejected in every one of 20 runs.
TEST(TwoSample, RejectsDifferentDistributions)
{
  std::mt19937_64 rng(5);
  auto draw = [&](double mean, int n) {
    std::vector<double> v;
    for (int i = 0; i < n; ++i)
      v.push_back(-mean * std::log(1 - usp::dynamics::uniform01(rng)));
    return v;
  };
  for (int r = 0; r < 20; ++r)
    {
      const auto t = two_sample_test(draw(1.0, 80), draw(3.0, 1000), 199, 100 + r);
      EXPECT_LT(t.ks_p_permutation, 0.05) << r;
      EXPECT_LT(t.ad_p_permutation, 0.05) << r;
    }
}

// Level: two samples of one distribution (30 against 500) are rejected at
// alpha = 0.05 in 300 seeded repetitions about 15 times: binomial sd 3.8,
// accepted within 3.5 sd. The asymptotic KS p-value may only be
// conservative (rate at most alpha + 3.5 sd).
TEST(TwoSample, AcceptsTheSameDistributionAtTheStatedRate)
{
  std::mt19937_64 rng(9);
  auto draw = [&](int n) {
    std::vector<double> v;
    for (int i = 0; i < n; ++i)
      v.push_back(std::exp(0.4 * usp::dynamics::standard_normal(rng))); // log-normal, m/s
    return v;
  };
  const int reps = 300;
  int ks = 0, ad = 0, ks_asym = 0;
  for (int r = 0; r < reps; ++r)
    {
      const auto t = two_sample_test(draw(30), draw(500), 199, 1000 + r);
      ks += t.ks_p_permutation < 0.05;
      ad += t.ad_p_permutation < 0.05;
      ks_asym += t.ks_p_asymptotic < 0.05;
    }
  std::printf(
    "rejections at alpha 0.05 in %d repetitions: KS permutation %d, AD permutation %d, KS asymptotic %d\n",
    reps,
    ks,
    ad,
    ks_asym);
  const double expect = 0.05 * reps, tol = 3.5 * std::sqrt(reps * 0.05 * 0.95);
  EXPECT_NEAR(ks, expect, tol);
  EXPECT_NEAR(ad, expect, tol);
  EXPECT_LE(ks_asym, expect + tol);
}

// Bootstrap band of a bin holding share q of n values: about
// +-1.96 sqrt(q (1 - q) / n); and it brackets the estimate.
TEST(Bootstrap, HistogramBandWidthAndMaxima)
{
  std::mt19937_64 rng(3);
  std::vector<double> v;
  for (int i = 0; i < 2000; ++i)
    v.push_back(usp::dynamics::uniform01(rng)); // 0-1 m/s: bins of 0.13 hold 13 %
  const auto h = bootstrap_histogram(v, 0.13, 1.0, 800, 4);
  ASSERT_GE(h.percent.size(), 7u);
  for (std::size_t k = 0; k < 7; ++k)
    {
      EXPECT_LE(h.low[k], h.percent[k]);
      EXPECT_GE(h.high[k], h.percent[k]);
      const double q = h.percent[k] / 100, half = 196 * std::sqrt(q * (1 - q) / 2000);
      EXPECT_NEAR(0.5 * (h.high[k] - h.low[k]), half, 0.15 * half) << k;
    }
  // Maxima: 20 values of U(0, 1) against 2000: the maximum of 20 has median
  // 0.5^(1/20) = 0.966; the difference of the full maxima is exact.
  const std::vector<double> a(v.begin(), v.begin() + 20);
  const auto c = compare_maxima(a, v, 2000, 8);
  EXPECT_DOUBLE_EQ(c.difference,
                   *std::max_element(a.begin(), a.end()) - *std::max_element(v.begin(), v.end()));
  EXPECT_NEAR(c.b_at_size_a_median, std::pow(0.5, 1.0 / 20), 0.01);
  EXPECT_NEAR(c.b_at_size_a_low, std::pow(0.025, 1.0 / 20), 0.01);
  EXPECT_LE(c.difference_low, c.difference);
  EXPECT_LE(c.difference, c.difference_high + 1e-15);
}

TEST(CoverageImage, PgmAsciiAndBinary)
{
  // 4 x 2, maxval 10: 3 dark pixels (below 0.5 * 10).
  const auto a = parse_pgm("P2\n# test\n4 2\n10\n0 10 10 4\n10 10 2 10\n", "a.pgm");
  const auto c = image_coverage(a, 0.5, true, 1e-3, 1e-3);
  EXPECT_DOUBLE_EQ(c.rate, 3.0 / 8.0);
  ASSERT_EQ(c.map.size(), 8u);
  EXPECT_DOUBLE_EQ(c.map[4], 1.0); // top-left pixel is row y = 1
  EXPECT_DOUBLE_EQ(image_coverage(a, 0.5, false, 1e-3, 2e-3).rate, 5.0 / 8.0);
  std::string p5 = "P5 3 1 255\n";
  p5 += std::string("\x00\xff\x10", 3);
  EXPECT_DOUBLE_EQ(image_coverage(parse_pgm(p5, "b.pgm"), 0.5, true, 1e-4, 1e-3).rate, 2.0 / 3.0);
  expect_input_error([] { parse_pgm("\x89PNG....", "c.png"); }, "c.png: not a valid PGM.*P2 or P5");
  expect_input_error([] { parse_pgm("P5 3 2 255\nab", "d.pgm"); }, "d.pgm: .*truncated");
  expect_input_error([] { parse_pgm("P2 2 1 10 3 11", "e.pgm"); }, "e.pgm: .*pixel 1 = '11'");
}

// The virtual camera on a real simulation (the study's 5 g scene, 1.2 s):
// tracks the reader accepts, and without noise the ballistic estimator finds
// nearly all impacts with a small bias, the two-frame one about g/f more.
TEST(VirtualCamera, SimulationTracksThroughTheEstimator)
{
  usp::dynamics::ChamberParameters p; // 45 balls of 3 mm, 85 x 36 x 45 mm
  p.end_time     = 1.2;
  p.warm_up_time = 0.2;
  p.seed         = 3;
  usp::dynamics::Simulation sim(p);
  sim.run_until(p.warm_up_time);
  CameraSetup cam;
  cam.frame_rates  = {2000, 500};
  cam.start        = p.warm_up_time;
  cam.end          = p.end_time;
  cam.cameras      = 2;
  const auto films = record(sim, cam);
  ASSERT_EQ(films.size(), 2u);
  ASSERT_EQ(films[0].size(), 45u);
  EXPECT_EQ(films[0][0].t.size(), 2001u);
  const auto tracks = parse_tracks_csv(tracks_csv(films[0]), "virtual.csv", CsvOptions{});
  ASSERT_EQ(tracks.size(), 45u);
  EstimatorSettings s;
  s.contact_height     = p.height - p.shot_radius();
  s.detection_distance = 1e-5;
  const auto truth     = sim.impacts();
  ASSERT_GT(truth.size(), 300u);
  for (std::size_t r = 0; r < 2; ++r)
    {
      const double f = cam.frame_rates[r];
      s.estimator    = Estimator::ballistic;
      const auto b   = compare_with_truth(
        detect_impacts(r == 0 ? tracks : films[r], s), truth, f, cam.start, cam.end, p.gravity);
      s.estimator  = Estimator::two_frame;
      const auto t = compare_with_truth(
        detect_impacts(r == 0 ? tracks : films[r], s), truth, f, cam.start, cam.end, p.gravity);
      std::printf("virtual camera %.0f Hz: true %zu matched %zu false %zu, ballistic bias %+.4f (sd %.4f, "
                  "median %+.4f), two frame %+.4f (sd %.4f, median %+.4f), g/f %.4f\n",
                  f,
                  b.true_count,
                  b.matched,
                  b.false_count,
                  b.bias_mean,
                  b.bias_sd,
                  b.bias_median,
                  t.bias_mean,
                  t.bias_sd,
                  t.bias_median,
                  t.theory_two_frame);
      EXPECT_GT(b.matched, 0.9 * b.true_count) << f;
      EXPECT_LT(b.false_count, 0.05 * b.true_count + 2) << f;
      // Collisions with other shot in the incoming frame pair give outliers
      // (a positive mean); the median error of the exact extrapolation is
      // small, and the two estimators differ by the gravity term g (t_c - t_mid),
      // mean g / f.
      EXPECT_LT(std::fabs(b.bias_median), 0.01) << f;
      EXPECT_NEAR(t.bias_median - b.bias_median, g / f, 0.25 * g / f) << f;
      EXPECT_NEAR(t.bias_mean - b.bias_mean, g / f, 0.25 * g / f) << f;
    }
}

// Exposure: the tracked position is the mean of M sub-samples over the
// exposure; on a free-flight parabola that is r(t_k) - g/2 mean(s_m^2),
// mean(s_m^2) = tau^2/12 (1 - 1/M^2) for the midpoint sub-samples. Two
// identical simulations (same seed) filmed with and without exposure: the
// median difference over all frames (a few frames hold a contact) is that.
TEST(VirtualCamera, ExposureCentroidOnParabolas)
{
  usp::dynamics::ChamberParameters p; // the experiment chamber: few contacts
  p.height        = 0.36;
  p.shot_count    = 50;
  p.shot_diameter = 0.002;
  p.end_time      = 0.4;
  p.warm_up_time  = 0.2;
  p.seed          = 4;
  CameraSetup cam;
  cam.frame_rates = {1000};
  cam.start       = p.warm_up_time;
  cam.end         = p.end_time;
  std::vector<std::vector<Track>> film[2];
  for (int k = 0; k < 2; ++k)
    {
      usp::dynamics::Simulation sim(p);
      sim.run_until(p.warm_up_time);
      cam.exposure    = k == 0 ? 0.0 : 4e-4;
      cam.sub_samples = 4;
      // Same frame times: shift the start by half the exposure.
      cam.start = p.warm_up_time + (k == 0 ? 2e-4 : 0.0);
      film[k]   = record(sim, cam);
    }
  std::vector<double> dz, dx;
  for (std::size_t i = 0; i < film[0][0].size(); ++i)
    {
      const Track &a = film[0][0][i], &b = film[1][0][i];
      const std::size_t n = std::min(a.t.size(), b.t.size());
      for (std::size_t k = 0; k < n; ++k)
        {
          ASSERT_NEAR(a.t[k], b.t[k], 1e-12);
          dz.push_back(b.z[k] - a.z[k]);
          dx.push_back(b.x[k] - a.x[k]);
        }
    }
  const double tau = 4e-4, expected = -0.5 * p.gravity * tau * tau / 12 * (1 - 1.0 / 16);
  EXPECT_NEAR(quantile(dz, 0.5), expected, 1e-3 * std::fabs(expected));
  EXPECT_NEAR(quantile(dx, 0.5), 0.0, 1e-12);
}
