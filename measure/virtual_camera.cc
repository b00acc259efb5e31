#include "measure/virtual_camera.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace usp::measure
{
  std::vector<std::vector<Track>>
    record(dynamics::Simulation &sim, const CameraSetup &setup, const std::function<void(double)> &progress)
  {
    const std::size_t n_shot = sim.size();
    const unsigned M         = setup.exposure > 0 ? std::max(1u, setup.sub_samples) : 1u;
    const std::size_t n_rate = setup.frame_rates.size();
    // Every sub-sample time of every camera, in time order.
    struct Sample
    {
      double t;
      std::uint32_t rate, frame;
    };
    std::vector<Sample> samples;
    std::vector<std::size_t> n_frames(n_rate);
    for (std::size_t r = 0; r < n_rate; ++r)
      {
        const double f = setup.frame_rates[r];
        // Frames whose whole exposure lies inside the window.
        const double t0 = setup.start + 0.5 * setup.exposure;
        const double t1 = setup.end - 0.5 * setup.exposure;
        n_frames[r] = t1 >= t0 ? static_cast<std::size_t>(std::floor((t1 - t0) * f * (1 + 1e-12))) + 1 : 0;
        for (std::size_t k = 0; k < n_frames[r]; ++k)
          {
            const double tk = t0 + k / f;
            for (unsigned m = 0; m < M; ++m)
              {
                const double t = M == 1 ? tk : tk - 0.5 * setup.exposure + (m + 0.5) * setup.exposure / M;
                samples.push_back({t, static_cast<std::uint32_t>(r), static_cast<std::uint32_t>(k)});
              }
          }
      }
    std::stable_sort(samples.begin(), samples.end(), [](const Sample &a, const Sample &b) {
      return a.t < b.t;
    });

    // Accumulated centroids: sums[r][shot] per frame, 3 coordinates.
    std::vector<std::vector<double>> sums(n_rate);
    for (std::size_t r = 0; r < n_rate; ++r)
      sums[r].assign(n_frames[r] * n_shot * 3, 0.0);
    std::size_t count = 0;
    for (const Sample &s : samples)
      {
        if (s.t > sim.time())
          sim.run_until(s.t);
        double *row = &sums[s.rate][(static_cast<std::size_t>(s.frame) * n_shot) * 3];
        for (std::size_t i = 0; i < n_shot; ++i)
          {
            const Eigen::Vector3d p = sim.position(i);
            row[3 * i] += p[0];
            row[3 * i + 1] += p[1];
            row[3 * i + 2] += p[2];
          }
        if (progress && (++count % 2000) == 0)
          progress(s.t);
      }
    if (sim.time() < setup.end)
      sim.run_until(setup.end);

    std::mt19937_64 rng(setup.seed);
    std::vector<std::vector<Track>> out(n_rate);
    for (std::size_t r = 0; r < n_rate; ++r)
      {
        const double f = setup.frame_rates[r];
        out[r].resize(n_shot);
        for (std::size_t i = 0; i < n_shot; ++i)
          {
            Track &tr = out[r][i];
            tr.id     = static_cast<std::int64_t>(i);
            tr.t.resize(n_frames[r]);
            tr.x.resize(n_frames[r]);
            tr.z.resize(n_frames[r]);
            if (setup.cameras == 2)
              tr.y.resize(n_frames[r]);
          }
        // Noise drawn frame by frame, shot by shot, in a fixed order.
        for (std::size_t k = 0; k < n_frames[r]; ++k)
          for (std::size_t i = 0; i < n_shot; ++i)
            {
              Track &tr       = out[r][i];
              const double *c = &sums[r][(k * n_shot + i) * 3];
              tr.t[k]         = setup.start + 0.5 * setup.exposure + k / f;
              const double nx = setup.noise > 0 ? setup.noise * dynamics::standard_normal(rng) : 0.0;
              const double nz = setup.noise > 0 ? setup.noise * dynamics::standard_normal(rng) : 0.0;
              tr.x[k]         = c[0] / M + nx;
              tr.z[k]         = c[2] / M + nz;
              if (setup.cameras == 2)
                tr.y[k] = c[1] / M + (setup.noise > 0 ? setup.noise * dynamics::standard_normal(rng) : 0.0);
            }
        std::vector<double>().swap(sums[r]);
      }
    return out;
  }

  BiasStatistics compare_with_truth(const std::vector<MeasuredImpact> &measured,
                                    const std::vector<dynamics::SampleImpact> &truth,
                                    double frame_rate,
                                    double start,
                                    double end,
                                    double gravity)
  {
    BiasStatistics b;
    b.frame_rate       = frame_rate;
    b.theory_two_frame = gravity / frame_rate;
    const double dt    = 1.0 / frame_rate;
    std::vector<char> used(truth.size(), 0);
    for (const auto &t : truth)
      b.true_count += t.time >= start + 2 * dt && t.time <= end - dt;
    b.detected = measured.size();
    std::vector<double> dv, da;
    for (const MeasuredImpact &m : measured)
      {
        std::size_t best = truth.size();
        double best_gap  = dt;
        for (std::size_t j = 0; j < truth.size(); ++j)
          if (!used[j] && static_cast<std::int64_t>(truth[j].shot) == m.track)
            {
              const double gap = std::fabs(truth[j].time - m.time);
              if (gap <= best_gap)
                {
                  best_gap = gap;
                  best     = j;
                }
            }
        if (best == truth.size())
          {
            ++b.false_count;
            continue;
          }
        used[best] = 1;
        // A true impact outside the detectable window: neither matched nor false.
        if (!(truth[best].time >= start + 2 * dt && truth[best].time <= end - dt))
          continue;
        dv.push_back(m.normal_velocity - truth[best].normal_velocity);
        da.push_back(m.angle_deg - truth[best].angle_deg);
      }
    b.matched    = dv.size();
    auto mean_sd = [](const std::vector<double> &v, double &mean, double &sd) {
      mean = sd = 0;
      if (v.empty())
        return;
      for (double x : v)
        mean += x;
      mean /= v.size();
      for (double x : v)
        sd += (x - mean) * (x - mean);
      sd = v.size() > 1 ? std::sqrt(sd / (v.size() - 1)) : 0.0;
    };
    mean_sd(dv, b.bias_mean, b.bias_sd);
    mean_sd(da, b.angle_bias_mean, b.angle_bias_sd);
    if (!dv.empty())
      {
        std::vector<double> sorted = dv;
        std::sort(sorted.begin(), sorted.end());
        const std::size_t h = sorted.size() / 2;
        b.bias_median       = sorted.size() % 2 ? sorted[h] : 0.5 * (sorted[h - 1] + sorted[h]);
        std::size_t off     = 0;
        for (double x : dv)
          off += std::fabs(x) > 0.13;
        b.share_off_by_bin = static_cast<double>(off) / dv.size();
      }
    b.bias_stderr = b.matched ? b.bias_sd / std::sqrt(static_cast<double>(b.matched)) : 0.0;
    return b;
  }

  std::vector<dynamics::SampleImpact> as_sample_impacts(const std::vector<MeasuredImpact> &m,
                                                        double default_y)
  {
    std::vector<dynamics::SampleImpact> out;
    out.reserve(m.size());
    for (const MeasuredImpact &i : m)
      {
        dynamics::SampleImpact s;
        s.time            = i.time;
        s.shot            = static_cast<std::uint32_t>(std::max<std::int64_t>(0, i.track));
        s.x               = i.x;
        s.y               = i.three_d ? i.y : default_y;
        s.velocity_before = Eigen::Vector3d(i.vx, i.three_d ? i.vy : 0.0, i.normal_velocity);
        s.velocity_after =
          Eigen::Vector3d(0, 0, std::isfinite(i.rebound_velocity) ? -i.rebound_velocity : 0.0);
        s.normal_velocity = i.normal_velocity;
        s.angle_deg       = i.angle_deg;
        out.push_back(s);
      }
    return out;
  }
} // namespace usp::measure
