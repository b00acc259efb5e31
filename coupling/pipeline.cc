// The chamber-to-stress pipeline; the model is described in pipeline.h and
// docs/theory_pipeline.md.
#include "coupling/pipeline.h"

#include <deal.II/base/mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <numeric>
#include <random>
#include <sstream>

#include "common/errors.h"
#include "common/hdf5_file.h"
#include "common/json.h"
#include "common/launch.h"
#include "common/run_folder.h"
#include "coupling/chamber_stage.h"
#include "coupling/node_store.h"
#include "coupling/oblique_impacts.h"
#include "coupling/sample_maps.h"
#include "dynamics/restitution.h"
#include "impact_fe/impact_model.h"
#include "impact_fe/impact_parameters.h"

namespace usp::coupling
{
  using impact_fe::ImpactParameters;
  using impact_fe::ImpactResult;

  // ---------------------------------------------------------------------
  // Profiles and their measures
  ProfileMetrics profile_metrics(const std::vector<double> &z, const std::vector<double> &s)
  {
    ProfileMetrics m;
    if (z.size() < 2 || s.size() != z.size())
      return m;
    const auto peak = std::min_element(s.begin(), s.end()) - s.begin();
    if (s[peak] >= 0)
      return m;
    m.peak_stress_Pa      = s[peak];
    m.depth_of_peak_m     = z[peak];
    m.compressive_depth_m = z.back();
    for (std::size_t i = peak; i + 1 < s.size(); ++i)
      if (s[i] < 0 && s[i + 1] >= 0)
        {
          m.compressive_depth_m = z[i] + (z[i + 1] - z[i]) * (-s[i]) / (s[i + 1] - s[i]);
          break;
        }
    // Trapezoidal rule on min(sigma, 0), splitting segments at sign changes.
    for (std::size_t i = 0; i + 1 < s.size(); ++i)
      {
        const double a = s[i], b = s[i + 1], h = z[i + 1] - z[i];
        if (a <= 0 && b <= 0)
          m.compressive_integral_N_m += 0.5 * (a + b) * h;
        else if (a < 0 && b > 0)
          m.compressive_integral_N_m += 0.5 * a * h * (-a) / (b - a);
        else if (a > 0 && b < 0)
          m.compressive_integral_N_m += 0.5 * b * h * (-b) / (a - b);
      }
    return m;
  }

  std::pair<std::size_t, double> locate(const std::vector<double> &nodes, double v)
  {
    if (nodes.size() < 2 || v <= nodes.front())
      return {0, 0.0};
    if (v >= nodes.back())
      return {nodes.size() - 2, 1.0};
    const std::size_t k = std::upper_bound(nodes.begin(), nodes.end(), v) - nodes.begin() - 1;
    return {k, (v - nodes[k]) / (nodes[k + 1] - nodes[k])};
  }

  std::vector<double> node_weights(const std::vector<double> &nodes, const std::vector<double> &velocities)
  {
    std::vector<double> w(nodes.size(), 0.0);
    if (velocities.empty())
      return w;
    for (const double v : velocities)
      {
        if (nodes.size() == 1)
          {
            w[0] += 1;
            continue;
          }
        const auto [k, lambda] = locate(nodes, v);
        w[k] += 1 - lambda;
        w[k + 1] += lambda;
      }
    for (double &x : w)
      x /= velocities.size();
    return w;
  }

  std::vector<double> combine_profiles(const std::vector<double> &w,
                                       const std::vector<std::vector<double>> &profiles)
  {
    std::vector<double> out(profiles.front().size(), 0.0);
    for (std::size_t k = 0; k < w.size(); ++k)
      if (w[k] != 0)
        for (std::size_t j = 0; j < out.size(); ++j)
          out[j] += w[k] * profiles[k][j];
    return out;
  }

  namespace
  {
    // -------------------------------------------------------------------
    // Parameters
    struct PipelineParameters
    {
      std::string impacts_file;
      double tolerance                 = 0.03;
      int initial_nodes                = 5;
      int maximum_nodes                = 24;
      std::string refinement_criterion = "averaged profile";
      int chamber_replicas             = 1;
      bool inertia_check               = true;
      bool print_average_profile       = true;
      int bootstrap_samples            = 200;
      bool discretisation_check        = true;
      bool make_plots                  = true;
      bool two_way                     = false;
      bool resolution_from_tolerance   = false;
      double map_cell_size             = 5e-3;
      int minimum_impacts_per_cell     = 30;
      double target_coverage           = 0.98;
      ObliqueParameters oblique;
    };

    void declare(dealii::ParameterHandler &prm)
    {
      using namespace dealii;
      prm.enter_subsection("Pipeline");
      prm.declare_entry("Impacts file",
                        "",
                        Patterns::Anything(),
                        "An impacts.h5 written by `usp chamber`, used instead of running the Chamber section "
                        "(its normal velocities are read; the Chamber section is then ignored). Empty: run "
                        "the chamber.");
      prm.declare_entry("Tolerance",
                        "0.03",
                        Patterns::Double(1e-4, 0.5),
                        "Target relative error of the interpolated residual stress profile between velocity "
                        "nodes, relative to the largest |sigma_rr| of all nodes. A node is added where the "
                        "profile computed at an interval's midpoint differs from the interpolation by more. "
                        "Unitless, in [1e-4, 0.5].");
      prm.declare_entry("Initial nodes",
                        "5",
                        Patterns::Integer(2, 50),
                        "Velocity nodes placed at quantiles of the impact velocity distribution before the "
                        "adaptive refinement (the lowest at the 1 % quantile, the highest at the largest "
                        "recorded velocity). Integer in [2, 50].");
      prm.declare_entry("Maximum nodes",
                        "24",
                        Patterns::Integer(2, 400),
                        "Largest number of impact model runs at velocity nodes (the refinement stops there "
                        "and the run reports the tolerance as not met). Integer in [2, 400].");
      prm.declare_entry(
        "Refinement criterion",
        "averaged profile",
        Patterns::Selection("averaged profile|every profile"),
        "Where velocity nodes are added. averaged profile: the interpolation error of each interval "
        "(sup over depth at its midpoint, relative to the largest |sigma_rr| of all nodes) is "
        "weighted by the interval's share of the impacts; intervals are bisected, largest "
        "contribution first, until the sum (the error of the averaged profile, with the halves of a "
        "checked interval predicted at a quarter of its error) is below Tolerance. every profile: "
        "every interval holding impacts is bisected until its own error is below Tolerance (the "
        "profile at every velocity is interpolated within Tolerance; many more runs).");
      prm.declare_entry(
        "Stress profile",
        "print average",
        Patterns::Selection("print average|centre"),
        "Which residual stress profile of an impact is averaged, refined and compared: print "
        "average (sigma_rr averaged over the print radius at each depth, what an X-ray measurement "
        "over the peened area sees; it converges fastest with the mesh) or centre (on the axis under "
        "the print centre). pipeline.h5 holds both.");
      prm.declare_entry(
        "Target inertia check",
        "true",
        Patterns::Bool(),
        "With the quasi-static target (Impact/Time stepping/Target inertia = false): run the fastest "
        "node once more with the dynamic (Newmark) target and compare the peak residual stress. "
        "Within Tolerance/3 the quasi-static target is kept and the difference enters the error "
        "budget; beyond it, every node is recomputed with the dynamic target and the run says so.");
      prm.declare_entry(
        "Chamber replicas",
        "1",
        Patterns::Integer(1, 1000),
        "Independent chamber runs with the seeds seed, seed+1, ...; their sample impacts are pooled "
        "and the spread of their mean normal velocities is reported. Under mpirun they are shared "
        "out over the ranks. Integer in [1, 1000].");
      prm.declare_entry("Bootstrap samples",
                        "200",
                        Patterns::Integer(0, 100000),
                        "Bootstrap resamples of the impacts for the sampling error of the averaged profile "
                        "(0: none). Integer in [0, 100000].");
      prm.declare_entry(
        "Discretisation check",
        "true",
        Patterns::Bool(),
        "Run the mean-velocity impact once more with 1.5 times the cells per contact radius and "
        "report the change of the peak residual stress, extrapolated (Richardson, order 2), as "
        "the impact model's discretisation error.");
      prm.declare_entry(
        "Impact resolution",
        "fixed",
        Patterns::Selection("fixed|from tolerance"),
        "fixed: the impact mesh of the Impact section. from tolerance: the pipeline picks the "
        "coarsest 'Cells per contact radius' (3, 4, 6, 8, 12, 16, 24, 32) whose peak residual "
        "stress at the mean velocity changes by less than Tolerance/3 against the next finer "
        "one, and reports that change as the discretisation error (Discretisation check is "
        "then implied).");
      prm.declare_entry(
        "Restitution of the sample",
        "study power law",
        Patterns::Selection("study power law|from impact model"),
        "study power law: the chamber uses its Restitution section for the sample (C_TOP0, "
        "V_TOP0). from impact model: after the nodes are computed, the chamber runs once more "
        "with the impact model's restitution versus velocity for the sample (a table over the "
        "nodes), and the run reports how the impacts and the averaged profile change.");
      prm.declare_entry("Make plots",
                        "true",
                        Patterns::Bool(),
                        "Draw the PNG plots with /usr/bin/python3 (matplotlib, h5py).");
      prm.enter_subsection("Maps");
      prm.declare_entry(
        "Cell size",
        "5e-3",
        Patterns::Double(0, 1),
        "Edge of the cells of the sample maps (impact density, normal velocity, coverage, residual "
        "stress per cell), m; rounded so that whole cells tile the sample. 0: no maps.");
      prm.declare_entry("Minimum impacts per cell",
                        "30",
                        Patterns::Integer(1, 1000000),
                        "Cells with fewer impacts are flagged (and a warning printed): their statistics are "
                        "dominated by sampling noise. Integer >= 1.");
      prm.declare_entry(
        "Target coverage",
        "0.98",
        Patterns::Double(0.01, 0.9999),
        "Coverage whose peening time is mapped (Avrami law, so 1 is never reached), fraction in "
        "[0.01, 0.9999].");
      prm.leave_subsection();
      declare_oblique_parameters(prm);
      prm.leave_subsection();
      prm.enter_subsection("Chamber");
      declare_chamber_parameters(prm);
      prm.leave_subsection();
      prm.enter_subsection("Impact");
      impact_fe::declare_impact_parameters(prm);
      prm.leave_subsection();
    }

    struct AllParameters
    {
      PipelineParameters pipeline;
      dynamics::ChamberParameters chamber;
      ImpactParameters impact;
    };

    AllParameters parse(dealii::ParameterHandler &prm)
    {
      AllParameters a;
      prm.enter_subsection("Pipeline");
      a.pipeline.impacts_file              = prm.get("Impacts file");
      a.pipeline.tolerance                 = prm.get_double("Tolerance");
      a.pipeline.initial_nodes             = prm.get_integer("Initial nodes");
      a.pipeline.maximum_nodes             = prm.get_integer("Maximum nodes");
      a.pipeline.refinement_criterion      = prm.get("Refinement criterion");
      a.pipeline.chamber_replicas          = prm.get_integer("Chamber replicas");
      a.pipeline.inertia_check             = prm.get_bool("Target inertia check");
      a.pipeline.print_average_profile     = prm.get("Stress profile") == "print average";
      a.pipeline.bootstrap_samples         = prm.get_integer("Bootstrap samples");
      a.pipeline.discretisation_check      = prm.get_bool("Discretisation check");
      a.pipeline.make_plots                = prm.get_bool("Make plots");
      a.pipeline.two_way                   = prm.get("Restitution of the sample") == "from impact model";
      a.pipeline.resolution_from_tolerance = prm.get("Impact resolution") == "from tolerance";
      prm.enter_subsection("Maps");
      a.pipeline.map_cell_size            = prm.get_double("Cell size");
      a.pipeline.minimum_impacts_per_cell = prm.get_integer("Minimum impacts per cell");
      a.pipeline.target_coverage          = prm.get_double("Target coverage");
      prm.leave_subsection();
      a.pipeline.oblique = parse_oblique_parameters(prm);
      prm.leave_subsection();
      if (a.pipeline.maximum_nodes < a.pipeline.initial_nodes)
        throw InputError(
          "entry 'Pipeline/Maximum nodes' = " + std::to_string(a.pipeline.maximum_nodes) +
          ": must be at least 'Pipeline/Initial nodes' = " + std::to_string(a.pipeline.initial_nodes));
      if (!a.pipeline.impacts_file.empty() && !file_exists(a.pipeline.impacts_file))
        throw InputError("entry 'Pipeline/Impacts file': the file '" + a.pipeline.impacts_file +
                         "' does not exist");
      prm.enter_subsection("Chamber");
      try
        {
          a.chamber = parse_chamber_parameters(prm);
        }
      catch (...)
        {
          prm.leave_subsection();
          throw;
        }
      prm.leave_subsection();
      prm.enter_subsection("Impact");
      try
        {
          a.impact = impact_fe::parse_impact_parameters(prm);
        }
      catch (...)
        {
          prm.leave_subsection();
          throw;
        }
      prm.leave_subsection();
      a.chamber.seed = static_cast<std::uint64_t>(prm.get_integer("Random seed"));
      if (a.pipeline.map_cell_size > std::max(a.chamber.length, a.chamber.width))
        throw InputError("entry 'Pipeline/Maps/Cell size' = " + std::to_string(a.pipeline.map_cell_size) +
                         " m: must not exceed the sample (Chamber/Chamber/Length and Width)");
      return a;
    }

    // -------------------------------------------------------------------
    // Impact runs at the nodes: stored one file per node (restart), shared
    // out over the MPI ranks.
    std::string fingerprint(const ImpactParameters &p)
    {
      // Everything that changes a node's result: a node file with another
      // fingerprint is recomputed, never reused.
      std::ostringstream s;
      s.precision(17);
      const auto &t = p.target;
      s << p.diameter_m << ' ' << p.density_kg_m3 << ' ' << p.rigid << ' ' << p.shot_youngs_modulus_Pa << ' '
        << p.shot_poisson_ratio << ' ' << t.name << ' ' << t.youngs_modulus_Pa << ' ' << t.poisson_ratio
        << ' ' << t.density_kg_m3 << ' ' << static_cast<int>(t.law) << ' ' << t.yield_stress_Pa << ' '
        << t.hardening_modulus_Pa << ' ' << t.voce_saturation_Pa << ' ' << t.voce_rate << ' ' << t.jc_A_Pa
        << ' ' << t.jc_B_Pa << ' ' << t.jc_n << ' ' << t.jc_C << ' ' << t.jc_reference_rate_1_s << ' '
        << t.kinematic_modulus_Pa << ' ' << t.dynamic_recovery << ' ' << p.target_size << ' '
        << p.fine_zone_radius << ' ' << p.fine_zone_depth << ' ' << p.cells_per_contact_radius << ' '
        << p.grading_ratio << ' ' << p.refinement_level << ' ' << p.fe_degree << ' '
        << p.steps_per_contact_time << ' ' << p.newton_tolerance << ' ' << p.profile_depth_m << ' '
        << p.profile_points << ' ' << p.dynamic_target << ' ' << p.adaptive_steps << ' '
        << p.adaptive_edge_cells << ' ' << p.adaptive_force_change << ' ' << p.adaptive_min_steps << ' '
        << p.adaptive_max_steps << ' ' << p.mean_dilatation;
      return s.str();
    }

    // The parts of an ImpactResult the pipeline uses, as one vector.
    constexpr int n_scalars = 12;
    std::vector<double> pack(const ImpactResult &r)
    {
      std::vector<double> v = {r.impact_velocity_m_s,
                               r.restitution,
                               r.print_diameter_m,
                               r.print_depth_m,
                               r.peak_residual_stress_Pa,
                               r.depth_of_peak_m,
                               r.compressive_depth_m,
                               r.wall_time_s,
                               r.converged ? 1.0 : 0.0,
                               static_cast<double>(r.dofs),
                               r.peak_force_N,
                               static_cast<double>(r.depth_m.size())};
      for (const auto *p : {&r.depth_m,
                            &r.sigma_rr_centre_Pa,
                            &r.sigma_zz_centre_Pa,
                            &r.sigma_rr_print_average_Pa,
                            &r.peeq_centre})
        {
          if (p->size() != r.depth_m.size())
            throw std::logic_error("impact result: profiles of unequal length");
          v.insert(v.end(), p->begin(), p->end());
        }
      return v;
    }

    ImpactResult unpack(const std::vector<double> &v)
    {
      ImpactResult r;
      r.impact_velocity_m_s     = v.at(0);
      r.restitution             = v[1];
      r.print_diameter_m        = v[2];
      r.print_depth_m           = v[3];
      r.peak_residual_stress_Pa = v[4];
      r.depth_of_peak_m         = v[5];
      r.compressive_depth_m     = v[6];
      r.wall_time_s             = v[7];
      r.converged               = v[8] > 0.5;
      r.dofs                    = static_cast<int>(v[9]);
      r.peak_force_N            = v[10];
      const std::size_t n       = static_cast<std::size_t>(v[11]);
      if (v.size() != n_scalars + 5 * n)
        throw std::runtime_error("corrupt node record");
      auto take = [&](int i) {
        return std::vector<double>(v.begin() + n_scalars + i * n, v.begin() + n_scalars + (i + 1) * n);
      };
      r.depth_m                   = take(0);
      r.sigma_rr_centre_Pa        = take(1);
      r.sigma_zz_centre_Pa        = take(2);
      r.sigma_rr_print_average_Pa = take(3);
      r.peeq_centre               = take(4);
      return r;
    }

    class NodeRunner
    {
    public:
      NodeRunner(RunFolder &folder, const ImpactParameters &p, const std::string &restart_dir)
          : folder(folder)
          , p(p)
          , dir(folder.path("nodes"))
          , restart_dir(restart_dir.empty() ? "" : restart_dir + "/nodes")
          , rank(dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD))
          , ranks(dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD))
      {
        // A fresh run computes everything; only --restart reuses nodes.
        if (restart_dir.empty() && rank == 0)
          std::filesystem::remove_all(dir);
        MPI_Barrier(MPI_COMM_WORLD);
        std::filesystem::create_directories(dir);
      }

      /// Runs computed and reused, over all ranks (collective).
      int total_computed() const
      {
        return dealii::Utilities::MPI::sum(computed, MPI_COMM_WORLD);
      }
      int total_reused() const
      {
        return dealii::Utilities::MPI::sum(reused, MPI_COMM_WORLD);
      }

      /// Runs (or reloads) the impacts at the given velocities, shared out
      /// over the ranks; every rank returns all results. LABEL names the
      /// purpose in the log.
      std::vector<ImpactResult> run(const std::vector<double> &velocities,
                                    const std::string &label,
                                    const ImpactParameters *override_parameters = nullptr)
      {
        const ImpactParameters &q = override_parameters ? *override_parameters : p;
        const std::string q_key   = fingerprint(q);
        std::vector<std::vector<double>> packed(velocities.size());
        std::string failure;
        for (std::size_t i = 0; i < velocities.size(); ++i)
          if (i % ranks == rank)
            {
              const double v         = velocities[i];
              const std::string name = file_name(v, q_key);
              if (load(restart_dir.empty() ? dir + "/" + name : restart_dir + "/" + name, q_key, packed[i]) ||
                  load(dir + "/" + name, q_key, packed[i]))
                {
                  ++reused;
                  folder.log_file_only(label + ": V = " + format(v) + " m/s reloaded from " + name);
                  if (!restart_dir.empty() && !file_exists(dir + "/" + name))
                    save(dir + "/" + name, q_key, packed[i]);
                  continue;
                }
              try
                {
                  // Testing hook (docs/user_guide.md): a node above this
                  // velocity fails as a diverged impact model would.
                  if (const char *fail = std::getenv("USP_FAIL_IMPACT_ABOVE"))
                    if (v > std::atof(fail))
                      throw SolverError(std::string("fault injected by USP_FAIL_IMPACT_ABOVE=") + fail);
                  const ImpactResult r = impact_fe::simulate_impact(q, v, [this](const std::string &line) {
                    folder.log_file_only("    " + line);
                  });
                  if (!r.converged)
                    throw SolverError("the impact model did not converge");
                  packed[i] = pack(r);
                  save(dir + "/" + name, q_key, packed[i]);
                  ++computed;
                  char line[200];
                  std::snprintf(
                    line,
                    sizeof(line),
                    "%s: V = %.4f m/s: peak sigma_rr %.1f MPa at %.1f um, restitution %.3f, %.1f s",
                    label.c_str(),
                    v,
                    r.peak_residual_stress_Pa / 1e6,
                    r.depth_of_peak_m * 1e6,
                    r.restitution,
                    r.wall_time_s);
                  folder.log(line);
                }
              catch (const std::exception &e)
                {
                  failure =
                    "the impact model failed at V = " + format(v) + " m/s (" + label + "): " + e.what();
                  break;
                }
            }
        // Every rank learns about a failure anywhere, then the results.
        const std::vector<std::string> failures = dealii::Utilities::MPI::all_gather(MPI_COMM_WORLD, failure);
        for (const auto &f : failures)
          if (!f.empty())
            throw SolverError(f + ". The finished nodes are kept in " + dir +
                              "; `usp pipeline FILE --restart " + folder.dir() +
                              "` resumes without recomputing them.");
        std::vector<ImpactResult> results;
        for (std::size_t i = 0; i < velocities.size(); ++i)
          {
            if (ranks > 1)
              packed[i] = dealii::Utilities::MPI::broadcast(MPI_COMM_WORLD, packed[i], i % ranks);
            results.push_back(unpack(packed[i]));
          }
        return results;
      }

      int computed = 0, reused = 0;

    private:
      RunFolder &folder;
      const ImpactParameters &p;
      const std::string dir, restart_dir;
      const unsigned rank, ranks;

      static std::string format(double v)
      {
        char b[32];
        std::snprintf(b, sizeof(b), "%.6g", v);
        return b;
      }

      static std::string file_name(double v, const std::string &key)
      {
        // The velocity in full precision plus a hash of the parameters.
        char b[96];
        std::snprintf(b, sizeof(b), "node_v%.17g_%016zx.h5", v, std::hash<std::string>{}(key));
        return b;
      }

      static bool load(const std::string &path, const std::string &key, std::vector<double> &data)
      {
        if (!load_node_record(path, key, data))
          return false;
        try
          {
            unpack(data); // validates
            return true;
          }
        catch (const std::exception &)
          {
            return false; // truncated or foreign: recompute
          }
      }

      static void save(const std::string &path, const std::string &key, const std::vector<double> &data)
      {
        save_node_record(
          path, key, data, "SI (see coupling/pipeline.cc pack())", "packed impact result of one node");
      }
    };

    // -------------------------------------------------------------------
    // The average and its sampling error.

    // The sample impacts of an impacts.h5 written by `usp chamber`.
    ImpactRecord read_impact_record(const std::string &path)
    {
      H5Reader r(path);
      ImpactRecord rec;
      for (const auto &[name, target] :
           std::vector<std::pair<std::string, std::vector<double> *>>{{"impacts/normal_velocity",
                                                                       &rec.normal_velocity},
                                                                      {"impacts/x", &rec.x},
                                                                      {"impacts/y", &rec.y},
                                                                      {"impacts/angle", &rec.angle_deg}})
        {
          if (!r.has(name))
            throw InputError("'" + path + "' has no dataset '" + name +
                             "': not an impacts.h5 of usp chamber " + "(or of another version)");
          *target = r.read(name);
          if (target->size() != rec.normal_velocity.size())
            throw InputError("'" + path + "': dataset '" + name + "' has " + std::to_string(target->size()) +
                             " entries, impacts/normal_velocity " +
                             std::to_string(rec.normal_velocity.size()) + " (truncated file?)");
        }
      return rec;
    }

    // Keeps the impacts with a positive normal velocity, on every rank.
    ImpactRecord share_record(ImpactRecord rec)
    {
      for (auto *v : {&rec.normal_velocity, &rec.x, &rec.y, &rec.angle_deg})
        *v = dealii::Utilities::MPI::broadcast(MPI_COMM_WORLD, *v, 0);
      ImpactRecord kept;
      for (std::size_t i = 0; i < rec.size(); ++i)
        if (rec.normal_velocity[i] > 0)
          {
            kept.normal_velocity.push_back(rec.normal_velocity[i]);
            kept.x.push_back(rec.x[i]);
            kept.y.push_back(rec.y[i]);
            kept.angle_deg.push_back(rec.angle_deg[i]);
          }
      return kept;
    }
  } // namespace

  // -----------------------------------------------------------------------
  namespace
  {
    // Runs one chamber into FOLDER/SUBDIR with SEED (or, on --restart,
    // reuses a finished one there) on the calling rank alone.
    ImpactRecord run_one_chamber(const dynamics::ChamberParameters &chamber,
                                 RunContext &ctx,
                                 const std::string &subdir,
                                 std::uint64_t seed,
                                 bool quiet)
    {
      ImpactRecord rec;
      const std::string restart = ctx.restart_dir.empty() ? "" : ctx.restart_dir + "/" + subdir;
      if (!restart.empty() && file_exists(restart + "/impacts.h5") && file_exists(restart + "/summary.json"))
        {
          ctx.folder.log("chamber: reusing " + restart + "/impacts.h5 (restart)");
          return read_impact_record(restart + "/impacts.h5");
        }
      RunFolder chamber_folder(ctx.folder.path(subdir), quiet);
      RunContext sub{chamber_folder, ctx.prm};
      sub.seed       = seed;
      sub.provenance = ctx.provenance;
      for (const auto &i : run_chamber_stage(chamber, sub).impacts)
        {
          rec.normal_velocity.push_back(i.normal_velocity);
          rec.x.push_back(i.x);
          rec.y.push_back(i.y);
          rec.angle_deg.push_back(i.angle_deg);
        }
      return rec;
    }

    // The sample impacts (positive normal velocity) of REPLICAS independent
    // chamber runs with the seeds seed, seed+1, ..., pooled in replica
    // order, on every rank. Replica k runs on rank k mod ranks, into
    // FOLDER/SUBDIR (one replica) or FOLDER/SUBDIR/replica_K. The mean
    // normal velocity of each replica goes to REPLICA_MEANS if given.
    ImpactRecord chamber_record(const dynamics::ChamberParameters &chamber,
                                RunContext &ctx,
                                const std::string &subdir,
                                int replicas                       = 1,
                                std::vector<double> *replica_means = nullptr)
    {
      const unsigned rank  = dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD);
      const unsigned ranks = dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD);
      std::vector<ImpactRecord> parts(replicas);
      std::string failure;
      for (int k = 0; k < replicas; ++k)
        if (static_cast<unsigned>(k) % ranks == rank)
          {
            char name[32];
            std::snprintf(name, sizeof(name), "/replica_%03d", k);
            try
              {
                parts[k] = run_one_chamber(chamber,
                                           ctx,
                                           replicas == 1 ? subdir : subdir + name,
                                           ctx.seed + static_cast<std::uint64_t>(k),
                                           ctx.folder.quiet() || rank != 0);
              }
            catch (const std::exception &e)
              {
                failure = "chamber replica " + std::to_string(k) + " (seed " + std::to_string(ctx.seed + k) +
                          "): " + e.what();
                break;
              }
          }
      for (const auto &f : dealii::Utilities::MPI::all_gather(MPI_COMM_WORLD, failure))
        if (!f.empty())
          throw SolverError(f);
      ImpactRecord pooled;
      if (replica_means)
        replica_means->clear();
      for (int k = 0; k < replicas; ++k)
        {
          ImpactRecord &r      = parts[k];
          const unsigned owner = static_cast<unsigned>(k) % ranks;
          for (auto *v : {&r.normal_velocity, &r.x, &r.y, &r.angle_deg})
            if (ranks > 1)
              *v = dealii::Utilities::MPI::broadcast(MPI_COMM_WORLD, *v, owner);
          double sum        = 0;
          std::size_t count = 0;
          for (std::size_t i = 0; i < r.size(); ++i)
            if (r.normal_velocity[i] > 0)
              {
                pooled.normal_velocity.push_back(r.normal_velocity[i]);
                pooled.x.push_back(r.x[i]);
                pooled.y.push_back(r.y[i]);
                pooled.angle_deg.push_back(r.angle_deg[i]);
                sum += r.normal_velocity[i];
                ++count;
              }
          if (replica_means)
            replica_means->push_back(count > 0 ? sum / count : 0.0);
        }
      return pooled;
    }

    int run_pipeline(RunContext &ctx)
    {
      RunFolder &folder            = ctx.folder;
      const unsigned rank          = dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD);
      AllParameters all            = parse(ctx.prm);
      const PipelineParameters &pp = all.pipeline;
      ImpactParameters &ip         = all.impact;
      ip.make_plots                = false; // the node runs draw nothing; the pipeline plots
      ip.write_vtu                 = false;

      // 1. The impact distribution.
      ImpactRecord record;
      std::vector<double> replica_means;
      std::string impacts_source;
      if (!pp.impacts_file.empty())
        {
          if (rank == 0)
            record = read_impact_record(pp.impacts_file);
          record         = share_record(record);
          impacts_source = pp.impacts_file;
        }
      else
        {
          record = chamber_record(all.chamber, ctx, "chamber", pp.chamber_replicas, &replica_means);
          impacts_source =
            folder.path(pp.chamber_replicas == 1 ? "chamber/impacts.h5" : "chamber/replica_*/impacts.h5");
        }
      const std::vector<double> &velocities = record.normal_velocity;
      if (velocities.empty())
        throw InputError("the chamber recorded no impact on the sample: nothing to average (a longer "
                         "'Chamber/.../End time' or more shot?)");
      std::vector<double> sorted = velocities;
      std::sort(sorted.begin(), sorted.end());
      const double n      = velocities.size();
      const double mean_v = std::accumulate(velocities.begin(), velocities.end(), 0.0) / n;
      const double rms_v =
        std::sqrt(std::inner_product(velocities.begin(), velocities.end(), velocities.begin(), 0.0) / n);
      const double v_max = sorted.back();
      char line[300];
      std::snprintf(line,
                    sizeof(line),
                    "pipeline: %zu sample impacts, mean normal velocity %.4f m/s, rms %.4f m/s, max %.4f m/s",
                    velocities.size(),
                    mean_v,
                    rms_v,
                    v_max);
      folder.log(line);
      // Replicas: the spread of their mean velocities is the run-to-run
      // sampling error a single chamber run carries.
      double replica_std = 0;
      if (replica_means.size() > 1)
        {
          const double m =
            std::accumulate(replica_means.begin(), replica_means.end(), 0.0) / replica_means.size();
          for (const double x : replica_means)
            replica_std += (x - m) * (x - m);
          replica_std = std::sqrt(replica_std / (replica_means.size() - 1));
          std::snprintf(line,
                        sizeof(line),
                        "pipeline: %zu chamber replicas, mean normal velocity per replica %.4f +- %.4f m/s "
                        "(standard deviation)",
                        replica_means.size(),
                        m,
                        replica_std);
          folder.log(line);
        }

      // 2. Nodes: Johnson's yield velocity (zero profile), quantiles, then
      // bisection where the interpolation misses the computed profile.
      const double v_yield = impact_fe::johnson_yield_velocity(ip);
      NodeRunner runner(folder, ip, ctx.restart_dir);
      // The profile that is averaged (Pipeline/Stress profile).
      const auto profile_of = [&pp](const ImpactResult &r) -> const std::vector<double> & {
        return pp.print_average_profile ? r.sigma_rr_print_average_Pa : r.sigma_rr_centre_Pa;
      };
      const std::string profile_name = pp.print_average_profile ? "print average" : "centre";
      const std::string profile_set = pp.print_average_profile ? "sigma_rr_print_average" : "sigma_rr_centre";

      // The cheapest impact mesh that meets the tolerance: at the mean
      // velocity, the cells per contact radius climb a ladder until the
      // peak residual stress changes by less than a third of the tolerance
      // (the discretisation's share of the budget); the coarser of the last
      // pair is used and the change is its error estimate.
      double discretisation_error   = std::numeric_limits<double>::quiet_NaN();
      std::string resolution_choice = "fixed by Impact/Mesh";
      int calibration_runs          = 0;
      if (pp.resolution_from_tolerance)
        {
          const std::vector<int> ladder = {3, 4, 6, 8, 12, 16, 24, 32};
          auto peak_at                  = [&](int cells) {
            ImpactParameters q         = ip;
            q.cells_per_contact_radius = cells;
            ++calibration_runs;
            return runner
              .run({mean_v}, "resolution " + std::to_string(cells) + " cells per contact radius", &q)
              .front()
              .peak_residual_stress_Pa;
          };
          std::size_t i = 0;
          double coarse = peak_at(ladder[0]);
          for (; i + 1 < ladder.size(); ++i)
            {
              const double fine    = peak_at(ladder[i + 1]);
              discretisation_error = fine != 0 ? std::abs(coarse - fine) / std::abs(fine) : 0.0;
              if (discretisation_error <= pp.tolerance / 3)
                break;
              coarse = fine;
            }
          if (i + 1 == ladder.size())
            {
              i                 = ladder.size() - 1; // the finest rung, error from the last pair
              resolution_choice = "finest rung of the ladder (tolerance/3 not reached)";
            }
          else
            resolution_choice = "from the tolerance (cells per contact radius " + std::to_string(ladder[i]) +
                                " against " + std::to_string(ladder[i + 1]) + ")";
          ip.cells_per_contact_radius = ladder[i];
          char text[200];
          std::snprintf(
            text,
            sizeof(text),
            "pipeline: impact mesh with %d cells per contact radius, discretisation error %.2f %% "
            "(target %.2f %%)",
            ip.cells_per_contact_radius,
            100 * discretisation_error,
            100 * pp.tolerance / 3);
          folder.log(text);
        }
      std::vector<double> node_v;
      std::vector<ImpactResult> node_r;
      auto insert_nodes = [&](const std::vector<double> &vs, const std::vector<ImpactResult> &rs) {
        for (std::size_t i = 0; i < vs.size(); ++i)
          {
            const auto at = std::lower_bound(node_v.begin(), node_v.end(), vs[i]) - node_v.begin();
            node_v.insert(node_v.begin() + at, vs[i]);
            node_r.insert(node_r.begin() + at, rs[i]);
          }
      };

      std::vector<double> initial;
      const double v_low = std::max(2 * v_yield, quantile(sorted, 0.01));
      if (v_max > v_low)
        {
          for (int k = 0; k < pp.initial_nodes; ++k)
            {
              const double q = static_cast<double>(k) / (pp.initial_nodes - 1);
              const double v = k == 0 ? v_low : quantile(sorted, 0.01 + 0.99 * q);
              if (initial.empty() || v > initial.back() * 1.02)
                initial.push_back(v);
            }
          if (initial.back() < v_max)
            initial.back() = v_max;
        }
      else
        initial.push_back(std::max(v_max, 1.01 * v_yield));
      insert_nodes(initial, runner.run(initial, "initial node"));

      // The elastic node: no plastic strain, no residual stress.
      ImpactResult elastic        = node_r.front();
      elastic.impact_velocity_m_s = v_yield;
      for (auto *p : {&elastic.sigma_rr_centre_Pa,
                      &elastic.sigma_zz_centre_Pa,
                      &elastic.sigma_rr_print_average_Pa,
                      &elastic.peeq_centre})
        std::fill(p->begin(), p->end(), 0.0);
      elastic.peak_residual_stress_Pa = elastic.depth_of_peak_m = elastic.compressive_depth_m = 0;
      elastic.print_diameter_m = elastic.print_depth_m = 0;
      elastic.restitution                              = 1;
      elastic.wall_time_s                              = 0;
      if (v_yield < node_v.front())
        insert_nodes({v_yield}, {elastic});

      auto scale = [&]() {
        double s = 0;
        for (const auto &r : node_r)
          for (const double x : profile_of(r))
            s = std::max(s, std::abs(x));
        return s > 0 ? s : 1.0;
      };
      auto share_in = [&](double a, double b) {
        return (std::upper_bound(sorted.begin(), sorted.end(), b) -
                std::lower_bound(sorted.begin(), sorted.end(), a)) /
               n;
      };

      // Leaves: the intervals between neighbouring nodes. Each carries an
      // error of the linear interpolation over it (relative to the largest
      // |sigma_rr| of all nodes, sup over depth):
      //   unchecked: bounded by 1 (two profiles within the scale cannot be
      //              interpolated worse than the scale itself, in practice);
      //   measured:  e, from the profile computed at its midpoint (criterion
      //              "every profile": the halves keep e);
      //   predicted: e/4 for the halves of a checked interval (criterion
      //              "averaged profile": linear interpolation converges as h^2).
      // An interval's share of the impacts times its error bounds its
      // contribution to the error of the averaged profile.
      struct Interval
      {
        double a, b, error;
        bool checked; // error measured or predicted from a measured parent
        double bound; // the error measured on the interval it came from (1: none)
      };
      const bool averaged_criterion = pp.refinement_criterion == "averaged profile";
      std::vector<Interval> leaves;
      for (std::size_t k = 0; k + 1 < node_v.size(); ++k)
        leaves.push_back({node_v[k], node_v[k + 1], 1.0, false, 1.0});
      auto contribution = [&](const Interval &i) { return share_in(i.a, i.b) * i.error; };
      auto total_error  = [&]() {
        double e = 0;
        for (const auto &i : leaves)
          e += contribution(i);
        return e;
      };
      int runs_at_nodes  = static_cast<int>(initial.size());
      int rounds         = 0;
      bool tolerance_met = true;
      while (true)
        {
          // The intervals to check this round.
          std::vector<std::size_t> marked;
          for (std::size_t k = 0; k < leaves.size(); ++k)
            if (share_in(leaves[k].a, leaves[k].b) > 0 && !leaves[k].checked)
              marked.push_back(k);
          if (averaged_criterion)
            {
              if (total_error() <= pp.tolerance)
                break;
              // Doerfler marking: the largest contributions until the rest
              // sums to at most half the tolerance.
              std::vector<std::size_t> order(leaves.size());
              std::iota(order.begin(), order.end(), 0);
              std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
                return contribution(leaves[x]) > contribution(leaves[y]);
              });
              marked.clear();
              double rest = total_error();
              for (const std::size_t k : order)
                {
                  if (rest <= pp.tolerance / 2 || contribution(leaves[k]) <= 0)
                    break;
                  marked.push_back(k);
                  rest -= contribution(leaves[k]);
                }
            }
          else
            std::sort(marked.begin(), marked.end(), [&](std::size_t x, std::size_t y) {
              return share_in(leaves[x].a, leaves[x].b) > share_in(leaves[y].a, leaves[y].b);
            });
          if (marked.empty())
            break;
          const int budget = pp.maximum_nodes - runs_at_nodes;
          if (budget <= 0)
            {
              tolerance_met = false;
              break;
            }
          if (static_cast<int>(marked.size()) > budget)
            marked.resize(budget);
          std::vector<double> mids;
          for (const std::size_t k : marked)
            mids.push_back(0.5 * (leaves[k].a + leaves[k].b));
          const auto results = runner.run(mids, "refinement " + std::to_string(++rounds));
          runs_at_nodes += mids.size();
          const double s = scale();
          std::vector<Interval> halves;
          for (std::size_t i = 0; i < mids.size(); ++i)
            {
              Interval &leaf       = leaves[marked[i]];
              const std::size_t ka = std::lower_bound(node_v.begin(), node_v.end(), leaf.a) - node_v.begin();
              const auto &ra = profile_of(node_r[ka]), &rb = profile_of(node_r[ka + 1]);
              const auto &rm      = profile_of(results[i]);
              const double lambda = (mids[i] - leaf.a) / (leaf.b - leaf.a);
              double e            = 0;
              for (std::size_t j = 0; j < rm.size(); ++j)
                e = std::max(e, std::abs(rm[j] - ((1 - lambda) * ra[j] + lambda * rb[j])));
              e /= s;
              const double share        = share_in(leaf.a, leaf.b);
              const bool bisect_further = !averaged_criterion && e > pp.tolerance;
              std::snprintf(line,
                            sizeof(line),
                            "  interval [%.4f, %.4f] m/s (%.1f %% of impacts): interpolation error %.2f %% "
                            "(share x error %.3f %%)%s",
                            leaf.a,
                            leaf.b,
                            100 * share,
                            100 * e,
                            100 * share * e,
                            bisect_further ? ", bisected" : "");
              folder.log_file_only(line);
              // The halves: unchecked if the interval failed the pointwise
              // check, else the measured error (every profile) or its h^2
              // prediction (averaged profile).
              const double half_error = bisect_further ? 1.0 : (averaged_criterion ? e / 4 : e);
              const double half_bound = bisect_further ? 1.0 : e;
              halves.push_back({mids[i], leaf.b, half_error, !bisect_further, half_bound});
              leaf.b       = mids[i];
              leaf.error   = half_error;
              leaf.checked = !bisect_further;
              leaf.bound   = half_bound;
            }
          leaves.insert(leaves.end(), halves.begin(), halves.end());
          std::sort(leaves.begin(), leaves.end(), [](const Interval &x, const Interval &y) {
            return x.a < y.a;
          });
          insert_nodes(mids, results);
        }
      if (averaged_criterion && total_error() > pp.tolerance)
        tolerance_met = false;
      if (!averaged_criterion)
        for (const auto &l : leaves)
          if (share_in(l.a, l.b) > 0 && !l.checked)
            tolerance_met = false;
      // The interpolation error of the average: each impact carries the
      // error of its interval (an unchecked interval counts at 1).
      const double interpolation_error = total_error();
      double interpolation_bound       = 0;
      for (const auto &l : leaves)
        interpolation_bound += share_in(l.a, l.b) * l.bound;

      // 2a. The quasi-static target, checked where inertia matters most:
      // the fastest node (shortest contact, largest strain rate).
      double inertia_error = std::numeric_limits<double>::quiet_NaN();
      std::string target_choice =
        ip.dynamic_target ? "dynamic (set in Impact/Time stepping)" : "quasi-static";
      if (pp.inertia_check && !ip.dynamic_target)
        {
          ImpactParameters dynamic  = ip;
          dynamic.dynamic_target    = true;
          const ImpactResult &quasi = node_r.back();
          const ImpactResult check =
            runner.run({node_v.back()}, "inertia check (dynamic target)", &dynamic).front();
          inertia_error                   = check.peak_residual_stress_Pa != 0
                                              ? std::abs(quasi.peak_residual_stress_Pa - check.peak_residual_stress_Pa) /
                                std::abs(check.peak_residual_stress_Pa)
                                              : 0.0;
          const double restitution_change = std::abs(quasi.restitution - check.restitution);
          const bool keep                 = inertia_error <= pp.tolerance / 3;
          std::snprintf(
            line,
            sizeof(line),
            "pipeline: target inertia at V = %.4f m/s changes the peak by %.2f %% and the restitution "
            "by %.4f: %s",
            node_v.back(),
            100 * inertia_error,
            restitution_change,
            keep ? "the quasi-static target is kept (within Tolerance/3)"
                 : "beyond Tolerance/3, every node is recomputed with the dynamic target");
          folder.log(line);
          if (keep)
            target_choice = "quasi-static (dynamic check at the fastest node within Tolerance/3)";
          else
            {
              ip.dynamic_target = true;
              target_choice     = "dynamic (the quasi-static target missed Tolerance/3 at the fastest node)";
              std::vector<double> computed_v;
              for (std::size_t k = 0; k < node_v.size(); ++k)
                if (node_v[k] != v_yield) // the elastic node is not a run
                  computed_v.push_back(node_v[k]);
              const auto redone = runner.run(computed_v, "dynamic target");
              for (std::size_t k = 0, j = 0; k < node_v.size(); ++k)
                if (j < computed_v.size() && node_v[k] == computed_v[j])
                  node_r[k] = redone[j++];
              inertia_error = 0; // the nodes are now dynamic
            }
        }

      // 2b. Two-way coupling: the impact model's restitution at the nodes
      // replaces the chamber's law for the sample, and the chamber runs
      // once more with it. The node profiles are reused; a node is added if
      // the new record reaches beyond the last one.
      std::vector<double> coupled_velocities, table_v, table_c;
      if (pp.two_way)
        {
          for (std::size_t k = 0; k < node_v.size(); ++k)
            {
              table_v.push_back(node_v[k]);
              table_c.push_back(std::min(1.0, node_r[k].restitution));
            }
          dynamics::ChamberParameters coupled        = all.chamber;
          coupled.restitution[dynamics::top_surface] = dynamics::RestitutionLaw::table(table_v, table_c);
          folder.log("pipeline: two-way coupling, the chamber again with the sample's restitution from the "
                     "impact model");
          coupled_velocities =
            chamber_record(coupled, ctx, "chamber_coupled", pp.chamber_replicas).normal_velocity;
          if (coupled_velocities.empty())
            throw SolverError("the chamber with the impact model's restitution recorded no sample impact");
          const double v_max_coupled =
            *std::max_element(coupled_velocities.begin(), coupled_velocities.end());
          if (v_max_coupled > node_v.back() * 1.02)
            insert_nodes({v_max_coupled}, runner.run({v_max_coupled}, "two-way coupling node"));
        }

      // 3. The average over the impacts and its bootstrap band.
      const std::vector<double> depth = node_r.front().depth_m;
      std::vector<std::vector<double>> prr, pzz, pavg, ppeeq, psel;
      for (const auto &r : node_r)
        {
          psel.push_back(profile_of(r));
          prr.push_back(r.sigma_rr_centre_Pa);
          pzz.push_back(r.sigma_zz_centre_Pa);
          pavg.push_back(r.sigma_rr_print_average_Pa);
          ppeeq.push_back(r.peeq_centre);
        }
      const std::vector<double> weights   = node_weights(node_v, velocities);
      std::vector<double> avg_rr          = combine_profiles(weights, prr),
                          avg_print       = combine_profiles(weights, pavg);
      const std::vector<double> avg_zz    = combine_profiles(weights, pzz),
                                avg_peeq  = combine_profiles(weights, ppeeq);
      std::vector<double> &avg_sel        = pp.print_average_profile ? avg_print : avg_rr;
      const ProfileMetrics m_axisymmetric = profile_metrics(depth, avg_sel);

      // 3a. Oblique impacts: beyond the threshold angle, the 3D model's
      // change against its normal impact is added (oblique_impacts.h).
      const ObliqueCorrection oblique =
        compute_oblique_correction(pp.oblique,
                                   ip,
                                   record,
                                   pp.print_average_profile,
                                   scale(),
                                   fingerprint(ip) + " oblique " +
                                     std::to_string(pp.oblique.friction_coefficient) + ' ' +
                                     std::to_string(pp.oblique.cells_per_contact_radius) + ' ' +
                                     std::to_string(pp.oblique.finite_element_degree) + ' ' +
                                     std::to_string(pp.oblique.transition_layers),
                                   folder.path("nodes_3d"),
                                   ctx.restart_dir.empty() ? "" : ctx.restart_dir + "/nodes_3d",
                                   [&folder](const std::string &l) { folder.log(l); });
      for (std::size_t j = 0; j < avg_sel.size(); ++j)
        avg_sel[j] += oblique.averaged_change[j];
      const double oblique_error = oblique.below_threshold_error;
      {
        std::snprintf(
          line,
          sizeof(line),
          "pipeline: %zu impacts axisymmetric, %zu in 3D (incidence above %.1f deg, %s): %d 3D runs "
          "(%d reused), change of the averaged profile %.2f %%, estimated error of the impacts "
          "left axisymmetric %.2f %%",
          oblique.impacts_axisymmetric,
          oblique.impacts_three_d,
          pp.oblique.threshold_angle_deg,
          pp.oblique.three_d ? "Oblique impacts/Model = criterion" : "3D off",
          oblique.runs_computed,
          oblique.runs_reused,
          100 * oblique.change_relative,
          100 * oblique_error);
        folder.log(line);
      }
      const ProfileMetrics m_avg = profile_metrics(depth, avg_sel);
      std::vector<double> coupled_rr;
      ProfileMetrics m_coupled;
      double coupled_mean_v = 0;
      if (pp.two_way)
        {
          coupled_rr     = combine_profiles(node_weights(node_v, coupled_velocities), psel);
          m_coupled      = profile_metrics(depth, coupled_rr);
          coupled_mean_v = std::accumulate(coupled_velocities.begin(), coupled_velocities.end(), 0.0) /
                           coupled_velocities.size();
        }

      std::vector<double> band_low(depth.size(), 0.0), band_high(depth.size(), 0.0);
      double bootstrap_peak_std = 0;
      if (pp.bootstrap_samples > 0)
        {
          std::mt19937_64 rng(ctx.seed ^ 0x9e3779b97f4a7c15ULL);
          std::uniform_int_distribution<std::size_t> pick(0, velocities.size() - 1);
          std::vector<std::vector<double>> samples(depth.size());
          std::vector<double> peaks;
          std::vector<double> resampled(velocities.size());
          for (int b = 0; b < pp.bootstrap_samples; ++b)
            {
              for (auto &v : resampled)
                v = velocities[pick(rng)];
              auto profile = combine_profiles(node_weights(node_v, resampled), psel);
              for (std::size_t j = 0; j < profile.size(); ++j)
                profile[j] += oblique.averaged_change[j]; // the 3D part is not resampled
              for (std::size_t j = 0; j < depth.size(); ++j)
                samples[j].push_back(profile[j]);
              peaks.push_back(profile_metrics(depth, profile).peak_stress_Pa);
            }
          for (std::size_t j = 0; j < depth.size(); ++j)
            {
              band_low[j]  = quantile(samples[j], 0.025);
              band_high[j] = quantile(samples[j], 0.975);
            }
          const double mp = std::accumulate(peaks.begin(), peaks.end(), 0.0) / peaks.size();
          for (const double p : peaks)
            bootstrap_peak_std += (p - mp) * (p - mp);
          bootstrap_peak_std = std::sqrt(bootstrap_peak_std / std::max<std::size_t>(1, peaks.size() - 1));
        }
      const double sampling_error =
        m_avg.peak_stress_Pa != 0 ? 2 * bootstrap_peak_std / std::abs(m_avg.peak_stress_Pa) : 0;

      // 3b. Where on the sample.
      SampleMaps maps;
      const bool with_maps = pp.map_cell_size > 0;
      if (with_maps)
        {
          NodeTable table{node_v, psel, {}, depth, {}};
          for (const auto &r : node_r)
            table.print_diameter.push_back(r.print_diameter_m);
          if (oblique.impacts_three_d > 0)
            table.add_change = [&](std::size_t i, double w, std::vector<double> &profile) {
              oblique.add_change(record.normal_velocity[i], record.angle_deg[i], w, profile);
            };
          const double duration = all.chamber.end_time - all.chamber.warm_up_time;
          maps                  = compute_sample_maps(record,
                                     all.chamber.length,
                                     all.chamber.width,
                                     duration,
                                     pp.map_cell_size,
                                     table,
                                     pp.minimum_impacts_per_cell,
                                     pp.target_coverage,
                                     std::min(pp.bootstrap_samples, 50),
                                     ctx.seed);
          const int flagged     = std::accumulate(maps.too_few.begin(), maps.too_few.end(), 0);
          std::snprintf(
            line,
            sizeof(line),
            "maps: coverage of the sample %.4f painted from the impact points (pixels of %.1f um); "
            "Avrami's law %.4f over the whole sample, %.4f cell by cell",
            maps.painted_coverage_total,
            maps.pixel_size * 1e6,
            maps.avrami_coverage_total,
            std::accumulate(maps.coverage.begin(), maps.coverage.end(), 0.0) / maps.coverage.size());
          folder.log(line);
          if (flagged > 0)
            folder.log(
              "warning: " + std::to_string(flagged) + " of " + std::to_string(maps.too_few.size()) +
              " map cells hold fewer than " + std::to_string(pp.minimum_impacts_per_cell) +
              " impacts: their statistics are noise-dominated (a larger Pipeline/Maps/Cell size or a "
              "longer run)");
        }

      // 4. The nominal single-velocity models (computed, not interpolated).
      const auto nominal          = runner.run({mean_v, rms_v}, "nominal");
      const ProfileMetrics m_mean = profile_metrics(depth, profile_of(nominal[0]));
      const ProfileMetrics m_rms  = profile_metrics(depth, profile_of(nominal[1]));

      if (pp.discretisation_check && !pp.resolution_from_tolerance)
        {
          // 1.5 times the cells per contact radius (a full refinement would
          // quadruple the unknowns); Richardson with the assumed order 2 turns
          // the change into the coarse mesh's error: e = d / (1 - (c/f)^2).
          ImpactParameters finer         = ip;
          finer.cells_per_contact_radius = static_cast<int>(std::lround(1.5 * ip.cells_per_contact_radius));
          const auto fine =
            runner.run({mean_v},
                       "discretisation check (" + std::to_string(finer.cells_per_contact_radius) +
                         " cells per contact radius)",
                       &finer);
          const ProfileMetrics m_fine = profile_metrics(depth, profile_of(fine[0]));
          const double ratio =
            static_cast<double>(ip.cells_per_contact_radius) / finer.cells_per_contact_radius;
          if (m_fine.peak_stress_Pa != 0)
            discretisation_error = std::abs(m_mean.peak_stress_Pa - m_fine.peak_stress_Pa) /
                                   std::abs(m_fine.peak_stress_Pa) / (1 - ratio * ratio);
        }
      const double estimated_error = interpolation_error + sampling_error +
                                     (std::isnan(discretisation_error) ? 0.0 : discretisation_error) +
                                     (std::isnan(inertia_error) ? 0.0 : inertia_error) + oblique_error;
      auto relative_difference = [](double a, double b) { return b != 0 ? (a - b) / std::abs(b) : 0.0; };

      // 5. Records.
      const double wall       = folder.elapsed_seconds();
      const int runs_computed = runner.total_computed();
      const int runs_reused   = runner.total_reused();
      if (rank == 0)
        {
          H5Writer h5(folder.path("pipeline.h5"));
          write_provenance(h5, ctx.provenance);
          h5.set_attribute("impacts_source", impacts_source);
          h5.write("depth", depth, "m", "depth below the sample surface of the profiles");
          h5.write("impacts/normal_velocity",
                   velocities,
                   "m/s",
                   "normal impact velocity of every sample impact");
          h5.write("impacts/angle",
                   record.angle_deg,
                   "deg",
                   "incidence angle of every sample impact (0 = normal)");
          h5.write("nodes/velocity", node_v, "m/s", "velocity nodes of the impact model, increasing");
          h5.write("nodes/weight",
                   weights,
                   "1",
                   "W_k: averaged profile = sum_k W_k * nodes/<profile>[k], for every node profile (hat "
                   "functions in velocity)");
          h5.set_attribute("stress_profile", profile_name);
          h5.set_attribute("averaged_profile_dataset", "averaged/" + profile_set);
          std::vector<double> flat_rr, flat_zz, flat_avg, flat_peeq, restitution, print_d, node_time;
          for (std::size_t k = 0; k < node_r.size(); ++k)
            {
              flat_rr.insert(flat_rr.end(), prr[k].begin(), prr[k].end());
              flat_zz.insert(flat_zz.end(), pzz[k].begin(), pzz[k].end());
              flat_avg.insert(flat_avg.end(), pavg[k].begin(), pavg[k].end());
              flat_peeq.insert(flat_peeq.end(), ppeeq[k].begin(), ppeeq[k].end());
              restitution.push_back(node_r[k].restitution);
              print_d.push_back(node_r[k].print_diameter_m);
              node_time.push_back(node_r[k].wall_time_s);
            }
          const std::size_t K = node_r.size(), J = depth.size();
          h5.write_matrix(
            "nodes/sigma_rr_centre",
            flat_rr,
            K,
            J,
            "Pa",
            "residual sigma_rr (= sigma_tt) on the axis under the print, per node (rows) and depth");
          h5.write_matrix(
            "nodes/sigma_zz_centre", flat_zz, K, J, "Pa", "residual sigma_zz on the axis, per node");
          h5.write_matrix("nodes/sigma_rr_print_average",
                          flat_avg,
                          K,
                          J,
                          "Pa",
                          "residual sigma_rr averaged over the print radius, per node");
          h5.write_matrix("nodes/peeq_centre", flat_peeq, K, J, "1", "equivalent plastic strain on the axis");
          h5.write("nodes/restitution", restitution, "1", "rebound / impact velocity at each node");
          h5.write("nodes/print_diameter", print_d, "m", "print diameter at each node");
          h5.write("nodes/wall_time",
                   node_time,
                   "s",
                   "wall time of the impact model at each node (0: analytic)");
          h5.write("averaged/sigma_rr_centre", avg_rr, "Pa", "impact-averaged residual sigma_rr on the axis");
          h5.write("averaged/sigma_zz_centre", avg_zz, "Pa", "impact-averaged residual sigma_zz on the axis");
          h5.write("averaged/sigma_rr_print_average",
                   avg_print,
                   "Pa",
                   "impact-averaged residual sigma_rr averaged over the print radius");
          h5.write("averaged/peeq_centre",
                   avg_peeq,
                   "1",
                   "impact-averaged equivalent plastic strain on the axis");
          h5.write("averaged/band_low",
                   band_low,
                   "Pa",
                   "bootstrap 2.5 % quantile of averaged/" + profile_set);
          h5.write("averaged/band_high",
                   band_high,
                   "Pa",
                   "bootstrap 97.5 % quantile of averaged/" + profile_set);
          h5.write("mean_velocity/sigma_rr_print_average",
                   nominal[0].sigma_rr_print_average_Pa,
                   "Pa",
                   "residual sigma_rr averaged over the print, one impact at the mean normal velocity");
          h5.write("rms_velocity/sigma_rr_print_average",
                   nominal[1].sigma_rr_print_average_Pa,
                   "Pa",
                   "residual sigma_rr averaged over the print, one impact at the rms normal velocity");
          h5.write("mean_velocity/sigma_rr_centre",
                   nominal[0].sigma_rr_centre_Pa,
                   "Pa",
                   "residual sigma_rr of one impact at the mean normal velocity");
          h5.write("rms_velocity/sigma_rr_centre",
                   nominal[1].sigma_rr_centre_Pa,
                   "Pa",
                   "residual sigma_rr of one impact at the rms normal velocity");
          if (pp.two_way)
            {
              h5.write("two_way/restitution_table_velocity",
                       table_v,
                       "m/s",
                       "velocities of the sample's restitution table given to the chamber");
              h5.write("two_way/restitution_table_value", table_c, "1", "restitution at those velocities");
              h5.write("two_way/normal_velocity",
                       coupled_velocities,
                       "m/s",
                       "sample impacts of the chamber run with the impact model's restitution");
              h5.write("two_way/" + profile_set,
                       coupled_rr,
                       "Pa",
                       "averaged residual sigma_rr (" + profile_name + ") over the two-way coupled impacts");
            }
          if (with_maps)
            {
              const std::size_t ny = maps.ny, nx = maps.nx;
              h5.write(
                "maps/cell_size",
                std::vector<double>{maps.dx, maps.dy},
                "m",
                "cell edges along x and y; maps are ny rows (y) of nx cells (x), cell (0,0) at x = y = 0");
              h5.write_matrix("maps/impacts", maps.impacts, ny, nx, "1", "impacts per cell");
              h5.write_matrix(
                "maps/impact_density", maps.density, ny, nx, "1/(m^2 s)", "impacts per unit area and time");
              h5.write_matrix("maps/mean_normal_velocity",
                              maps.mean_velocity,
                              ny,
                              nx,
                              "m/s",
                              "mean normal impact velocity (NaN: no impact)");
              h5.write_matrix("maps/mean_normal_velocity_error",
                              maps.mean_velocity_error,
                              ny,
                              nx,
                              "m/s",
                              "standard error of the mean normal velocity");
              h5.write_matrix("maps/mean_angle", maps.mean_angle, ny, nx, "deg", "mean incidence angle");
              h5.write_matrix("maps/coverage",
                              maps.coverage,
                              ny,
                              nx,
                              "1",
                              "coverage after the record's duration (Avrami, impact-model print diameters)");
              h5.write_matrix("maps/painted_coverage",
                              maps.painted_coverage,
                              ny,
                              nx,
                              "1",
                              "coverage painted from the recorded impact points and the impact model's print "
                              "diameters (share of covered pixels)");
              h5.set_attribute("painted_coverage_total", maps.painted_coverage_total);
              h5.set_attribute("avrami_coverage_total", maps.avrami_coverage_total);
              h5.set_attribute("painting_pixel_size_m", maps.pixel_size);
              h5.write_matrix("maps/time_to_target_coverage",
                              maps.time_to_coverage,
                              ny,
                              nx,
                              "s",
                              "peening time to the target coverage");
              h5.write_matrix("maps/peak_residual_stress",
                              maps.peak_stress,
                              ny,
                              nx,
                              "Pa",
                              "peak of the cell's impact-averaged residual sigma_rr (compressive negative)");
              h5.write_matrix("maps/peak_residual_stress_error",
                              maps.peak_stress_error,
                              ny,
                              nx,
                              "Pa",
                              "bootstrap standard deviation of the cell's peak");
              h5.write_matrix("maps/compressive_depth",
                              maps.compressive_depth,
                              ny,
                              nx,
                              "m",
                              "depth of the compressive layer of the cell's averaged profile");
              std::vector<double> flat, too_few;
              for (std::size_t c = 0; c < maps.profiles.size(); ++c)
                {
                  flat.insert(flat.end(), maps.profiles[c].begin(), maps.profiles[c].end());
                  too_few.push_back(maps.too_few[c]);
                }
              h5.write_matrix("maps/sigma_rr",
                              flat,
                              maps.profiles.size(),
                              depth.size(),
                              "Pa",
                              "impact-averaged residual sigma_rr (" + profile_name +
                                ") per cell (rows: cell iy * nx + ix)");
              h5.write("maps/too_few_impacts", too_few, "1", "1 where the cell holds fewer than the minimum");
              h5.set_attribute("target_coverage", maps.target_coverage);
            }
          h5.set_attribute("oblique_model", pp.oblique.three_d ? "criterion" : "axisymmetric");
          h5.set_attribute("oblique_threshold_angle_deg", pp.oblique.threshold_angle_deg);
          h5.set_attribute("impacts_axisymmetric", static_cast<double>(oblique.impacts_axisymmetric));
          h5.set_attribute("impacts_three_d", static_cast<double>(oblique.impacts_three_d));
          h5.write("axisymmetric_average/" + profile_set,
                   combine_profiles(weights, psel),
                   "Pa",
                   "averaged/" + profile_set + " before the 3D change of the oblique impacts");
          if (!oblique.velocity_nodes_m_s.empty())
            {
              std::vector<double> flat_d, flat_n;
              for (const auto &d : oblique.node_change)
                flat_d.insert(flat_d.end(), d.begin(), d.end());
              for (const auto &d : oblique.node_normal)
                flat_n.insert(flat_n.end(), d.begin(), d.end());
              h5.write("oblique/velocity_nodes",
                       oblique.velocity_nodes_m_s,
                       "m/s",
                       "normal-velocity nodes of the 3D grid");
              h5.write("oblique/angle_nodes",
                       oblique.angle_nodes_deg,
                       "deg",
                       "incidence-angle nodes of the 3D grid");
              h5.write_matrix("oblique/change",
                              flat_d,
                              oblique.node_change.size(),
                              depth.size(),
                              "Pa",
                              "D = sigma_3(V_n/cos theta, theta) - sigma_3(V_n, 0) per node (row iv * "
                              "n_angles + it) and depth");
              h5.write_matrix("oblique/normal_3d",
                              flat_n,
                              oblique.node_normal.size(),
                              depth.size(),
                              "Pa",
                              "sigma_3(V_n, 0), the 3D normal impact per velocity node");
              h5.write("oblique/averaged_change",
                       oblique.averaged_change,
                       "Pa",
                       "(1/N) sum over the impacts beyond the threshold of D, added to averaged/" +
                         profile_set);
            }
          h5.set_attribute("mean_normal_velocity_m_s", mean_v);
          h5.set_attribute("rms_normal_velocity_m_s", rms_v);
          h5.close();

          JsonObject s;
          s.add("sample_impacts", static_cast<long long>(velocities.size()))
            .add("mean_normal_velocity_m_s", mean_v)
            .add("rms_normal_velocity_m_s", rms_v)
            .add("max_normal_velocity_m_s", v_max)
            .add("yield_onset_velocity_m_s", v_yield)
            .add("mean_vs_averaged_peak_relative_difference",
                 relative_difference(m_mean.peak_stress_Pa, m_avg.peak_stress_Pa))
            .add("mean_vs_averaged_compressive_depth_relative_difference",
                 relative_difference(m_mean.compressive_depth_m, m_avg.compressive_depth_m))
            .add("mean_vs_averaged_compressive_integral_relative_difference",
                 relative_difference(m_mean.compressive_integral_N_m, m_avg.compressive_integral_N_m))
            .add("rms_vs_averaged_peak_relative_difference",
                 relative_difference(m_rms.peak_stress_Pa, m_avg.peak_stress_Pa))
            .add("velocity_nodes", static_cast<long long>(node_v.size()))
            .add("impact_resolution", resolution_choice)
            .add("impact_cells_per_contact_radius", ip.cells_per_contact_radius)
            .add("resolution_calibration_runs", calibration_runs)
            .add("impact_model_runs", runs_computed)
            .add("impact_model_runs_reused", runs_reused)
            .add("tolerance", pp.tolerance)
            .add("tolerance_met", tolerance_met)
            .add("chamber_replicas", pp.chamber_replicas)
            .add("replica_mean_normal_velocity_std_m_s", replica_std)
            .add("stress_profile", profile_name)
            .add("refinement_criterion", pp.refinement_criterion)
            .add("interpolation_relative_error", interpolation_error)
            .add("interpolation_relative_error_bound", interpolation_bound)
            .add("sampling_relative_error", sampling_error)
            .add("discretisation_relative_error", discretisation_error)
            .add("target_model", target_choice)
            .add("target_inertia_relative_error", inertia_error)
            .add("oblique_model", pp.oblique.three_d ? "criterion" : "axisymmetric")
            .add("oblique_threshold_angle_deg", pp.oblique.threshold_angle_deg)
            .add("impacts_axisymmetric", static_cast<long long>(oblique.impacts_axisymmetric))
            .add("impacts_three_d", static_cast<long long>(oblique.impacts_three_d))
            .add("three_d_runs", oblique.runs_computed)
            .add("three_d_runs_reused", oblique.runs_reused)
            .add("three_d_wall_time_s", oblique.three_d_wall_s)
            .add("oblique_change_relative", oblique.change_relative)
            .add("oblique_relative_error", oblique_error)
            .add("axisymmetric_peak_residual_stress_Pa", m_axisymmetric.peak_stress_Pa)
            .add("estimated_relative_error", estimated_error)
            .add("wall_time_s", wall)
            .add("mpi_ranks", static_cast<long long>(dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD)))
            .add_raw("units",
                     "{\"_Pa\": \"pascal, compressive negative\", \"_m\": \"metre\", \"_m_s\": "
                     "\"metre per second\", \"relative\": \"fraction\"}");
          for (const auto &[prefix, m] : {std::make_pair("averaged", m_avg),
                                          std::make_pair("mean_velocity", m_mean),
                                          std::make_pair("rms_velocity", m_rms)})
            s.add(std::string(prefix) + "_peak_residual_stress_Pa", m.peak_stress_Pa)
              .add(std::string(prefix) + "_depth_of_peak_m", m.depth_of_peak_m)
              .add(std::string(prefix) + "_compressive_depth_m", m.compressive_depth_m)
              .add(std::string(prefix) + "_compressive_integral_Pa_m", m.compressive_integral_N_m);
          if (pp.two_way)
            s.add("two_way_sample_impacts", static_cast<long long>(coupled_velocities.size()))
              .add("two_way_mean_normal_velocity_m_s", coupled_mean_v)
              .add("two_way_averaged_peak_residual_stress_Pa", m_coupled.peak_stress_Pa)
              .add("two_way_averaged_compressive_depth_m", m_coupled.compressive_depth_m)
              .add("two_way_vs_one_way_peak_relative_difference",
                   relative_difference(m_coupled.peak_stress_Pa, m_avg.peak_stress_Pa));
          if (with_maps)
            {
              const std::vector<double> all_cells(maps.impacts.size(), 1.0);
              const auto add_h = [&](const std::string &name,
                                     const std::vector<double> &map,
                                     const std::vector<double> &mask) {
                const Heterogeneity h = heterogeneity(map, mask);
                s.add("map_" + name + "_max", h.max)
                  .add("map_" + name + "_min", h.min)
                  .add("map_" + name + "_max_over_min", h.max_over_min)
                  .add("map_" + name + "_coefficient_of_variation", h.coefficient_of_variation);
              };
              s.add("map_cells_x", static_cast<long long>(maps.nx))
                .add("map_cells_y", static_cast<long long>(maps.ny))
                .add("map_cells_with_too_few_impacts",
                     static_cast<long long>(std::accumulate(maps.too_few.begin(), maps.too_few.end(), 0)));
              add_h("impact_density_per_m2_s", maps.density, all_cells);
              add_h("coverage", maps.coverage, all_cells);
              add_h("time_to_target_coverage_s", maps.time_to_coverage, all_cells);
              add_h("painted_coverage", maps.painted_coverage, all_cells);
              s.add("painted_coverage_rate", maps.painted_coverage_total)
                .add("avrami_coverage_rate", maps.avrami_coverage_total)
                .add("avrami_cell_coverage_rate",
                     std::accumulate(maps.coverage.begin(), maps.coverage.end(), 0.0) / maps.coverage.size())
                .add("painted_vs_avrami_coverage_difference",
                     maps.painted_coverage_total - maps.avrami_coverage_total);
              add_h("mean_normal_velocity_m_s", maps.mean_velocity, maps.impacts);
              add_h("peak_residual_stress_Pa", maps.peak_stress, maps.impacts);
              add_h("compressive_depth_m", maps.compressive_depth, maps.impacts);
            }
          folder.write_text("summary.json", s.str() + "\n");

          std::ostringstream md;
          md.precision(4);
          md << "# Residual stress: impact-averaged against nominal\n\n"
             << "Impacts: " << velocities.size() << " from `" << impacts_source << "`; mean normal velocity "
             << mean_v << " m/s, rms " << rms_v << " m/s, max " << v_max << " m/s.\n\n"
             << "| profile | peak sigma_rr (MPa) | depth of peak (um) | compressive depth (um) | "
                "compressive integral (kPa m) |\n|---|---|---|---|---|\n";
          auto row = [&](const std::string &name, const ProfileMetrics &m) {
            md << "| " << name << " | " << m.peak_stress_Pa / 1e6 << " | " << m.depth_of_peak_m * 1e6 << " | "
               << m.compressive_depth_m * 1e6 << " | " << m.compressive_integral_N_m / 1e3 << " |\n";
          };
          row("averaged over the impacts", m_avg);
          row("one impact at the mean velocity", m_mean);
          row("one impact at the rms velocity", m_rms);
          md << "\nThe mean-velocity model is off by "
             << 100 * relative_difference(m_mean.peak_stress_Pa, m_avg.peak_stress_Pa) << " % on the peak, "
             << 100 * relative_difference(m_mean.compressive_depth_m, m_avg.compressive_depth_m)
             << " % on the compressive depth and "
             << 100 * relative_difference(m_mean.compressive_integral_N_m, m_avg.compressive_integral_N_m)
             << " % on the compressive integral.\n\n"
             << "Error budget of the averaged peak (relative): interpolation " << interpolation_error
             << " (criterion: " << pp.refinement_criterion << "; bound without the h^2 prediction "
             << interpolation_bound << ")"
             << ", sampling (2 sigma bootstrap) " << sampling_error << ", discretisation "
             << discretisation_error << ", quasi-static target " << inertia_error
             << ", oblique impacts left axisymmetric " << oblique_error << "; total " << estimated_error
             << " against a tolerance of " << pp.tolerance
             << (tolerance_met ? "" : " (node budget exhausted: tolerance not met)") << ".\n\n"
             << "Target: " << target_choice << "; impact mesh: " << resolution_choice << ".\n\n"
             << "Models: " << oblique.impacts_axisymmetric << " impacts axisymmetric (normal velocity), "
             << oblique.impacts_three_d << " with the 3D change (incidence above "
             << pp.oblique.threshold_angle_deg << " deg"
             << (pp.oblique.three_d ? "" : "; Pipeline/Oblique impacts/Model = axisymmetric: 3D off") << "), "
             << oblique.runs_computed << " 3D runs (" << oblique.three_d_wall_s << " s); averaged peak "
             << m_axisymmetric.peak_stress_Pa / 1e6 << " MPa before the 3D change.\n\n"
             << "Cost: " << runs_computed << " impact model runs (" << runs_reused << " reused), "
             << node_v.size() << " velocity nodes, " << wall << " s wall time.\n";
          if (pp.two_way)
            md << "\nTwo-way coupling (the chamber with the impact model's restitution for the sample): "
               << coupled_velocities.size() << " impacts (" << velocities.size()
               << " with the study's law), mean normal velocity " << coupled_mean_v << " m/s (" << mean_v
               << "); averaged peak " << m_coupled.peak_stress_Pa / 1e6 << " MPa ("
               << 100 * relative_difference(m_coupled.peak_stress_Pa, m_avg.peak_stress_Pa)
               << " % against the one-way average).\n";
          folder.write_text("report.md", md.str());

          if (pp.make_plots)
            {
              run_plot_script(folder, USP_SOURCE_DIR "/scripts/plot_pipeline.py", "plot.log");
            }
        }

      std::snprintf(
        line,
        sizeof(line),
        "pipeline: averaged peak sigma_rr %.1f MPa at %.1f um, compressive to %.1f um; mean-velocity "
        "model %.1f MPa (%+.1f %%); %d impact runs, estimated error %.2f %%",
        m_avg.peak_stress_Pa / 1e6,
        m_avg.depth_of_peak_m * 1e6,
        m_avg.compressive_depth_m * 1e6,
        m_mean.peak_stress_Pa / 1e6,
        100 * relative_difference(m_mean.peak_stress_Pa, m_avg.peak_stress_Pa),
        runs_computed,
        100 * estimated_error);
      folder.log(line);

      if (ctx.test_output && rank == 0)
        {
          std::printf("averaged_compressive_depth_m %.5e\n", m_avg.compressive_depth_m);
          std::printf("averaged_peak_residual_stress_Pa %.5e\n", m_avg.peak_stress_Pa);
          std::printf("mean_normal_velocity_m_s %.6f\n", mean_v);
          std::printf("mean_velocity_peak_residual_stress_Pa %.5e\n", m_mean.peak_stress_Pa);
          std::printf("rms_velocity_peak_residual_stress_Pa %.5e\n", m_rms.peak_stress_Pa);
          std::printf("sample_impacts %zu\n", velocities.size());
          std::printf("velocity_nodes %zu\n", node_v.size());
        }
      return 0;
    }
  } // namespace

  Subcommand pipeline_subcommand()
  {
    Subcommand s;
    s.name    = "pipeline";
    s.summary = "chamber to residual stress: the stress averaged over the simulated impacts against the "
                "mean-velocity model";
    s.description =
      "Runs the chamber (or reads an impacts.h5), runs the impact model at velocity nodes chosen for the "
      "impact distribution (adaptive, to the Tolerance), averages the residual stress profile over all "
      "impacts and sets it beside one impact at the mean and at the rms normal velocity. Writes pipeline.h5, "
      "summary.json, report.md and plots. Without FILE: the study's 5 g scene (45 shot of 3 mm 100Cr6, 30 s) "
      "over an Al 2024-T351 sample.";
    s.default_output = "pipeline-output";
    s.default_scene  = R"(# The default pipeline: the study's 5 g chamber (45 shot of 3 mm 100Cr6,
# 85 x 36 x 45 mm, 50 um at 20 kHz, 30 s) over an Al 2024-T351 sample
# (Johnson-Cook). Chosen to finish in a few minutes on 2 cores: 8 cells per
# contact radius (4.4 % low on the peak stress against 16, see
# docs/performance.md; the discretisation check reports it), a 5 %
# interpolation tolerance, at most 16 impact runs at velocity nodes.
set Random seed = 1
subsection Pipeline
  set Tolerance     = 0.05
  set Maximum nodes = 16
end
subsection Impact
  subsection Mesh
    set Cells per contact radius = 8
  end
end
)";
    s.declare        = declare;
    s.check          = [](dealii::ParameterHandler &prm) { parse(prm); };
    s.run            = run_pipeline;
    s.restartable    = true;
    return s;
  }
} // namespace usp::coupling
