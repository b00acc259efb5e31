// Unit tests of the impact model's pieces: the J2 return mapping and its
// consistent tangent, the parameters and their checks, the estimates.
#include <cmath>
#include <gtest/gtest.h>

#include "common/errors.h"
#include "common/parameters.h"
#include "common/run_folder.h"
#include "impact_fe/impact_model.h"
#include "impact_fe/impact_parameters.h"
#include "impact_fe/j2_plasticity.h"

using namespace usp::impact_fe;

namespace
{
  TargetMaterial custom(HardeningLaw law)
  {
    TargetMaterial m;
    m.name                 = "custom";
    m.law                  = law;
    m.yield_stress_Pa      = 300e6;
    m.hardening_modulus_Pa = 1e9;
    m.voce_saturation_Pa   = 150e6;
    m.voce_rate            = 20;
    m.kinematic_modulus_Pa = 20e9;
    m.dynamic_recovery     = law == HardeningLaw::armstrong_frederick ? 100 : 0;
    return m;
  }

  // An axisymmetric strain state well beyond first yield.
  Tensor2 strain(double s)
  {
    Tensor2 e;
    e[0][0] = -0.004 * s;
    e[1][1] = 0.009 * s;
    e[2][2] = -0.002 * s;
    e[0][1] = 0.003 * s;
    return e;
  }

  double von_mises(const Tensor2 &t)
  {
    return std::sqrt(1.5) * dealii::deviator(t).norm();
  }

  ImpactParameters parameters(const std::vector<std::string> &sets)
  {
    dealii::ParameterHandler prm;
    declare_impact_parameters(prm);
    for (const auto &s : sets)
      usp::set_parameter(prm, s);
    return parse_impact_parameters(prm);
  }
} // namespace

class HardeningLaws : public ::testing::TestWithParam<HardeningLaw>
{
};

TEST_P(HardeningLaws, ReturnLandsOnTheYieldSurface)
{
  const TargetMaterial m = custom(GetParam());
  const J2Plasticity law(m);
  PlasticState old, now;
  const double dt     = 1e-6;
  const Tensor2 sigma = law.project_to_yield_surface(strain(1), old, dt, now, nullptr);
  ASSERT_GT(now.equivalent_plastic_strain, 0);
  const double p = now.equivalent_plastic_strain;
  const double f =
    std::sqrt(1.5) * (dealii::deviator(sigma) - now.back_stress).norm() - law.flow_stress(p, p / dt);
  EXPECT_LT(std::abs(f), 1e-6 * m.yield_stress_Pa);
  // plastic flow is isochoric
  EXPECT_LT(std::abs(dealii::trace(now.plastic_strain)), 1e-14);
}

TEST_P(HardeningLaws, TangentIsConsistent)
{
  const TargetMaterial m = custom(GetParam());
  const J2Plasticity law(m);
  PlasticState old, now, tmp;
  // from a state with history, so that the back stress and p matter
  law.project_to_yield_surface(strain(0.7), PlasticState(), 1e-6, old, nullptr);
  Tensor4 C;
  const Tensor2 eps   = strain(1.0);
  const Tensor2 sigma = law.project_to_yield_surface(eps, old, 1e-6, now, &C);
  ASSERT_GT(now.equivalent_plastic_strain, old.equivalent_plastic_strain);
  const unsigned int comp[4][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}};
  const double h                = 1e-7;
  for (const auto &kl : comp)
    {
      Tensor2 d;
      d[kl[0]][kl[1]]  = h;
      const Tensor2 fd = (law.project_to_yield_surface(eps + d, old, 1e-6, tmp, nullptr) -
                          law.project_to_yield_surface(eps - d, old, 1e-6, tmp, nullptr)) /
                         (2 * h);
      const Tensor2 an = C * d / h;
      EXPECT_LT((fd - an).norm(), 2e-5 * law.shear_modulus()) << "component " << kl[0] << kl[1];
    }
  (void)sigma;
}

INSTANTIATE_TEST_SUITE_P(Impact,
                         HardeningLaws,
                         ::testing::Values(HardeningLaw::linear,
                                           HardeningLaw::voce,
                                           HardeningLaw::johnson_cook,
                                           HardeningLaw::armstrong_frederick),
                         [](const ::testing::TestParamInfo<HardeningLaw> &info) {
                           std::string name = to_string(info.param);
                           for (char &c : name)
                             if (c == '-')
                               c = '_';
                           return name;
                         });

TEST(ImpactPlasticity, ElasticBelowYieldAndRateHardening)
{
  TargetMaterial m = custom(HardeningLaw::johnson_cook);
  const J2Plasticity law(m);
  PlasticState now;
  const Tensor2 small = strain(0.01);
  const Tensor2 s     = law.project_to_yield_surface(small, PlasticState(), 1e-6, now, nullptr);
  EXPECT_EQ(now.equivalent_plastic_strain, 0);
  EXPECT_NEAR(von_mises(s), von_mises(law.elastic_tangent() * small), 1e-6);
  // Johnson-Cook: a faster step gives a higher flow stress (C ln(pdot))
  PlasticState fast, slow;
  const double sf = von_mises(law.project_to_yield_surface(strain(1), PlasticState(), 1e-7, fast, nullptr));
  const double ss = von_mises(law.project_to_yield_surface(strain(1), PlasticState(), 1e2, slow, nullptr));
  EXPECT_GT(sf, ss);
  EXPECT_NEAR(law.flow_stress(0, 0), m.jc_A_Pa, 1e-6);
  EXPECT_NEAR(law.flow_stress(0.1, 1e4),
              (m.jc_A_Pa + m.jc_B_Pa * std::pow(0.1, m.jc_n)) * (1 + m.jc_C * std::log1p(1e4)),
              1e-3);
}

TEST(ImpactParameters, DefaultsAndMaterialLibrary)
{
  const ImpactParameters p = parameters({});
  EXPECT_EQ(p.target.name, "Al2024-T351");
  EXPECT_EQ(p.target.law, HardeningLaw::johnson_cook);
  EXPECT_DOUBLE_EQ(p.target.jc_A_Pa, 265e6);
  EXPECT_DOUBLE_EQ(p.impact_velocity_m_s, 3.0);
  EXPECT_TRUE(p.rigid);
  for (const auto &name : material_names())
    EXPECT_NO_THROW(parameters({"Target material/Material=" + name}));
  const ImpactParameters ti = parameters({"Target material/Material=Ti6Al4V"});
  EXPECT_DOUBLE_EQ(ti.target.youngs_modulus_Pa, 113.8e9);
  const ImpactParameters sweep = parameters({"Velocities=1, 2.5,4"});
  ASSERT_EQ(sweep.velocities_m_s.size(), 3u);
  EXPECT_DOUBLE_EQ(sweep.velocities_m_s[1], 2.5);
}

TEST(ImpactParameters, BadInputIsAnInputError)
{
  EXPECT_THROW(parameters({"Impact velocity=0"}), usp::InputError);
  EXPECT_THROW(parameters({"Impact velocity=-1"}), usp::InputError);
  EXPECT_THROW(parameters({"Velocities=1, 0, 3"}), usp::InputError);
  EXPECT_THROW(parameters({"Velocities=1, x"}), usp::InputError);
  EXPECT_THROW(parameters({"Target material/Material=Unobtainium"}), usp::InputError);
  // a built-in material carries Johnson-Cook constants only
  EXPECT_THROW(parameters({"Target material/Hardening law=linear"}), usp::InputError);
  // the target must hold the fine zone twice over
  EXPECT_THROW(parameters({"Mesh/Target size=5", "Mesh/Fine zone depth=3"}), usp::InputError);
  EXPECT_THROW(parameters({"Mesh/Target size=2"}), usp::InputError);
  // contact radius beyond small strain
  EXPECT_THROW(parameters({"Impact velocity=500"}), usp::InputError);
  // the elastic shot with the dynamic target is not implemented: said, not ignored
  EXPECT_NO_THROW(parameters({"Shot/Rigid=false"}));
  EXPECT_THROW(parameters({"Shot/Rigid=false", "Time stepping/Target inertia=true"}), usp::InputError);
  // adaptive steps: the bounds must be ordered
  EXPECT_THROW(parameters({"Time stepping/Minimum steps per contact time=50",
                           "Time stepping/Maximum steps per contact time=20"}),
               usp::InputError);
  try
    {
      parameters({"Impact velocity=-2"});
    }
  catch (const usp::InputError &e)
    {
      EXPECT_NE(std::string(e.what()).find("Impact velocity"), std::string::npos) << e.what();
    }
  const ImpactParameters p = parameters({});
  EXPECT_THROW(simulate_impact(p, 0.0), usp::InputError);
}

TEST(ImpactEstimates, HertzAndJohnson)
{
  const ImpactParameters p = parameters({});
  const HertzImpact h      = hertz_impact(p, 3.0);
  // 3 mm steel on Al 2024 at 3 m/s, by hand: delta = (15 m v^2 / (16 E* sqrt(R)))^(2/5)
  EXPECT_NEAR(h.max_penetration_m, 9.697e-6, 0.01e-6);
  EXPECT_NEAR(h.peak_force_N, 127.9, 0.1);
  EXPECT_NEAR(h.contact_time_s, 9.514e-6, 0.01e-6);
  // energy: int F d delta = 2/5 F delta = 1/2 m v^2
  EXPECT_NEAR(0.4 * h.peak_force_N * h.max_penetration_m, 0.5 * p.shot_mass() * 9, 1e-9);
  EXPECT_NEAR(johnson_yield_velocity(parameters({})), 0.00981, 0.0001);
  ImpactParameters elastic = p;
  elastic.rigid            = false;
  EXPECT_LT(elastic.effective_modulus(), p.effective_modulus());
}

TEST(ImpactInputs, MaterialFilesMatchTheBuiltInTable)
{
  for (const auto &name : material_names())
    {
      dealii::ParameterHandler prm;
      declare_impact_parameters(prm);
      const std::string file = std::string(USP_SOURCE_DIR) + "/inputs/materials/" + name + ".prm";
      usp::parse_parameters(prm, usp::read_file(file), file);
      const TargetMaterial m = parse_impact_parameters(prm).target, b = builtin_material(name);
      EXPECT_EQ(m.law, b.law) << name;
      EXPECT_DOUBLE_EQ(m.youngs_modulus_Pa, b.youngs_modulus_Pa) << name;
      EXPECT_DOUBLE_EQ(m.poisson_ratio, b.poisson_ratio) << name;
      EXPECT_DOUBLE_EQ(m.density_kg_m3, b.density_kg_m3) << name;
      EXPECT_DOUBLE_EQ(m.jc_A_Pa, b.jc_A_Pa) << name;
      EXPECT_DOUBLE_EQ(m.jc_B_Pa, b.jc_B_Pa) << name;
      EXPECT_DOUBLE_EQ(m.jc_n, b.jc_n) << name;
      EXPECT_DOUBLE_EQ(m.jc_C, b.jc_C) << name;
    }
  for (const char *scene : {"default", "sweep", "elastic_limit", "regression"})
    {
      dealii::ParameterHandler prm;
      declare_impact_parameters(prm);
      const std::string file = std::string(USP_SOURCE_DIR) + "/inputs/impact/" + scene + ".prm";
      EXPECT_NO_THROW(usp::parse_parameters(prm, usp::read_file(file), file); parse_impact_parameters(prm))
        << file;
    }
}

TEST(ImpactPlasticity, JohnsonCookTangentNearFirstYield)
{
  // where p^n and the rate term are steepest: from the virgin state, at
  // strains just above yield and impact-like steps
  const TargetMaterial m = builtin_material("Al2024-T351");
  const J2Plasticity law(m);
  for (double s : {0.4, 0.42, 0.45, 0.5, 0.7})
    for (double dt : {4e-7, 1e-6})
      {
        PlasticState now, tmp;
        Tensor4 C;
        const Tensor2 eps = strain(s);
        law.project_to_yield_surface(eps, PlasticState(), dt, now, &C);
        EXPECT_GT(now.equivalent_plastic_strain, 0) << s;
        const double h = 1e-9;
        for (unsigned int k = 0; k < 3; ++k)
          {
            Tensor2 d;
            d[k][k]          = h;
            const Tensor2 fd = (law.project_to_yield_surface(eps + d, PlasticState(), dt, tmp, nullptr) -
                                law.project_to_yield_surface(eps - d, PlasticState(), dt, tmp, nullptr)) /
                               (2 * h);
            EXPECT_LT((fd - C * d / h).norm(), 1e-4 * law.shear_modulus())
              << "s " << s << " dt " << dt << " p " << now.equivalent_plastic_strain;
          }
      }
}
