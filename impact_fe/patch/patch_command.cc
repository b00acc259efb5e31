// `usp patch` (docs/theory_patch.md): the sequence of recorded impacts on a
// square patch, the 3D multi-impact model (patch_model.h) against the
// pipeline's average of single-impact profiles (impact_model.h).
//
// With L the side of the averaging square P and S = L + 2 w the side of
// the impact square (impacts land up to w beyond P, so that P sees the
// prints of its neighbours as the interior of a peened surface does):
//   patch profile after k impacts   <sigma>_P,k(z) = (1/L^2) int_P sigma(x, y, z) dA   (3D model),
//   pipeline's average              <sigma>_k(z)   = (1/k) sum_{i<=k} s_i(z),
//     s_i the axisymmetric model's residual sigma_rr averaged over the print
//     disc at V_i (docs/theory_pipeline.md: the part is assumed to see the
//     impact average everywhere, whatever the coverage),
//   print-disc superposition       <sigma>^sup_k(z) = (1/L^2) sum_{i<=k} |D_i cap P| s_i(z),
//     D_i print i's disc: the single-impact fields superposed, counting only
//     their part inside the print (the stress outside a print is left out),
//   painted coverage C_k: the share of P inside at least one print disc.
#include "impact_fe/patch/patch_command.h"

#include <deal.II/base/mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <random>

#include "common/errors.h"
#include "common/hdf5_file.h"
#include "common/json.h"
#include "common/launch.h"
#include "common/run_folder.h"
#include "coupling/chamber_stage.h"
#include "coupling/pipeline.h"
#include "coupling/sample_maps.h"
#include "impact_fe/impact_model.h"
#include "impact_fe/patch/patch_model.h"

namespace usp::impact_fe::patch
{
  namespace
  {
    const char *default_scene = R"(# The default patch (inputs/patch/default.prm): 3 mm 100Cr6 shot on
# Al 2024-T351 with combined isotropic (Voce) + Armstrong-Frederick kinematic
# hardening fitted to the Johnson-Cook curve at 1e4 /s (docs/theory_patch.md),
# the impacts of the small chamber scene (inputs/chamber/test_small.prm, run
# in-process) in time order on a patch of 1.5 print diameters, until 90 %
# painted coverage or 5 impacts; Q1, 3 cells per contact radius.
set Random seed = 1
subsection Impact
  subsection Shot
    set Diameter = 3e-3
    set Density  = 7800
  end
  subsection Target material
    set Material               = custom
    set Young's modulus        = 73.1e9
    set Poisson ratio          = 0.33
    set Density                = 2780
    set Hardening law          = armstrong-frederick
    set Yield stress           = 345e6
    set Voce saturation stress = 122.5e6
    set Voce rate              = 15
    set Kinematic modulus      = 1.8375e9
    set Dynamic recovery       = 15
  end
  subsection Output
    set Profile depth  = 8e-4
    set Profile points = 81
    set Write VTU      = false
    set Plots          = false
  end
end
subsection Patch
  set Chamber record   =
  set Chamber scene    = inputs/chamber/test_small.prm
  set Placement        = modulo
  set Patch size       = 1.5
  set Impact margin    = 0.5
  set Target coverage  = 0.9
  set Maximum impacts  = 5
  set Cells per contact radius = 3
  set Transition layers        = 1
  set Steps per contact time   = 15
  set Isotropic comparison = true
end
)";

    std::string fixed(double x)
    {
      char buf[64];
      std::snprintf(buf, sizeof(buf), "%.6g", x);
      return buf;
    }

    std::string resolve(const std::string &path)
    {
      if (path.empty() || path[0] == '/' || file_exists(path))
        return path;
      const std::string in_source = std::string(USP_SOURCE_DIR) + "/" + path;
      return file_exists(in_source) ? in_source : path;
    }

    // Area of the disc (centre c, radius r) inside the square |x|, |y| <= h:
    // a 64 x 64 midpoint rule over the disc's box (only for the
    // superposition estimate; relative error ~1e-3).
    double disc_in_square(double cx, double cy, double r, double h)
    {
      if (!(r > 0))
        return 0;
      const int n    = 64;
      const double d = 2 * r / n;
      int inside     = 0;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
          {
            const double x = cx - r + (i + 0.5) * d, y = cy - r + (j + 0.5) * d;
            if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r && std::abs(x) <= h && std::abs(y) <= h)
              ++inside;
          }
      return inside * d * d;
    }

    struct Metrics
    {
      double peak = 0, depth = 0, compressive_depth = 0;
    };
    Metrics metrics(const std::vector<double> &z, const std::vector<double> &s)
    {
      const auto m = coupling::profile_metrics(z, s);
      return {m.peak_stress_Pa, m.depth_of_peak_m, m.compressive_depth_m};
    }

    // One 3D run of the sequence: per impact the outcome and the patch profiles.
    struct PatchRun
    {
      std::vector<ImpactOutcome> outcomes;
      std::vector<PatchProfiles> profiles; // after each impact (elastic ones copy the previous)
      long long dofs = 0, cells = 0;
      double h = 0, B = 0, wall = 0;
    };
  } // namespace

  void declare_patch_parameters(dealii::ParameterHandler &prm)
  {
    using namespace dealii::Patterns;
    prm.enter_subsection("Impact");
    declare_impact_parameters(prm);
    // The patch's own default (a second declaration overrides the first's
    // default): its Q1 hexahedra at 3 cells per contact radius lock in
    // plastic flow with pointwise volumetric strains.
    prm.enter_subsection("Mesh");
    prm.declare_entry("Volumetric strain",
                      "cell mean",
                      Selection("pointwise|cell mean"),
                      "Volumetric strain of the target at the quadrature points, in the patch and in its "
                      "axisymmetric references: pointwise (full integration) or its cell mean (B-bar, mean "
                      "dilatation). The patch's default is the cell mean: with pointwise strains its Q1 "
                      "hexahedra at 3 cells per contact radius lock volumetrically and one impact's "
                      "print-averaged peak is 36 % too compressive, with the cell mean 4 % "
                      "(docs/theory_patch.md, Validation).");
    prm.leave_subsection();
    prm.leave_subsection();
    prm.enter_subsection("Patch");
    prm.declare_entry(
      "Chamber record",
      "",
      Anything(),
      "impacts.h5 of a 'usp chamber' run whose impacts strike the patch in time order. Empty: "
      "the chamber runs in-process from 'Chamber scene' into OUTPUT/chamber/.");
    prm.declare_entry("Chamber scene",
                      "inputs/chamber/test_small.prm",
                      Anything(),
                      "Parameter file of the in-process chamber run (relative paths: to the working folder, "
                      "else to the source tree). Its own 'Random seed' seeds the chamber.");
    prm.declare_entry(
      "Placement",
      "modulo",
      Selection("modulo|sub-square"),
      "modulo: every recorded point (x, y), shifted by a seeded random offset and taken modulo "
      "the impact square's side S (a periodic tiling of the sample); sub-square: only the "
      "points inside a seeded random S x S square of the sample, shifted into the patch.");
    prm.declare_entry("Patch size",
                      "1.5",
                      Double(0.5, 20),
                      "Side L of the averaging square, in print diameters of the axisymmetric model at the "
                      "record's rms normal velocity (-).");
    prm.declare_entry("Impact margin",
                      "0.5",
                      Double(0, 10),
                      "Impacts land up to this far beyond the averaging square (S = L + 2 w), in reference "
                      "contact radii (-): the square's edge sees its neighbours' prints.");
    prm.declare_entry(
      "Target coverage",
      "0.9",
      Double(0.01, 1.0),
      "The sequence stops when the painted coverage of the averaging square reaches this (-).");
    prm.declare_entry("Maximum impacts",
                      "5",
                      Integer(1, 100000),
                      "Or after this many impacts above Johnson's yield onset velocity (-).");
    prm.declare_entry("Cells per contact radius",
                      "3",
                      Integer(1, 64),
                      "Q1 cubes across the reference contact radius in the uniform zone (-).");
    prm.declare_entry("Fine zone depth",
                      "3",
                      Double(0.5, 50),
                      "Depth of the uniform zone, in reference contact radii (-).");
    prm.declare_entry("Block size",
                      "30",
                      Double(4, 1000),
                      "Half width and depth of the target block, in reference contact radii (-); rounded up "
                      "to h 2^K.");
    prm.declare_entry("Transition layers",
                      "1",
                      Integer(1, 8),
                      "Cells of each size around the finer zone before the next coarsening (-).");
    prm.declare_entry("Steps per contact time",
                      "15",
                      Integer(5, 100000),
                      "Base time step of the 3D runs = estimated contact time / this (-).");
    prm.declare_entry("Linear tolerance",
                      "1e-8",
                      Double(1e-14, 1e-2),
                      "GMRES tolerance relative to the right-hand side (-).");
    prm.declare_entry("Isotropic comparison",
                      "true",
                      Bool(),
                      "With an armstrong-frederick material: run the sequence again with its isotropic-only "
                      "counterpart (the same monotonic curve) and report the difference.");
    prm.declare_entry("Plots", "true", Bool(), "Make patch.png with impact_fe/patch/plot_patch.py.");
    prm.leave_subsection();
  }

  PatchParameters parse_patch_parameters(dealii::ParameterHandler &prm)
  {
    PatchParameters p;
    {
      ParameterSection s(prm, "Impact");
      p.impact = parse_impact_parameters(prm);
    }
    ParameterSection s(prm, "Patch");
    p.chamber_record           = prm.get("Chamber record");
    p.chamber_scene            = prm.get("Chamber scene");
    p.placement                = prm.get("Placement") == "modulo" ? Placement::modulo : Placement::sub_square;
    p.patch_size               = prm.get_double("Patch size");
    p.impact_margin            = prm.get_double("Impact margin");
    p.target_coverage          = prm.get_double("Target coverage");
    p.max_impacts              = prm.get_integer("Maximum impacts");
    p.cells_per_contact_radius = prm.get_integer("Cells per contact radius");
    p.fine_zone_depth          = prm.get_double("Fine zone depth");
    p.block_size               = prm.get_double("Block size");
    p.transition_layers        = prm.get_integer("Transition layers");
    p.steps_per_contact_time   = prm.get_integer("Steps per contact time");
    p.linear_tolerance         = prm.get_double("Linear tolerance");
    p.isotropic_comparison     = prm.get_bool("Isotropic comparison");
    p.make_plots               = prm.get_bool("Plots");
    const double half_fine     = p.patch_size + p.impact_margin + 2; // in contact radii, upper estimate
    require(p.block_size >= 2 * std::max(half_fine, p.fine_zone_depth),
            "Patch/Block size",
            p.block_size,
            "at least twice the fine zone (half width ~ Patch size + Impact margin + 2 contact radii, and "
            "'Fine zone depth')");
    if (p.chamber_record.empty())
      {
        if (!file_exists(resolve(p.chamber_scene)))
          throw InputError("entry 'Patch/Chamber scene' = '" + p.chamber_scene +
                           "': no such file (and 'Chamber record' is empty)");
      }
    else if (!file_exists(p.chamber_record))
      throw InputError("entry 'Patch/Chamber record' = '" + p.chamber_record + "': no such file");
    return p;
  }

  TargetMaterial isotropic_counterpart(const TargetMaterial &m)
  {
    TargetMaterial iso = m;
    if (m.law != HardeningLaw::armstrong_frederick)
      return iso;
    iso.name                 = m.name + " (isotropic counterpart)";
    iso.kinematic_modulus_Pa = 0;
    iso.dynamic_recovery     = 0;
    if (m.dynamic_recovery > 0)
      {
        iso.law                = HardeningLaw::voce;
        iso.voce_saturation_Pa = m.voce_saturation_Pa + m.kinematic_modulus_Pa / m.dynamic_recovery;
        if (!(m.voce_saturation_Pa > 0))
          iso.voce_rate = m.dynamic_recovery;
      }
    else
      {
        iso.law                  = HardeningLaw::voce;
        iso.hardening_modulus_Pa = m.hardening_modulus_Pa + m.kinematic_modulus_Pa;
      }
    return iso;
  }

  Sequence read_sequence(const std::string &path, Placement placement, double side, std::uint64_t seed)
  {
    H5Reader r(path);
    Sequence s;
    const std::pair<const char *, std::vector<double> *> sets[] = {{"impacts/time", &s.time_s},
                                                                   {"impacts/x", &s.x_m},
                                                                   {"impacts/y", &s.y_m},
                                                                   {"impacts/normal_velocity",
                                                                    &s.normal_velocity_m_s},
                                                                   {"impacts/angle", &s.angle_deg}};
    for (const auto &[name, target] : sets)
      {
        if (!r.has(name))
          throw InputError("'" + path + "' has no dataset '" + name + "': not an impacts.h5 of usp chamber");
        *target = r.read(name);
        if (target->size() != s.time_s.size())
          throw InputError("'" + path + "': dataset '" + name + "' has another length than impacts/time");
      }
    const double Ls = r.has_attribute("chamber_length_m") ? r.attribute_double("chamber_length_m") : 0;
    const double Ws = r.has_attribute("chamber_width_m") ? r.attribute_double("chamber_width_m") : 0;
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    double ox = 0, oy = 0;
    if (placement == Placement::modulo)
      {
        ox = uni(rng) * side;
        oy = uni(rng) * side;
      }
    else
      {
        if (!(Ls > side && Ws > side))
          throw InputError("'" + path + "': the sample (" + fixed(Ls) + " x " + fixed(Ws) +
                           " m) is not larger than the impact square (" + fixed(side) +
                           " m) for 'Placement = sub-square'");
        ox = uni(rng) * (Ls - side);
        oy = uni(rng) * (Ws - side);
      }
    std::vector<std::size_t> order(s.time_s.size());
    for (std::size_t i = 0; i < order.size(); ++i)
      order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return s.time_s[a] < s.time_s[b];
    });
    Sequence out;
    for (const std::size_t i : order)
      {
        if (!(s.normal_velocity_m_s[i] > 0))
          continue;
        double x = 0, y = 0;
        if (placement == Placement::modulo)
          {
            x = std::fmod(s.x_m[i] + ox, side);
            y = std::fmod(s.y_m[i] + oy, side);
            x += x < 0 ? side : 0;
            y += y < 0 ? side : 0;
          }
        else
          {
            x = s.x_m[i] - ox;
            y = s.y_m[i] - oy;
            if (x < 0 || x >= side || y < 0 || y >= side)
              continue;
          }
        out.time_s.push_back(s.time_s[i]);
        out.x_m.push_back(x - 0.5 * side);
        out.y_m.push_back(y - 0.5 * side);
        out.normal_velocity_m_s.push_back(s.normal_velocity_m_s[i]);
        out.angle_deg.push_back(s.angle_deg[i]);
      }
    return out;
  }

  namespace
  {
    // Checkpoint of one 3D sequence NAME (combined | isotropic) in DIR:
    //   NAME.kK.rankR.state  rank R's model state after K impacts (PatchModel::save_state);
    //   NAME.sequence        K, what identifies the impacts done (the dofs, (x, y, V) of each), the outcomes
    //                        and the patch profiles of impacts 1..K.
    // The sequence file is renamed into place only after every rank has written its state,
    // and the state of K - 1 is removed only then: a kill at any point leaves a consistent pair.
    struct Checkpoint
    {
      std::string dir, name;
      std::string state(std::size_t k, unsigned rank) const
      {
        return dir + "/" + name + ".k" + std::to_string(k) + ".rank" + std::to_string(rank) + ".state";
      }
      std::string sequence() const
      {
        return dir + "/" + name + ".sequence";
      }
    };

    // What identifies the impacts done: the dofs, then (x, y, V) of each.
    std::vector<double> sequence_key(const Sequence &seq, std::size_t k, long long dofs)
    {
      std::vector<double> key{double(dofs)};
      for (std::size_t i = 0; i < k; ++i)
        {
          key.push_back(seq.x_m[i]);
          key.push_back(seq.y_m[i]);
          key.push_back(seq.normal_velocity_m_s[i]);
        }
      return key;
    }

    template <typename T>
    void put(std::string &out, const T *data, std::size_t count)
    {
      out.append(reinterpret_cast<const char *>(data), count * sizeof(T));
    }

    template <typename T>
    bool get(const std::string &in, std::size_t &pos, T *data, std::size_t count)
    {
      const std::size_t bytes = count * sizeof(T);
      if (pos + bytes > in.size())
        return false;
      std::copy(in.data() + pos, in.data() + pos + bytes, reinterpret_cast<char *>(data));
      pos += bytes;
      return true;
    }

    void write_sequence_file(const Checkpoint &c, const Sequence &seq, const PatchRun &run)
    {
      std::string out               = "USPPSEQ1";
      const std::vector<double> key = sequence_key(seq, run.outcomes.size(), run.dofs);
      const std::uint64_t nk = key.size(), k = run.outcomes.size();
      put(out, &nk, 1);
      put(out, key.data(), key.size());
      put(out, &k, 1);
      for (std::size_t i = 0; i < k; ++i)
        {
          put(out, &run.outcomes[i], 1);
          const PatchProfiles &pr = run.profiles[i];
          const std::uint64_t np  = pr.depth_m.size();
          put(out, &np, 1);
          for (const auto *v : {&pr.depth_m, &pr.sigma_xx_Pa, &pr.sigma_yy_Pa, &pr.sigma_zz_Pa, &pr.peeq})
            put(out, v->data(), np);
        }
      write_file_atomic(c.sequence(), out);
    }

    // Reads the impacts done from a checkpoint of the same sequence (the
    // same first impacts on the same mesh; the run may plan more of them);
    // false if none is there.
    bool read_sequence_file(const Checkpoint &c, const Sequence &seq, std::size_t n, PatchRun &run)
    {
      if (!file_exists(c.sequence()))
        return false;
      const std::string in = read_file(c.sequence());
      std::size_t pos      = 8;
      std::uint64_t nk = 0, k = 0;
      std::vector<double> stored;
      bool ok = in.compare(0, 8, "USPPSEQ1") == 0 && get(in, pos, &nk, 1) && nk < (1u << 26);
      if (ok)
        {
          stored.resize(nk);
          ok = get(in, pos, stored.data(), nk) && get(in, pos, &k, 1);
        }
      if (!ok)
        throw InputError("--restart: " + c.sequence() + " is not a patch checkpoint (or is truncated)");
      if (k > n)
        throw InputError("--restart: " + c.sequence() + " holds " + std::to_string(k) +
                         " impacts, more than this run's " + std::to_string(n) + " (Patch/Maximum impacts)");
      if (stored != sequence_key(seq, k, run.dofs))
        throw InputError(
          "--restart: " + c.sequence() +
          " was written for another impact sequence or mesh (restart with the parameters, seed and "
          "chamber record of the run it comes from)");
      for (std::size_t i = 0; i < k; ++i)
        {
          ImpactOutcome o;
          PatchProfiles pr;
          std::uint64_t np = 0;
          ok               = get(in, pos, &o, 1) && get(in, pos, &np, 1) && np < (1u << 24);
          for (auto *v : {&pr.depth_m, &pr.sigma_xx_Pa, &pr.sigma_yy_Pa, &pr.sigma_zz_Pa, &pr.peeq})
            {
              v->resize(ok ? np : 0);
              ok = ok && get(in, pos, v->data(), np);
            }
          if (!ok)
            throw InputError("--restart: " + c.sequence() + " is truncated");
          run.outcomes.push_back(o);
          run.profiles.push_back(pr);
        }
      return true;
    }

    PatchRun run_sequence(const PatchModelParameters &mp,
                          const Sequence &seq,
                          std::size_t n,
                          double v_yield,
                          const Checkpoint &checkpoint,
                          const std::string &restart_dir,
                          const std::function<void(const std::string &)> &log)
    {
      PatchRun run;
      PatchModel model(mp, MPI_COMM_WORLD, log);
      run.dofs              = model.n_dofs();
      run.cells             = model.n_cells();
      run.h                 = model.cell_size();
      run.B                 = model.block_half_width();
      const auto key        = sequence_key(seq, n, run.dofs);
      const unsigned rank   = dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD);
      PatchProfiles current = model.patch_average();
      if (!restart_dir.empty())
        {
          const Checkpoint from{restart_dir + "/checkpoint", checkpoint.name};
          if (read_sequence_file(from, seq, n, run) && !run.outcomes.empty())
            {
              model.load_state(from.state(run.outcomes.size(), rank));
              current = run.profiles.back();
              for (const auto &o : run.outcomes)
                run.wall += o.wall_time_s;
              log("patch: " + checkpoint.name + ": " + std::to_string(run.outcomes.size()) + " of " +
                  std::to_string(n) + " impacts taken from " + from.sequence());
            }
        }
      auto save = [&](std::size_t k) {
        model.save_state(checkpoint.state(k, rank));
        dealii::Utilities::MPI::sum(0, MPI_COMM_WORLD); // every rank's state is in place
        if (rank == 0)
          write_sequence_file(checkpoint, seq, run);
        dealii::Utilities::MPI::sum(0, MPI_COMM_WORLD);
        if (k > 0)
          std::remove(checkpoint.state(k - 1, rank).c_str());
      };
      if (!run.outcomes.empty())
        save(run.outcomes.size()); // the folder of this run holds its own checkpoint
      for (std::size_t i = run.outcomes.size(); i < n; ++i)
        {
          ImpactOutcome o;
          o.x_m                 = seq.x_m[i];
          o.y_m                 = seq.y_m[i];
          o.impact_velocity_m_s = seq.normal_velocity_m_s[i];
          if (seq.normal_velocity_m_s[i] > v_yield)
            {
              log("patch: impact " + std::to_string(i + 1) + " of " + std::to_string(n) + " (" +
                  mp.base.target.name + ")");
              o       = model.impact(seq.x_m[i], seq.y_m[i], seq.normal_velocity_m_s[i]);
              current = model.patch_average();
            }
          run.wall += o.wall_time_s;
          run.outcomes.push_back(o);
          run.profiles.push_back(current);
          save(i + 1);
        }
      return run;
    }

    std::vector<double> mean_in_plane(const PatchProfiles &p)
    {
      std::vector<double> m(p.sigma_xx_Pa.size());
      for (std::size_t i = 0; i < m.size(); ++i)
        m[i] = 0.5 * (p.sigma_xx_Pa[i] + p.sigma_yy_Pa[i]);
      return m;
    }

    std::vector<double> flatten(const std::vector<std::vector<double>> &rows)
    {
      std::vector<double> out;
      for (const auto &r : rows)
        out.insert(out.end(), r.begin(), r.end());
      return out;
    }

    JsonObject compare(const std::vector<double> &z,
                       const std::vector<double> &patch,
                       const std::vector<double> &reference,
                       const std::string &what)
    {
      const Metrics a = metrics(z, patch), b = metrics(z, reference);
      JsonObject j;
      j.add("what", what)
        .add("patch_peak_stress_Pa", a.peak)
        .add("reference_peak_stress_Pa", b.peak)
        .add("peak_difference_Pa", a.peak - b.peak)
        .add("peak_relative_difference", b.peak != 0 ? (a.peak - b.peak) / std::abs(b.peak) : 0.0)
        .add("patch_depth_of_peak_m", a.depth)
        .add("reference_depth_of_peak_m", b.depth)
        .add("depth_of_peak_difference_m", a.depth - b.depth)
        .add("patch_compressive_depth_m", a.compressive_depth)
        .add("reference_compressive_depth_m", b.compressive_depth)
        .add("compressive_depth_difference_m", a.compressive_depth - b.compressive_depth)
        .add("compressive_depth_relative_difference",
             b.compressive_depth > 0 ? (a.compressive_depth - b.compressive_depth) / b.compressive_depth
                                     : 0.0);
      return j;
    }

    int run(RunContext &ctx)
    {
      const PatchParameters p = parse_patch_parameters(ctx.prm);
      const bool root         = dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
      const auto log          = [&](const std::string &l) {
        if (!root)
          return;
        if (l.rfind("  step", 0) == 0)
          ctx.folder.log_file_only(l);
        else
          ctx.folder.log(l);
      };
      const auto quiet = [](const std::string &) {};

      // 1. The chamber record.
      std::string record = p.chamber_record;
      if (record.empty())
        {
          record = ctx.folder.path("chamber/impacts.h5");
          if (root)
            {
              dealii::ParameterHandler cprm;
              cprm.declare_entry("Random seed", "1", dealii::Patterns::Integer(0), "Seed (-).");
              coupling::declare_chamber_parameters(cprm);
              const std::string scene = resolve(p.chamber_scene);
              parse_parameters(cprm, read_file(scene), scene);
              dynamics::ChamberParameters cp = coupling::parse_chamber_parameters(cprm);
              cp.seed                        = cprm.get_integer("Random seed");
              cp.make_plots                  = false;
              RunFolder chamber_folder(ctx.folder.path("chamber"), true);
              RunContext sub{chamber_folder, cprm};
              sub.seed       = cp.seed;
              sub.provenance = ctx.provenance;
              log("patch: chamber run from " + scene + " into " + chamber_folder.dir());
              coupling::run_chamber_stage(cp, sub);
            }
          MPI_Barrier(MPI_COMM_WORLD);
        }

      // 2. The reference impact: the record's rms normal velocity.
      ImpactParameters ip  = p.impact;
      const double v_yield = johnson_yield_velocity(ip);
      double v_rms         = 0;
      {
        const Sequence all = read_sequence(record, Placement::modulo, 1.0, ctx.seed);
        std::size_t count  = 0;
        for (double v : all.normal_velocity_m_s)
          if (v > v_yield)
            {
              v_rms += v * v;
              ++count;
            }
        if (count == 0)
          throw InputError("'" + record + "': no impact above the yield onset velocity " + fixed(v_yield) +
                           " m/s");
        v_rms = std::sqrt(v_rms / count);
      }
      const ImpactResult ref = simulate_impact(ip, v_rms, quiet);
      const double a_ref = 0.5 * ref.print_diameter_m, L = p.patch_size * ref.print_diameter_m,
                   w = p.impact_margin * a_ref, S = L + 2 * w;
      log("patch: reference impact at the rms normal velocity " + fixed(v_rms) + " m/s: print diameter " +
          fixed(ref.print_diameter_m) + " m; averaging square L = " + fixed(L) +
          " m, impact square S = " + fixed(S) + " m");

      // 3. The sequence, in time order, until the coverage or the count.
      const Sequence seq = read_sequence(record, p.placement, S, ctx.seed);
      std::vector<std::vector<double>> single; // print-averaged sigma_rr of each impact
      std::vector<double> print_d, coverage, sup_area;
      std::vector<double> depth;
      std::size_t n = 0;
      int plastic   = 0;
      double cov    = 0;
      for (; n < seq.normal_velocity_m_s.size() && plastic < p.max_impacts && cov < p.target_coverage; ++n)
        {
          const double v = seq.normal_velocity_m_s[n];
          if (v > v_yield)
            {
              const ImpactResult r = simulate_impact(ip, v, quiet);
              single.push_back(r.sigma_rr_print_average_Pa);
              print_d.push_back(r.print_diameter_m);
              depth = r.depth_m;
              ++plastic;
            }
          else
            {
              single.push_back(std::vector<double>(ip.profile_points, 0.0));
              print_d.push_back(0);
            }
          std::vector<double> xs, ys;
          for (std::size_t i = 0; i <= n; ++i)
            {
              xs.push_back(seq.x_m[i] + 0.5 * L);
              ys.push_back(seq.y_m[i] + 0.5 * L);
            }
          cov = coupling::paint_coverage(xs, ys, print_d, L, L, 1, 1, L / 400).back();
          coverage.push_back(cov);
          sup_area.push_back(disc_in_square(seq.x_m[n], seq.y_m[n], 0.5 * print_d[n], 0.5 * L));
        }
      if (plastic == 0)
        throw InputError("'" + record + "': no impact above the yield onset velocity on the patch");
      double d_max = 0;
      for (double d : print_d)
        d_max = std::max(d_max, d);
      log("patch: " + std::to_string(n) + " impacts (" + std::to_string(plastic) +
          " above the yield onset velocity " + fixed(v_yield) + " m/s), painted coverage " + fixed(cov) +
          ", largest print " + fixed(d_max) + " m");

      // 4. The 3D runs.
      PatchModelParameters mp;
      mp.base                   = ip;
      mp.patch_size_m           = L;
      mp.cell_size_m            = a_ref / p.cells_per_contact_radius;
      mp.fine_half_width_m      = 0.5 * S + 0.5 * d_max + mp.cell_size_m;
      mp.fine_depth_m           = p.fine_zone_depth * a_ref;
      mp.block_half_width_m     = p.block_size * a_ref;
      mp.transition_layers      = p.transition_layers;
      mp.steps_per_contact_time = p.steps_per_contact_time;
      mp.linear_tolerance       = p.linear_tolerance;
      const std::string cdir    = ctx.folder.path("checkpoint");
      if (root)
        std::filesystem::create_directories(cdir);
      dealii::Utilities::MPI::sum(0, MPI_COMM_WORLD);
      const PatchRun main_run = run_sequence(mp, seq, n, v_yield, {cdir, "combined"}, ctx.restart_dir, log);

      const bool do_iso = p.isotropic_comparison && ip.target.law == HardeningLaw::armstrong_frederick;
      PatchRun iso_run;
      std::vector<std::vector<double>> single_iso;
      ImpactParameters ip_iso = ip;
      ip_iso.target           = isotropic_counterpart(ip.target);
      if (do_iso)
        {
          for (std::size_t i = 0; i < n; ++i)
            single_iso.push_back(
              seq.normal_velocity_m_s[i] > v_yield
                ? simulate_impact(ip_iso, seq.normal_velocity_m_s[i], quiet).sigma_rr_print_average_Pa
                : std::vector<double>(ip.profile_points, 0.0));
          PatchModelParameters mpi = mp;
          mpi.base.target          = ip_iso.target;
          iso_run = run_sequence(mpi, seq, n, v_yield, {cdir, "isotropic"}, ctx.restart_dir, log);
        }

      // 5. References after each impact.
      const std::size_t np = depth.size();
      auto references      = [&](const std::vector<std::vector<double>> &s,
                            std::vector<std::vector<double>> &avg,
                            std::vector<std::vector<double>> &sup) {
        std::vector<double> acc(np, 0.0), acc_sup(np, 0.0);
        for (std::size_t k = 0; k < n; ++k)
          {
            for (std::size_t j = 0; j < np; ++j)
              {
                acc[j] += s[k][j];
                acc_sup[j] += sup_area[k] * s[k][j] / (L * L);
              }
            std::vector<double> a(np);
            for (std::size_t j = 0; j < np; ++j)
              a[j] = acc[j] / (k + 1);
            avg.push_back(a);
            sup.push_back(acc_sup);
          }
      };
      std::vector<std::vector<double>> avg, sup, avg_iso, sup_iso;
      references(single, avg, sup);
      if (do_iso)
        references(single_iso, avg_iso, sup_iso);

      if (!root)
        return 0;

      const PatchProfiles &last           = main_run.profiles.back();
      const std::vector<double> mean_last = mean_in_plane(last);
      JsonObject j;
      j.add("target_material", ip.target.name)
        .add("hardening_law", to_string(ip.target.law))
        .add("chamber_record", record)
        .add("placement", p.placement == Placement::modulo ? "modulo" : "sub-square")
        .add("reference_velocity_m_s", v_rms)
        .add("reference_print_diameter_m", ref.print_diameter_m)
        .add("patch_size_m", L)
        .add("impact_square_m", S)
        .add("impacts", (long long)n)
        .add("plastic_impacts", plastic)
        .add("yield_onset_velocity_m_s", v_yield)
        .add("painted_coverage", cov)
        .add("cell_size_m", main_run.h)
        .add("block_half_width_m", main_run.B)
        .add("dofs", main_run.dofs)
        .add("cells", main_run.cells)
        .add("mpi_ranks", (long long)dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD))
        .add("wall_time_3d_s", main_run.wall)
        .add("wall_time_s", ctx.folder.elapsed_seconds());
      j.add("patch_vs_pipeline_average",
            compare(depth,
                    mean_last,
                    avg.back(),
                    "patch mean in-plane stress vs (1/N) sum of print-averaged sigma_rr"));
      j.add("patch_vs_print_superposition",
            compare(depth, mean_last, sup.back(), "patch mean in-plane stress vs print-disc superposition"));
      if (do_iso)
        {
          const std::vector<double> mean_iso = mean_in_plane(iso_run.profiles.back());
          j.add("isotropic_vs_combined",
                compare(depth, mean_iso, mean_last, "isotropic patch vs combined patch"));
          j.add("isotropic_patch_vs_pipeline_average",
                compare(depth, mean_iso, avg_iso.back(), "isotropic patch vs its pipeline average"));
          j.add("isotropic_material", ip_iso.target.name);
        }
      // Convergence with coverage: the peak of the patch mean after each impact.
      std::vector<double> peak_k, peak_avg_k;
      for (std::size_t k = 0; k < n; ++k)
        {
          peak_k.push_back(metrics(depth, mean_in_plane(main_run.profiles[k])).peak);
          peak_avg_k.push_back(metrics(depth, avg[k]).peak);
        }
      j.add("coverage_after_impact", coverage).add("patch_peak_after_impact_Pa", peak_k);
      j.add("pipeline_average_peak_after_impact_Pa", peak_avg_k);
      ctx.folder.write_text("summary.json", j.str() + "\n");

      {
        H5Writer h5(ctx.folder.path("patch.h5"));
        write_provenance(h5, ctx.provenance);
        h5.set_attribute("target_material", ip.target.name);
        h5.set_attribute("hardening_law", to_string(ip.target.law));
        h5.set_attribute("axes",
                         std::string("x, y in the surface (the averaging square |x|, |y| <= L/2), z up, "
                                     "the surface at z = 0; depth = -z"));
        h5.set_attribute("patch_size_m", L);
        h5.set_attribute("impact_square_m", S);
        h5.set_attribute("chamber_record", record);
        {
          struct Column
          {
            const char *name;
            const std::vector<double> &values;
            const char *units, *what;
          };
          const Column columns[] = {
            {"time_s", seq.time_s, "s", "chamber time of each impact of the sequence"},
            {"x_m", seq.x_m, "m", "impact point x in the patch (mapped from the record)"},
            {"y_m", seq.y_m, "m", "impact point y in the patch (mapped from the record)"},
            {"normal_velocity_m_s",
             seq.normal_velocity_m_s,
             "m/s",
             "normal impact velocity (the only velocity component used)"},
            {"angle_deg", seq.angle_deg, "deg", "recorded incidence angle (not used: normal impacts)"}};
          for (const Column &c : columns)
            h5.write(std::string("sequence/") + c.name,
                     std::vector<double>(c.values.begin(), c.values.begin() + n),
                     c.units,
                     c.what);
        }
        h5.write(
          "sequence/print_diameter_m",
          print_d,
          "m",
          "print diameter of the axisymmetric model at the impact's velocity (0 below the yield onset)");
        h5.write("sequence/painted_coverage",
                 coverage,
                 "1",
                 "painted coverage of the averaging square after each impact");
        std::vector<double> rest, work, pd3, force;
        for (const auto &o : main_run.outcomes)
          {
            rest.push_back(o.restitution);
            work.push_back(o.plastic_work_J);
            pd3.push_back(o.print_diameter_m);
            force.push_back(o.peak_force_N);
          }
        h5.write("sequence/restitution_3d",
                 rest,
                 "1",
                 "rebound / impact velocity in the patch model (0: elastic, skipped)");
        h5.write("sequence/plastic_work_3d_J", work, "J", "plastic work of each impact in the patch model");
        h5.write("sequence/print_diameter_3d_m",
                 pd3,
                 "m",
                 "twice the largest distance of a contact node from the impact axis in the patch model");
        h5.write("sequence/peak_force_3d_N", force, "N", "peak contact force in the patch model");
        h5.write("depth_m", depth, "m", "depth below the original surface");
        auto rows = [&](const PatchRun &r, std::vector<double> PatchProfiles::*f) {
          std::vector<std::vector<double>> m;
          for (const auto &pr : r.profiles)
            m.push_back(pr.*f);
          return flatten(m);
        };
        auto write_run = [&](const std::string &g, const PatchRun &r) {
          std::vector<std::vector<double>> means;
          for (const auto &pr : r.profiles)
            means.push_back(mean_in_plane(pr));
          struct Field
          {
            const char *name;
            std::vector<double> values;
            const char *units, *what;
          };
          const Field fields[] = {
            {"sigma_xx_Pa", rows(r, &PatchProfiles::sigma_xx_Pa), "Pa", "residual sigma_xx"},
            {"sigma_yy_Pa", rows(r, &PatchProfiles::sigma_yy_Pa), "Pa", "residual sigma_yy"},
            {"sigma_mean_Pa", flatten(means), "Pa", "(sigma_xx + sigma_yy)/2"},
            {"sigma_zz_Pa", rows(r, &PatchProfiles::sigma_zz_Pa), "Pa", "residual sigma_zz"},
            {"peeq", rows(r, &PatchProfiles::peeq), "1", "equivalent plastic strain"}};
          for (const Field &f : fields)
            h5.write_matrix(g + "/" + f.name,
                            f.values,
                            n,
                            np,
                            f.units,
                            std::string(f.what) +
                              " averaged over the averaging square, after each impact (rows) at each depth");
        };
        write_run("patch", main_run);
        h5.write_matrix(
          "single/sigma_rr_print_average_Pa",
          flatten(single),
          n,
          np,
          "Pa",
          "axisymmetric model: residual sigma_rr averaged over the print disc, each impact (rows)");
        h5.write_matrix(
          "single/pipeline_average_Pa",
          flatten(avg),
          n,
          np,
          "Pa",
          "the pipeline's average (1/k) sum_{i<=k} of the print-averaged profiles, after k impacts");
        h5.write_matrix("single/print_superposition_Pa",
                        flatten(sup),
                        n,
                        np,
                        "Pa",
                        "(1/L^2) sum_{i<=k} |print disc i inside the square| x print-averaged profile i");
        if (do_iso)
          {
            write_run("isotropic/patch", iso_run);
            h5.write_matrix("isotropic/single/pipeline_average_Pa",
                            flatten(avg_iso),
                            n,
                            np,
                            "Pa",
                            "the pipeline's average with the isotropic counterpart, after k impacts");
            h5.write_string("isotropic/material", ip_iso.target.name, "isotropic-only counterpart material");
          }
        h5.close();
      }

      if (p.make_plots)
        {
          run_plot_script(ctx.folder, USP_SOURCE_DIR "/impact_fe/patch/plot_patch.py", "plot.log");
        }

      const Metrics mp_ = metrics(depth, mean_last), ma = metrics(depth, avg.back());
      log("patch: after " + std::to_string(n) + " impacts (coverage " + fixed(cov) + "): patch peak " +
          fixed(mp_.peak) + " Pa at " + fixed(mp_.depth) + " m, compressive depth " +
          fixed(mp_.compressive_depth) + " m; pipeline average peak " + fixed(ma.peak) + " Pa at " +
          fixed(ma.depth) + " m, compressive depth " + fixed(ma.compressive_depth) + " m");
      if (ctx.test_output)
        {
          std::cout << "impacts " << n << "\npainted_coverage " << fixed(cov) << "\npatch_peak_Pa "
                    << fixed(mp_.peak) << "\npipeline_average_peak_Pa " << fixed(ma.peak) << '\n';
          std::cout.flush();
        }
      return 0;
    }
  } // namespace

  Subcommand patch_subcommand()
  {
    Subcommand s;
    s.name    = "patch";
    s.summary = "a square patch struck by the chamber's impacts in time order: the patch-averaged residual "
                "stress against the pipeline's single-impact average (deal.II 3D, p4est, MPI)";
    s.description =
      "Takes the impacts of a chamber record in time order, maps them into a square patch, and strikes one "
      "3D "
      "elastoplastic target (J2, history carried from impact to impact, frictionless active-set contact, the "
      "shot's motion through loading and rebound, normal velocity only) with them until a painted coverage "
      "or "
      "a number of impacts. Writes the patch-averaged residual stress profiles after each impact beside the "
      "pipeline's average of the same impacts' single-impact profiles (axisymmetric model), and the "
      "isotropic-only counterpart's run: patch.h5, summary.json, patch.png. Runs under mpirun -np K. See "
      "docs/theory_patch.md.";
    s.default_scene  = default_scene;
    s.default_output = "patch-output";
    s.declare        = [](dealii::ParameterHandler &prm) { declare_patch_parameters(prm); };
    s.check          = [](dealii::ParameterHandler &prm) { parse_patch_parameters(prm); };
    s.run            = run;
    s.restartable    = true;
    return s;
  }
} // namespace usp::impact_fe::patch
