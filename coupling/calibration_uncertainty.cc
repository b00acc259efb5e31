// Stage 3c of the pipeline: the calibrated parameters' uncertainty
// (calibration_uncertainty.h).
#include "coupling/calibration_uncertainty.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <sstream>

#include "common/errors.h"
#include "coupling/chamber_stage.h"
#include "coupling/impact_distribution.h"

namespace usp::coupling
{
  namespace
  {
    const std::string std_entry = "Pipeline/Calibration uncertainty/Standard deviation";

    std::string trim(const std::string &s)
    {
      const auto a = s.find_first_not_of(" \t");
      const auto b = s.find_last_not_of(" \t");
      return a == std::string::npos ? "" : s.substr(a, b - a + 1);
    }

    std::string exact(double v)
    {
      char text[40];
      std::snprintf(text, sizeof(text), "%.17g", v);
      return text;
    }

    /// The value of Chamber/PATH (PRM at the top level); InputError if it
    /// is no numeric chamber entry.
    double entry_value(dealii::ParameterHandler &prm, const std::string &path)
    {
      std::vector<std::string> sections{"Chamber"};
      std::string rest = path;
      for (std::size_t slash; (slash = rest.find('/')) != std::string::npos; rest = rest.substr(slash + 1))
        sections.push_back(trim(rest.substr(0, slash)));
      try
        {
          return prm.get_double(sections, trim(rest));
        }
      catch (const std::exception &)
        {
          throw InputError("entry 'Pipeline/Calibration uncertainty/Parameters': '" + path +
                           "' is no numeric entry of the Chamber section (paths like 'Restitution/V0 "
                           "shot'; see `usp pipeline --print-parameters`)");
        }
    }

    /// Sets every entry to its value + SHIFT (InputError naming the entry and
    /// its range if that leaves it), calls F, restores the values.
    template <typename F>
    void with_shift(const CalibrationParameters &c, dealii::ParameterHandler &prm, double shift, F &&f)
    {
      std::vector<std::string> old;
      for (const auto &path : c.entries)
        {
          old.push_back(exact(entry_value(prm, path)));
        }
      const auto restore = [&](std::size_t n) {
        for (std::size_t i = 0; i < n; ++i)
          set_parameter(prm, "Chamber/" + c.entries[i] + "=" + old[i]);
      };
      for (std::size_t i = 0; i < c.entries.size(); ++i)
        {
          const double v = std::stod(old[i]) + shift;
          try
            {
              set_parameter(prm, "Chamber/" + c.entries[i] + "=" + exact(v));
            }
          catch (const InputError &e)
            {
              restore(i);
              throw InputError("entry '" + std_entry + "' = " + exact(c.standard_deviation) + ": 'Chamber/" +
                               c.entries[i] + "' = " + old[i] + (shift < 0 ? " - " : " + ") +
                               exact(c.standard_deviation) + " = " + exact(v) +
                               " leaves the entry's declared range (" + e.what() + ")");
            }
        }
      try
        {
          f();
        }
      catch (...)
        {
          restore(c.entries.size());
          throw;
        }
      restore(c.entries.size());
    }
  } // namespace

  void declare_calibration_parameters(dealii::ParameterHandler &prm)
  {
    using namespace dealii;
    prm.enter_subsection("Calibration uncertainty");
    prm.declare_entry("Parameters",
                      "Restitution/V0 shot, Restitution/V0 wall, Restitution/V0 top, Restitution/V0 bot",
                      Patterns::List(Patterns::Anything(), 1),
                      "The chamber entries (paths below the Chamber section, comma separated) that one "
                      "calibrated value sets (`usp calibrate`, docs/theory_calibration.md); each is shifted "
                      "by -+ Standard deviation.");
    prm.declare_entry("Standard deviation",
                      "0",
                      Patterns::Double(0, 1e30),
                      "Standard deviation of the calibrated value, in the entries' unit (m/s for the V0 "
                      "thresholds), >= 0. 0: off. Otherwise the chamber reruns at value - and + it (same "
                      "seed), both records are averaged with the velocity nodes' profiles, and half the "
                      "spread of the averaged peak relative to the central one enters the error budget "
                      "(calibration). value -+ it must stay in each entry's declared range.");
    prm.declare_entry("Method",
                      "rerun",
                      Patterns::Selection("rerun"),
                      "rerun: two more chamber runs at value -+ Standard deviation with common random "
                      "numbers, no new impact model runs (a node is added only if a shifted record "
                      "reaches more than 2 % beyond the last one).");
    prm.leave_subsection();
  }

  CalibrationParameters parse_calibration_parameters(dealii::ParameterHandler &prm)
  {
    CalibrationParameters c;
    usp::ParameterSection s(prm, "Calibration uncertainty");
    std::stringstream list(prm.get("Parameters"));
    for (std::string item; std::getline(list, item, ',');)
      if (!trim(item).empty())
        c.entries.push_back(trim(item));
    c.standard_deviation = prm.get_double("Standard deviation");
    c.method             = prm.get("Method");
    return c;
  }

  void check_calibration_parameters(const CalibrationParameters &c, dealii::ParameterHandler &prm)
  {
    for (const auto &path : c.entries)
      entry_value(prm, path);
    if (c.standard_deviation > 0)
      for (const double sign : {-1.0, 1.0})
        with_shift(c, prm, sign * c.standard_deviation, [] {});
  }

  CalibrationUncertainty rerun_calibrated_chamber(const CalibrationParameters &c,
                                                  const dynamics::ChamberParameters &chamber,
                                                  int replicas,
                                                  const impact_fe::ImpactParameters &ip,
                                                  VelocityNodes &nodes,
                                                  NodeRunner &runner,
                                                  usp::RunContext &ctx)
  {
    CalibrationUncertainty u;
    if (c.standard_deviation <= 0)
      return u;
    u.done               = true;
    u.standard_deviation = c.standard_deviation;
    for (std::size_t i = 0; i < c.entries.size(); ++i)
      {
        u.entries += (i ? ", " : "") + c.entries[i];
        u.central_values.push_back(entry_value(ctx.prm, c.entries[i]));
      }
    for (const double sign : {-1.0, 1.0})
      {
        dynamics::ChamberParameters shifted;
        with_shift(c, ctx.prm, sign * c.standard_deviation, [&] {
          usp::ParameterSection s(ctx.prm, "Chamber");
          shifted = parse_chamber_parameters(ctx.prm);
        });
        shifted.seed               = chamber.seed; // common random numbers
        const std::string name     = sign < 0 ? "minus" : "plus";
        ctx.folder.log("pipeline: calibration uncertainty, the chamber at " + u.entries + " " +
                       (sign < 0 ? "-" : "+") + " " + exact(c.standard_deviation));
        auto &v = sign < 0 ? u.velocities_minus : u.velocities_plus;
        v       = chamber_distribution(shifted, ctx, "chamber_calibration_" + name, replicas).record.normal_velocity;
        if (v.empty())
          throw SolverError("the chamber at " + u.entries + " " + (sign < 0 ? "-" : "+") + " the calibration's "
                            "standard deviation recorded no sample impact");
        const double v_max = *std::max_element(v.begin(), v.end());
        if (v_max > nodes.velocity.back() * 1.02)
          {
            nodes.insert({v_max}, runner.run({v_max}, "calibration uncertainty node", ip));
            ++u.nodes_added;
          }
      }
    return u;
  }

  void average_calibration(CalibrationUncertainty &u,
                           const VelocityNodes &nodes,
                           const ImpactAverage &central,
                           const std::vector<double> &change)
  {
    if (!u.done)
      return;
    std::vector<std::vector<double>> profiles;
    for (std::size_t k = 0; k < nodes.result.size(); ++k)
      profiles.push_back(nodes.profile(k));
    for (const double sign : {-1.0, 1.0})
      {
        std::vector<double> p =
          combine_profiles(node_weights(nodes.velocity, sign < 0 ? u.velocities_minus : u.velocities_plus), profiles);
        if (change.size() == p.size())
          for (std::size_t j = 0; j < p.size(); ++j)
            p[j] += change[j];
        (sign < 0 ? u.minus : u.plus) = profile_metrics(central.depth, p, central.round_off_Pa);
      }
    const ProfileMetrics &m = central.metrics;
    u.peak_relative_error   = m.peak_stress_Pa != 0
                                ? std::abs(u.plus.peak_stress_Pa - u.minus.peak_stress_Pa) / (2 * std::abs(m.peak_stress_Pa))
                                : std::nan("");
    u.depth_relative_error  = m.compressive_depth_m != 0 ? std::abs(u.plus.compressive_depth_m - u.minus.compressive_depth_m) /
                                                            (2 * m.compressive_depth_m)
                                                        : std::nan("");
  }

  void add_calibration_summary(JsonObject &s, const CalibrationUncertainty &u)
  {
    if (!u.done)
      return;
    const auto mean = [](const std::vector<double> &v) { return std::accumulate(v.begin(), v.end(), 0.0) / v.size(); };
    s.add("calibration_parameters", u.entries)
      .add("calibration_standard_deviation", u.standard_deviation)
      .add("calibration_central_value", u.central_values.front())
      .add("calibration_relative_error", u.peak_relative_error)
      .add("calibration_compressive_depth_relative_error", u.depth_relative_error)
      .add("calibration_minus_averaged_peak_residual_stress_Pa", u.minus.peak_stress_Pa)
      .add("calibration_plus_averaged_peak_residual_stress_Pa", u.plus.peak_stress_Pa)
      .add("calibration_minus_averaged_compressive_depth_m", u.minus.compressive_depth_m)
      .add("calibration_plus_averaged_compressive_depth_m", u.plus.compressive_depth_m)
      .add("calibration_minus_sample_impacts", static_cast<long long>(u.velocities_minus.size()))
      .add("calibration_plus_sample_impacts", static_cast<long long>(u.velocities_plus.size()))
      .add("calibration_minus_mean_normal_velocity_m_s", mean(u.velocities_minus))
      .add("calibration_plus_mean_normal_velocity_m_s", mean(u.velocities_plus))
      .add("calibration_nodes_added", u.nodes_added);
  }

  std::string calibration_report(const CalibrationUncertainty &u)
  {
    if (!u.done)
      return "";
    std::ostringstream md;
    md.precision(4);
    md << "\nCalibration uncertainty (" << u.entries << " = " << u.central_values.front() << " -+ "
       << u.standard_deviation << ", the chamber rerun with the same seed, the same node profiles): averaged "
       << "peak " << u.minus.peak_stress_Pa / 1e6 << " / " << u.plus.peak_stress_Pa / 1e6 << " MPa, compressive "
       << "depth " << u.minus.compressive_depth_m * 1e6 << " / " << u.plus.compressive_depth_m * 1e6
       << " um; relative error " << u.peak_relative_error << " on the peak (in the budget), "
       << u.depth_relative_error << " on the compressive depth; " << u.nodes_added << " node(s) added.\n";
    return md.str();
  }
} // namespace usp::coupling
