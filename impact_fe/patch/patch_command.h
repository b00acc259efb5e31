#pragma once
// `usp patch`: a square patch of the sample struck by the chamber's impacts
// in time order (docs/theory_patch.md).
#include <deal.II/base/parameter_handler.h>

#include <cstdint>
#include <string>
#include <vector>

#include "common/parameters.h"
#include "impact_fe/impact_parameters.h"

namespace usp::impact_fe::patch
{
  enum class Placement
  {
    modulo,    // every recorded point, taken modulo the impact square's side
    sub_square // only the points inside a seeded random sub-square of the sample
  };

  struct PatchParameters
  {
    ImpactParameters impact;         // shot, material, the single-impact reference runs
    std::string chamber_record;      // impacts.h5; empty: run 'chamber_scene' in-process
    std::string chamber_scene;       // prm of the in-process chamber run
    Placement placement = Placement::modulo;
    double patch_size     = 1.5; // side L of the averaging square, in reference print diameters
    double impact_margin  = 0.5; // impacts land up to this beyond the square, in reference contact radii
    double target_coverage = 0.9;
    int max_impacts        = 5; // impacts above the yield onset velocity
    int cells_per_contact_radius = 3;
    double fine_zone_depth       = 3.0; // reference contact radii
    double block_size            = 30;  // block half width and depth, reference contact radii
    int transition_layers        = 1;
    int steps_per_contact_time   = 15;
    double linear_tolerance      = 1e-8;
    bool isotropic_comparison    = true;
    bool make_plots              = true;
  };

  void declare_patch_parameters(dealii::ParameterHandler &prm);
  PatchParameters parse_patch_parameters(dealii::ParameterHandler &prm);

  /// The isotropic-only counterpart of a combined (armstrong-frederick)
  /// material with the same monotonic uniaxial curve when b = gamma_k:
  /// Voce with Q + C_k/gamma_k (linear H + C_k if gamma_k = 0).
  TargetMaterial isotropic_counterpart(const TargetMaterial &m);

  /// Impacts mapped into the impact square |x|, |y| <= S/2, in time order.
  struct Sequence
  {
    std::vector<double> time_s, x_m, y_m, normal_velocity_m_s, angle_deg;
  };
  /// Reads impacts.h5 (datasets impacts/time, x, y, normal_velocity, angle;
  /// root attributes chamber_length_m, chamber_width_m) and maps its points
  /// into the square of side S: modulo, shifted by a seeded offset, or the
  /// points inside a seeded random sub-square. Throws InputError.
  Sequence read_sequence(const std::string &impacts_h5, Placement placement, double side, std::uint64_t seed);

  usp::Subcommand patch_subcommand();
} // namespace usp::impact_fe::patch
