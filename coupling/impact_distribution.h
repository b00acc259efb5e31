#pragma once
// Stage 1 of the pipeline (docs/architecture.md): the impact distribution.
//
// The sample impacts i = 1..N of one record, with normal velocity V_i > 0,
// point (x_i, y_i) and incidence angle theta_i, recorded over a window of
// duration T on a sample of L x B, by shot of diameter d and density rho_s:
//
//     <V>   = (1/N) sum_i V_i,        V_rms = sqrt((1/N) sum_i V_i^2),
//     n     = N / (L B T)             (impacts per unit area and time).
//
// T, L, B, d and rho_s belong to the record: read from the impacts file's
// own attributes (or, for a killed run's partial file, from its stored
// parameters and the time of its last impact), never from the scene that
// reads it. With replicas r = 1..R (seeds seed, seed+1, ...) the impacts are
// pooled and T = R T_1 is their total exposure (each replica covers the same
// area over the same window T_1: n is then the mean of the replicas'
// densities, and the coverage is that of R T_1 of peening).
#include <cstdint>
#include <string>
#include <vector>

#include "common/parameters.h"
#include "coupling/sample_maps.h"
#include "dynamics/chamber_parameters.h"

namespace usp::coupling
{
  struct ImpactDistribution
  {
    ImpactRecord record;                // the impacts with V > 0
    std::vector<double> sorted_velocity; // m/s, increasing
    double duration_s         = 0;      // s, recorded window after the warm-up (R replicas: R windows)
    double sample_length_m    = 0;      // sample (chamber top) along x
    double sample_width_m     = 0;      // along y
    double shot_diameter_m    = 0;
    double shot_density_kg_m3 = 0;
    std::uint64_t seed        = 0;
    std::string source;      // the file(s) it came from
    std::string fingerprint; // of what made it (parameters, seed, version)
    bool partial = false;    // a killed run's file: T up to its last impact
    std::vector<double> replica_means; // m/s, mean normal velocity per replica (R > 1)

    double mean_velocity() const;
    double rms_velocity() const;
    double max_velocity() const;
    /// Standard deviation of the replicas' mean velocities (0 for one), m/s.
    double replica_std() const;
    /// Share of the impacts with a <= V <= b.
    double share_in(double a, double b) const;
  };

  /// Reads an impacts.h5 of `usp chamber` on rank 0 and shares it with every
  /// rank (collective). Refuses (InputError naming the file, the dataset and
  /// the row) a non-finite value, a file without the datasets, or one without
  /// the window it covers.
  ImpactDistribution read_impact_distribution(const std::string &path);

  /// The same, on the calling rank only (no MPI).
  ImpactDistribution read_impact_file(const std::string &path);

  /// Runs REPLICAS chambers (seeds ctx.seed + k, replica k on rank k mod
  /// ranks) into ctx.folder/SUBDIR (or SUBDIR/replica_K) and pools their
  /// sample impacts on every rank. On --restart a stored chamber run is
  /// reused only if its fingerprint (parameters, seed, version) matches.
  ImpactDistribution chamber_distribution(const dynamics::ChamberParameters &chamber,
                                          usp::RunContext &ctx,
                                          const std::string &subdir,
                                          int replicas);

  /// The fingerprint of a chamber run: every parameter that changes its
  /// impacts, the seed and the program version.
  std::string chamber_fingerprint(const dynamics::ChamberParameters &chamber,
                                  std::uint64_t seed,
                                  const std::string &version);

  /// Logs the distribution's count and velocities (and the replicas' spread).
  void log_distribution(const ImpactDistribution &d, usp::RunFolder &folder);
} // namespace usp::coupling
