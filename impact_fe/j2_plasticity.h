#pragma once
// Small-strain J2 plasticity with isotropic (linear, Voce, Johnson-Cook) and
// Armstrong-Frederick kinematic hardening, integrated by backward Euler
// ("radial return"). Tensors are 3-D: the axisymmetric model maps
// (r, z, theta) to the indices (0, 1, 2); only rr, zz, tt and rz are nonzero.
//
// Elasticity:   sigma = K tr(eps) 1 + 2 G (dev(eps) - eps_p)
// Yield function (relative stress xi = s - X, s = dev sigma):
//     f = sqrt(3/2) |xi| - sigma_y(p, pdot) <= 0
// Flow (associative), p the equivalent plastic strain:
//     d eps_p = sqrt(3/2) dp n,   n = xi / |xi|
// Armstrong-Frederick back stress:  dX = 2/3 C_k d eps_p - gamma_k X dp
//
// Projection onto the yield surface (backward Euler over a step). With
// s_tr = 2 G (dev eps_{n+1} - eps_p,n), X_{n+1} = (X_n + 2/3 C_k d eps_p)/(1 + gamma_k dp)
// and xi~ = s_tr - X_n / (1 + gamma_k dp), xi_{n+1} is parallel to xi~ and
// the scalar consistency equation for dp is
//     phi(dp) = sqrt(3/2) |xi~(dp)| - (3 G + C_k/(1 + gamma_k dp)) dp - sigma_y(p_n + dp, dp/dt) = 0,
// solved by a bracketed Newton iteration (phi(0) > 0 > phi(dp_max)).
//
// Consistent tangent. Without dynamic recovery (gamma_k = 0) n = xi_tr/|xi_tr|
// is fixed, and with q_tr = sqrt(3/2)|xi_tr| and h = d sigma_y/d dp + C_k:
//     C = K 1(x)1 + 2G (1 - 3 G dp / q_tr) I_dev + 6 G^2 (dp / q_tr - 1/(3 G + h)) n(x)n
// (de Souza Neto et al. 2008, box 7.4). With gamma_k > 0 the tangent is
// formed by forward differences of the projection (4 extra projections at a
// plastic point): consistent to round-off, quadratic Newton convergence kept.
//
// Johnson-Cook is regularised where it is not smooth, because Newton's
// method (global and local) stalls on an infinite slope: B p^n (n < 1) is
// replaced by its chord below p_reg = 1e-4 (at most 0.3 B p_reg^n lower,
// 3 MPa for Al 2024), and ln(pdot/pdot0), cut at 0 in the original, by
// ln(1 + pdot/pdot0) (the same at impact rates, 1e3-1e5 /s; pdot = dp/dt).
// Temperature is ignored: at
// impact times of microseconds the heat stays where it is made, and the
// thermal softening term is left out (said in docs/theory_impact.md).
#include <deal.II/base/symmetric_tensor.h>

#include "impact_fe/impact_parameters.h"

namespace usp::impact_fe
{
  using Tensor2 = dealii::SymmetricTensor<2, 3>;
  using Tensor4 = dealii::SymmetricTensor<4, 3>;

  /// History of one quadrature point, updated only on accepted steps.
  struct PlasticState
  {
    Tensor2 plastic_strain;
    Tensor2 back_stress;
    double equivalent_plastic_strain = 0;
  };

  class J2Plasticity
  {
  public:
    explicit J2Plasticity(const TargetMaterial &material);

    /// sigma_y(p, pdot).
    double flow_stress(double p, double p_rate) const;

    /// Stress at total strain EPS from the state OLD over a step DT; the
    /// state at the end goes to NOW; the consistent tangent to TANGENT if
    /// not null. Returns the stress.
    Tensor2 project_to_yield_surface(const Tensor2 &eps,
                                     const PlasticState &old,
                                     double dt,
                                     PlasticState &now,
                                     Tensor4 *tangent) const;

    Tensor4 elastic_tangent() const
    {
      return C_el;
    }
    double shear_modulus() const
    {
      return G;
    }
    double bulk_modulus() const
    {
      return K;
    }

  private:
    TargetMaterial m;
    double G, K;
    Tensor4 C_el, I_dev;
    static constexpr double jc_p_reg = 1e-4;
    double jc_hardening(double p) const; // B p^n, regularised
    /// d sigma_y / d dp at p_n + dp (rate term included).
    double flow_stress_slope(double p_old, double dp, double dt) const;
    Tensor2
      return_map(const Tensor2 &eps, const PlasticState &old, double dt, PlasticState &now, double &dp) const;
  };
} // namespace usp::impact_fe
