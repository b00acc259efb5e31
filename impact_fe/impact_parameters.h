#pragma once
// Inputs of the single-impact model (docs/theory_impact.md): the shot, the
// target material and its hardening law, the mesh, the time stepping and the
// output profiles. SI units throughout. The estimates at the end (Hertz,
// Johnson, a plastic energy balance) size the mesh and the time step before
// the finite element model knows anything, and anchor the validation tests.
#include <deal.II/base/parameter_handler.h>

#include <string>
#include <vector>

namespace usp::impact_fe
{
  enum class HardeningLaw
  {
    linear,             // sigma_y = sigma_0 + H p
    voce,               // sigma_y = sigma_0 + Q (1 - exp(-b p)) + H p
    johnson_cook,       // sigma_y = (A + B p^n)(1 + C ln(pdot/pdot_0)), temperature ignored
    armstrong_frederick // Voce isotropic + Armstrong-Frederick kinematic (C_k, gamma_k)
  };

  std::string to_string(HardeningLaw law);

  struct TargetMaterial
  {
    std::string name         = "Al2024-T351";
    double youngs_modulus_Pa = 73.1e9;
    double poisson_ratio     = 0.33;
    double density_kg_m3     = 2780;
    HardeningLaw law         = HardeningLaw::johnson_cook;
    // linear, Voce and the isotropic part of armstrong_frederick
    double yield_stress_Pa      = 325e6;
    double hardening_modulus_Pa = 0;
    double voce_saturation_Pa   = 0; // Q
    double voce_rate            = 0; // b
    // Johnson-Cook
    double jc_A_Pa = 265e6, jc_B_Pa = 426e6, jc_n = 0.34, jc_C = 0.015, jc_reference_rate_1_s = 1.0;
    // Armstrong-Frederick kinematic part
    double kinematic_modulus_Pa = 0; // C_k
    double dynamic_recovery     = 0; // gamma_k

    double shear_modulus() const
    {
      return youngs_modulus_Pa / (2 * (1 + poisson_ratio));
    }
    double bulk_modulus() const
    {
      return youngs_modulus_Pa / (3 * (1 - 2 * poisson_ratio));
    }
    /// Flow stress at zero plastic strain and quasi-static rate.
    double initial_yield_stress() const
    {
      return law == HardeningLaw::johnson_cook ? jc_A_Pa : yield_stress_Pa;
    }
  };

  /// The built-in materials (mirrored, with sources, in inputs/materials/).
  std::vector<std::string> material_names();
  TargetMaterial builtin_material(const std::string &name);

  struct ImpactParameters
  {
    // Shot
    double diameter_m             = 3e-3;
    double density_kg_m3          = 7800;
    bool rigid                    = true;
    double shot_youngs_modulus_Pa = 210e9;
    double shot_poisson_ratio     = 0.3;

    TargetMaterial target;

    double impact_velocity_m_s = 3.0;
    std::vector<double> velocities_m_s; // empty: a single impact

    // Mesh: lengths are multiples of the estimated maximum contact radius.
    double target_size           = 80;  // radius and depth of the target
    double fine_zone_radius      = 1.5; // uniform cells for r < this
    double fine_zone_depth       = 3.0; // and for depth < this
    int cells_per_contact_radius = 8;
    double grading_ratio         = 2.0; // growth of cell size outside the fine zone
    int refinement_level         = 0;   // global refinements of the whole mesh
    int fe_degree                = 2;
    // Volumetric strain of the target (docs/theory_impact_3d.md, section 2a):
    // false: at each quadrature point (full integration); true: its cell
    // mean (B-bar, mean dilatation: removes the volumetric locking of Q1
    // under isochoric plastic flow).
    bool mean_dilatation = false;

    // Time stepping
    int steps_per_contact_time = 50;   // dt = estimated contact time / this
    double newton_tolerance    = 1e-6; // relative residual
    int max_newton_iterations  = 25;
    int max_step_cuts          = 8;
    int max_steps              = 20000;
    bool dynamic_target = false; // Newmark inertia of the target (the reference for the quasi-static default)
    // Adaptive steps (docs/theory_impact.md, section 1): the step is set so that the contact edge crosses at
    // most adaptive_edge_cells cells and the contact force changes by at most adaptive_force_change of its
    // peak per step, between t_c / adaptive_max_steps and t_c / adaptive_min_steps.
    bool adaptive_steps          = false;
    double adaptive_edge_cells   = 0.5;
    double adaptive_force_change = 0.1;
    int adaptive_min_steps       = 10;
    int adaptive_max_steps       = 400;

    // Output
    double profile_depth_m = 1e-3;
    int profile_points     = 101;
    bool write_vtu         = true;
    int vtu_every_steps    = 0; // with write_vtu: fields every this many steps during the impact (0: none)
    bool make_plots        = true;

    double shot_radius() const
    {
      return 0.5 * diameter_m;
    }
    double shot_mass() const;
    /// 1/E* = (1 - nu_t^2)/E_t + (1 - nu_s^2)/E_s (second term 0 for a rigid shot).
    double effective_modulus() const;
  };

  /// Hertz elastic impact of a sphere on a half-space at velocity v.
  struct HertzImpact
  {
    double max_penetration_m, peak_force_N, contact_radius_m, contact_time_s, peak_pressure_Pa;
  };
  HertzImpact hertz_impact(const ImpactParameters &p, double v);

  /// Johnson's yield onset velocity (Contact Mechanics 11.4): rho V_y^2 / Y = 26 (Y/E*)^4.
  double johnson_yield_velocity(const ImpactParameters &p);

  /// Upper estimate of the maximum contact radius: the larger of Hertz and a
  /// fully plastic energy balance (mean pressure 2.8 Y, a^2 = 2 R delta).
  double estimated_contact_radius(const ImpactParameters &p, double v);
  /// Estimated contact duration: the longer of Hertz and the fully plastic loading quarter period plus Hertz
  /// unloading.
  double estimated_contact_time(const ImpactParameters &p, double v);

  /// Declares the entries in the current subsection level.
  void declare_impact_parameters(dealii::ParameterHandler &prm);
  /// Reads and cross-checks; throws usp::InputError naming the entry.
  ImpactParameters parse_impact_parameters(dealii::ParameterHandler &prm);
} // namespace usp::impact_fe
