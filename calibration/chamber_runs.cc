#include "calibration/chamber_runs.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <memory>
#include <thread>

#include "dynamics/simulation.h"
#include "measure/virtual_camera.h"

namespace usp::calibration
{

  ReplicaRun run_replica(const dynamics::ChamberParameters &p, const std::vector<Target> &targets)
  {
    ReplicaRun out;
    out.values.summary.assign(targets.size(), 0.0);
    out.values.filmed.assign(targets.size(), {});
    const auto start = std::chrono::steady_clock::now();
    std::unique_ptr<dynamics::Simulation> sim;
    auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
    auto stopped = [&] {
      if (!sim->stopped())
        return false;
      out.ok      = false;
      out.failure = sim->stop_message();
      return true;
    };
    try
      {
        sim = std::make_unique<dynamics::Simulation>(p);
        sim->run_until(p.warm_up_time);
        if (stopped())
          return out;
        const Target *camera = nullptr;
        for (const auto &t : targets)
          if (t.quantity == Quantity::impact_set)
            camera = &t;
        if (camera)
          {
            measure::CameraSetup setup;
            setup.frame_rates.clear();
            for (const auto &t : targets)
              if (t.quantity == Quantity::impact_set &&
                  std::find(setup.frame_rates.begin(), setup.frame_rates.end(), t.camera.frame_rate) ==
                    setup.frame_rates.end())
                setup.frame_rates.push_back(t.camera.frame_rate);
            setup.cameras = camera->camera.cameras;
            setup.noise   = camera->camera.noise;
            setup.start   = p.warm_up_time;
            setup.end = camera->camera.recording > 0 ? std::min(p.end_time, p.warm_up_time + camera->camera.recording)
                                                     : p.end_time;
            setup.seed       = p.seed + 1000003;
            const auto films = measure::record(*sim, setup);
            if (stopped())
              return out;
            for (std::size_t k = 0; k < targets.size(); ++k)
              if (targets[k].quantity == Quantity::impact_set)
                {
                  const std::size_t r = std::find(setup.frame_rates.begin(),
                                                  setup.frame_rates.end(),
                                                  targets[k].camera.frame_rate) -
                                        setup.frame_rates.begin();
                  out.values.filmed[k] =
                    impact_set_values(targets[k], measure::detect_impacts(films[r], targets[k].camera.estimator));
                }
          }
        sim->run_until(p.end_time);
        if (stopped())
          return out;
        for (std::size_t k = 0; k < targets.size(); ++k)
          if (targets[k].quantity != Quantity::impact_set)
            out.values.summary[k] = summary_value(targets[k], sim->impacts(), p);
        out.values.sample_impacts = sim->impacts().size();
      }
    catch (const dynamics::PlacementError &e)
      {
        out.ok      = false;
        out.failure = std::string("initial placement: ") + e.what();
      }
    catch (const std::exception &e)
      {
        out.ok      = false;
        out.failure = e.what();
      }
    out.wall_seconds = seconds();
    if (sim)
      {
        out.events       = sim->counts().events();
        out.simulated_to = sim->time();
      }
    return out;
  }

  std::vector<ReplicaRun> run_batch(const std::vector<dynamics::ChamberParameters> &jobs,
                                    const std::vector<Target> &targets,
                                    unsigned threads)
  {
    std::vector<ReplicaRun> out(jobs.size());
    if (threads == 0)
      threads = std::max(1u, std::thread::hardware_concurrency());
    threads = static_cast<unsigned>(std::min<std::size_t>(threads, jobs.size()));
    std::atomic<std::size_t> next{0};
    auto worker = [&] {
      for (std::size_t j; (j = next++) < jobs.size();)
        out[j] = run_replica(jobs[j], targets);
    };
    std::vector<std::thread> pool;
    for (unsigned t = 1; t < threads; ++t)
      pool.emplace_back(worker);
    worker();
    for (auto &t : pool)
      t.join();
    return out;
  }
} // namespace usp::calibration
