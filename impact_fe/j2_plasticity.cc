#include "impact_fe/j2_plasticity.h"

#include <cmath>
#include <limits>

#include "common/errors.h"

namespace usp::impact_fe
{
  using dealii::deviator;
  using dealii::outer_product;
  using dealii::trace;
  using dealii::unit_symmetric_tensor;

  namespace
  {
    const double sqrt32 = std::sqrt(1.5);
  }

  J2Plasticity::J2Plasticity(const TargetMaterial &material)
      : m(material)
      , G(material.shear_modulus())
      , K(material.bulk_modulus())
  {
    I_dev = dealii::deviator_tensor<3>();
    C_el  = K * outer_product(unit_symmetric_tensor<3>(), unit_symmetric_tensor<3>()) + 2 * G * I_dev;
  }

  double J2Plasticity::jc_hardening(double p) const
  {
    p = std::max(p, 0.0);
    return p >= jc_p_reg ? m.jc_B_Pa * std::pow(p, m.jc_n)
                         : m.jc_B_Pa * std::pow(jc_p_reg, m.jc_n) * p / jc_p_reg;
  }

  double J2Plasticity::flow_stress(double p, double p_rate) const
  {
    switch (m.law)
      {
      case HardeningLaw::linear:
        return m.yield_stress_Pa + m.hardening_modulus_Pa * p;
      case HardeningLaw::voce:
      case HardeningLaw::armstrong_frederick:
        return m.yield_stress_Pa + m.voce_saturation_Pa * (1 - std::exp(-m.voce_rate * p)) +
               m.hardening_modulus_Pa * p;
      case HardeningLaw::johnson_cook:
        return (m.jc_A_Pa + jc_hardening(p)) * (1 + m.jc_C * std::log1p(p_rate / m.jc_reference_rate_1_s));
      }
    return m.yield_stress_Pa;
  }

  double J2Plasticity::flow_stress_slope(double p_old, double dp, double dt) const
  {
    const double p = p_old + dp;
    switch (m.law)
      {
      case HardeningLaw::linear:
        return m.hardening_modulus_Pa;
      case HardeningLaw::voce:
      case HardeningLaw::armstrong_frederick:
        return m.voce_saturation_Pa * m.voce_rate * std::exp(-m.voce_rate * p) + m.hardening_modulus_Pa;
        case HardeningLaw::johnson_cook: {
          const double base  = m.jc_A_Pa + jc_hardening(p);
          const double dbase = p >= jc_p_reg ? m.jc_B_Pa * m.jc_n * std::pow(p, m.jc_n - 1)
                                             : m.jc_B_Pa * std::pow(jc_p_reg, m.jc_n - 1);
          if (!(dt > 0))
            return dbase;
          const double ratio = dp / dt / m.jc_reference_rate_1_s;
          return dbase * (1 + m.jc_C * std::log1p(ratio)) +
                 base * m.jc_C / (1 + ratio) / (dt * m.jc_reference_rate_1_s);
        }
      }
    return 0;
  }

  Tensor2 J2Plasticity::return_map(const Tensor2 &eps,
                                   const PlasticState &old,
                                   double dt,
                                   PlasticState &now,
                                   double &dp) const
  {
    const Tensor2 s_tr      = 2 * G * (deviator(eps) - old.plastic_strain);
    const double volumetric = K * trace(eps);
    const Tensor2 &X        = old.back_stress;
    const double p_n        = old.equivalent_plastic_strain;
    const double Ck         = m.law == HardeningLaw::armstrong_frederick ? m.kinematic_modulus_Pa : 0.0;
    const double gk         = m.law == HardeningLaw::armstrong_frederick ? m.dynamic_recovery : 0.0;
    now                     = old;
    dp                      = 0;
    const double f_tr       = sqrt32 * (s_tr - X).norm() - flow_stress(p_n, 0.0);
    if (f_tr <= 0)
      return s_tr + volumetric * unit_symmetric_tensor<3>();

    auto phi = [&](double d, double &dphi) {
      const double c    = 1 + gk * d;
      const Tensor2 xi  = s_tr - X / c;
      const double nxi  = xi.norm();
      const double dnxi = nxi > 0 ? (xi * X) * gk / (c * c * nxi) : 0.0;
      dphi = sqrt32 * dnxi - (3 * G + Ck / c) + Ck * gk * d / (c * c) - flow_stress_slope(p_n, d, dt);
      return sqrt32 * nxi - (3 * G + Ck / c) * d - flow_stress(p_n + d, dt > 0 ? d / dt : 0.0);
    };
    double lo = 0, hi = sqrt32 * ((s_tr).norm() + X.norm()) / (3 * G);
    double d = std::min(f_tr / (3 * G), 0.5 * hi), dphi = 0;
    // Newton inside a shrinking bracket; a step that leaves the bracket or
    // fails to halve the residual is replaced by bisection (p^n of
    // Johnson-Cook has an infinite slope at p = 0, where Newton alone crawls).
    const double tol = 1e-11 * flow_stress(p_n, 0.0);
    double r_prev    = std::numeric_limits<double>::max();
    for (int it = 0;; ++it)
      {
        const double r = phi(d, dphi);
        if (std::abs(r) < tol || hi - lo < 1e-14 * hi)
          break;
        if (it > 300)
          throw SolverError("J2 return mapping: no convergence of the consistency equation");
        (r > 0 ? lo : hi) = d;
        double next       = dphi < 0 ? d - r / dphi : 0.5 * (lo + hi);
        if (!(next > lo && next < hi) || std::abs(r) > 0.5 * r_prev)
          next = 0.5 * (lo + hi);
        r_prev = std::abs(r);
        d      = next;
      }
    dp                            = d;
    const double c                = 1 + gk * d;
    const Tensor2 xi_t            = s_tr - X / c;
    const Tensor2 n               = xi_t / xi_t.norm();
    const Tensor2 deps_p          = sqrt32 * d * n;
    now.plastic_strain            = old.plastic_strain + deps_p;
    now.back_stress               = (X + (2.0 / 3.0) * Ck * deps_p) / c;
    now.equivalent_plastic_strain = p_n + d;
    return s_tr - 2 * G * deps_p + volumetric * unit_symmetric_tensor<3>();
  }

  Tensor2 J2Plasticity::project_to_yield_surface(const Tensor2 &eps,
                                                 const PlasticState &old,
                                                 double dt,
                                                 PlasticState &now,
                                                 Tensor4 *tangent) const
  {
    double dp           = 0;
    const Tensor2 sigma = return_map(eps, old, dt, now, dp);
    if (!tangent)
      return sigma;
    if (dp <= 0)
      {
        *tangent = C_el;
        return sigma;
      }
    const double gk = m.law == HardeningLaw::armstrong_frederick ? m.dynamic_recovery : 0.0;
    if (gk == 0)
      {
        const double Ck     = m.law == HardeningLaw::armstrong_frederick ? m.kinematic_modulus_Pa : 0.0;
        const Tensor2 xi_tr = 2 * G * (deviator(eps) - old.plastic_strain) - old.back_stress;
        const double q_tr   = sqrt32 * xi_tr.norm();
        const Tensor2 n     = xi_tr / xi_tr.norm();
        const double h      = flow_stress_slope(old.equivalent_plastic_strain, dp, dt) + Ck;
        *tangent            = K * outer_product(unit_symmetric_tensor<3>(), unit_symmetric_tensor<3>()) +
                   2 * G * (1 - 3 * G * dp / q_tr) * I_dev +
                   6 * G * G * (dp / q_tr - 1 / (3 * G + h)) * outer_product(n, n);
        return sigma;
      }
    // Forward differences over the four axisymmetric strain components.
    *tangent                      = C_el;
    const unsigned int comp[4][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}};
    const double h                = 1e-8 * std::max(1e-3, eps.norm());
    for (const auto &kl : comp)
      {
        Tensor2 e = eps;
        e[kl[0]][kl[1]] += h;
        PlasticState tmp;
        double dp2;
        const Tensor2 ds = (return_map(e, old, dt, tmp, dp2) - sigma) / h;
        // A shear perturbation of h moves both eps_kl and eps_lk.
        const double factor = kl[0] == kl[1] ? 1.0 : 0.5;
        for (unsigned int i = 0; i < 3; ++i)
          for (unsigned int j = i; j < 3; ++j)
            (*tangent)[i][j][kl[0]][kl[1]] = factor * ds[i][j];
      }
    return sigma;
  }
} // namespace usp::impact_fe
