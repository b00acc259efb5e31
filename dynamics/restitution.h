#pragma once
// Normal restitution of one surface as a function of the normal relative
// impact speed V (model.md section 2):
//
//     C(V) = C0                     V <  V0
//     C(V) = C0 (V / V0)^(-1/4)     V >= V0
//
// The -1/4 exponent is Johnson's elastic-plastic regime: above the yield
// onset speed V0 the dissipated share grows because the plastic zone does.
// Alternatively C(V) is a table (V_k, C_k), linearly interpolated and held
// constant beyond its ends, so the impact model can supply the sample's law.
//
// Regularisation against inelastic collapse: below `elastic_below` (a
// relative normal speed, m/s) a contact is elastic, C = 1. With a threshold
// speed u the sequence of bounces of a shot resting on a surface cannot
// accumulate (each bounce lasts at least 2u/g), so the event rate stays
// bounded; the energy involved, u^2/2 per unit mass, is 1e-8 of that of a
// 1 m/s impact for u = 1e-4 m/s.
#include <vector>

namespace usp::dynamics
{
  class RestitutionLaw
  {
  public:
    RestitutionLaw() = default;
    /// The power law; v0 > 0 (use a large v0 for a constant C0).
    RestitutionLaw(double c0, double v0);
    /// The table law; speeds strictly increasing, at least one point.
    static RestitutionLaw table(const std::vector<double> &speeds, const std::vector<double> &values);

    /// C at normal relative speed v >= 0 (without the regularisation).
    double operator()(double v) const;

    double c0() const
    {
      return c_0;
    }
    double v0() const
    {
      return v_0;
    }
    bool is_table() const
    {
      return !table_v.empty();
    }
    const std::vector<double> &table_speeds() const
    {
      return table_v;
    }
    const std::vector<double> &table_values() const
    {
      return table_c;
    }

  private:
    double c_0 = 1.0;
    double v_0 = 1.0;
    std::vector<double> table_v, table_c;
  };
} // namespace usp::dynamics
