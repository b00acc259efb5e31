// `usp calibrate`: parameters, search, uncertainty, outputs. The equations
// are in calibrate.h and targets.h.
#include "calibration/calibrate.h"

#include <nlopt.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <map>
#include <random>
#include <sstream>

#include "common/errors.h"
#include "common/hdf5_file.h"
#include "common/json.h"
#include "coupling/chamber_stage.h"

namespace usp::calibration
{
  namespace
  {
    using dealii::Patterns::Bool;
    using dealii::Patterns::Double;
    using dealii::Patterns::Integer;
    using dealii::Patterns::Selection;
    using Section = usp::ParameterSection;

    // Asymptotic standard deviation of the two-sample A2 (Scholz and
    // Stephens 1987: variance 2 (pi^2 - 9) / 3 for two samples); the misfit
    // of an impact set in "sigma" is (A2 - 1) / it.
    const double ad_sigma = std::sqrt(2.0 * (M_PI * M_PI - 9.0) / 3.0);

    std::string number(double v, int digits = 6)
    {
      char b[64];
      std::snprintf(b, sizeof b, "%.*g", digits, v);
      return b;
    }

    void say(RunFolder *log, const std::string &line, bool screen = true)
    {
      if (!log)
        return;
      if (screen)
        log->log(line);
      else
        log->log_file_only(line);
    }

    // Restores the free entries to the scene's text on every exit.
    struct RestoreEntries
    {
      RestoreEntries(dealii::ParameterHandler &prm, const std::vector<FreeParameter> &parameters)
          : prm(prm)
      {
        for (const auto &p : parameters)
          for (const auto &path : p.entries)
            saved.emplace_back(path, get_entry(prm, path));
      }
      ~RestoreEntries()
      {
        for (const auto &[path, value] : saved)
          try
            {
              set_parameter(prm, path + "=" + value);
            }
          catch (...)
            {
            }
      }
      dealii::ParameterHandler &prm;
      std::vector<std::pair<std::string, std::string>> saved;
    };

    // ---------------------------------------------------------------------
    // Locally weighted quadratic fit in unit coordinates:
    //   J(c + x) ~ a + g.x + x.H x / 2,  weights exp(-|u_j - c|^2 / (2 h^2)).
    struct QuadraticFit
    {
      bool ok = false;
      Eigen::VectorXd minimum; // unit coordinates
      double value = 0;
      Eigen::MatrixXd hessian;
    };

    QuadraticFit fit_once(const std::vector<Eigen::VectorXd> &u,
                          const std::vector<double> &f,
                          const Eigen::VectorXd &centre,
                          double h)
    {
      const int d     = static_cast<int>(centre.size());
      const int ncoef = 1 + d + d * (d + 1) / 2;
      QuadraticFit fit;
      for (int widen = 0; widen < 6; ++widen, h *= 1.5)
        {
          std::vector<int> rows;
          std::vector<double> w;
          for (std::size_t j = 0; j < u.size(); ++j)
            {
              const double wj = std::exp(-(u[j] - centre).squaredNorm() / (2 * h * h));
              if (wj > 1e-4)
                {
                  rows.push_back(static_cast<int>(j));
                  w.push_back(wj);
                }
            }
          if (static_cast<int>(rows.size()) < ncoef + 1)
            continue;
          Eigen::MatrixXd A(rows.size(), ncoef);
          Eigen::VectorXd b(rows.size());
          for (std::size_t r = 0; r < rows.size(); ++r)
            {
              const Eigen::VectorXd x = u[rows[r]] - centre;
              const double s          = std::sqrt(w[r]);
              int c                   = 0;
              A(r, c++)               = s;
              for (int i = 0; i < d; ++i)
                A(r, c++) = s * x[i];
              for (int i = 0; i < d; ++i)
                for (int k = i; k < d; ++k)
                  A(r, c++) = s * (i == k ? 0.5 * x[i] * x[i] : x[i] * x[k]);
              b[r] = s * f[rows[r]];
            }
          Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
          if (qr.rank() < ncoef)
            continue;
          const Eigen::VectorXd coef = qr.solve(b);
          Eigen::VectorXd g(d);
          Eigen::MatrixXd H(d, d);
          int c = 1 + d;
          for (int i = 0; i < d; ++i)
            g[i] = coef[1 + i];
          for (int i = 0; i < d; ++i)
            for (int k = i; k < d; ++k)
              H(i, k) = H(k, i) = coef[c++];
          fit.hessian = H;
          Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(H);
          if (eig.eigenvalues().minCoeff() <= 0)
            return fit; // not a minimum: ok = false, the Hessian for the report
          Eigen::VectorXd step = -H.ldlt().solve(g);
          // No extrapolation beyond the fitted neighbourhood.
          if (step.norm() > 2 * h)
            step *= 2 * h / step.norm();
          fit.minimum = (centre + step).cwiseMax(0.0).cwiseMin(1.0);
          const Eigen::VectorXd x = fit.minimum - centre;
          fit.value               = coef[0] + g.dot(x) + 0.5 * x.dot(H * x);
          fit.ok                  = true;
          return fit;
        }
      return fit;
    }

    /// Minimum of J over the evaluated points: centred on the best point,
    /// then twice on the fit's minimum. Falls back to the best point.
    QuadraticFit fit_minimum(const std::vector<Eigen::VectorXd> &all_u, const std::vector<double> &all_f, double h)
    {
      // Only the points near the bottom of J: J spans decades over the
      // bounds, and a far point of small weight but huge J would dominate.
      // Kept: J <= J_min + max(9, J_min), at least the 2 + ncoef lowest.
      const double f_min = *std::min_element(all_f.begin(), all_f.end());
      std::vector<std::size_t> order(all_f.size());
      for (std::size_t j = 0; j < order.size(); ++j)
        order[j] = j;
      std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return all_f[a] < all_f[b]; });
      const std::size_t d = all_u.front().size(), keep_min = 3 + d + d * (d + 1) / 2;
      std::vector<Eigen::VectorXd> u;
      std::vector<double> f;
      for (std::size_t j : order)
        if (u.size() < keep_min || all_f[j] <= f_min + std::max(9.0, f_min))
          {
            u.push_back(all_u[j]);
            f.push_back(all_f[j]);
          }
      const std::size_t best = 0;
      QuadraticFit fit;
      Eigen::VectorXd centre = u[best];
      for (int pass = 0; pass < 3; ++pass)
        {
          QuadraticFit next = fit_once(u, f, centre, h);
          if (!next.ok)
            {
              if (pass == 0)
                {
                  fit         = next;
                  fit.minimum = u[best];
                  fit.value   = f[best];
                }
              break;
            }
          fit    = next;
          centre = fit.minimum;
        }
      return fit;
    }

    // ---------------------------------------------------------------------
    class Calibrator
    {
    public:
      Calibrator(dealii::ParameterHandler &prm, const CalibrationSettings &s, std::uint64_t seed, RunFolder *log)
          : prm(prm)
          , s(s)
          , seed(seed)
          , log(log)
      {}

      std::vector<Evaluation> evaluations;
      std::size_t runs = 0, failed = 0;

      /// Evaluates the points (unit coordinates), all replicas at once.
      std::vector<double> evaluate(const std::vector<std::vector<double>> &points, const std::string &stage)
      {
        std::vector<dynamics::ChamberParameters> jobs;
        std::vector<Evaluation> batch(points.size());
        std::vector<int> first_job(points.size(), -1);
        for (std::size_t i = 0; i < points.size(); ++i)
          {
            Evaluation &e = batch[i];
            e.unit        = points[i];
            e.stage       = stage;
            for (std::size_t k = 0; k < s.parameters.size(); ++k)
              e.values.push_back(s.parameters[k].from_unit(points[i][k]));
            try
              {
                apply_free_parameters(prm, s.parameters, e.values);
                dynamics::ChamberParameters p = coupling::parse_chamber_parameters(prm);
                p.make_plots                  = false;
                first_job[i]                  = static_cast<int>(jobs.size());
                for (unsigned r = 0; r < s.replicas; ++r)
                  {
                    p.seed = seed + r; // common random numbers
                    jobs.push_back(p);
                  }
              }
            catch (const InputError &err)
              {
                e.ok      = false;
                e.failure = err.what();
              }
          }
        const auto results = run_batch(jobs, s.targets, s.threads);
        runs += results.size();
        std::vector<double> objective;
        for (std::size_t i = 0; i < points.size(); ++i)
          {
            Evaluation &e = batch[i];
            if (first_job[i] >= 0)
              for (unsigned r = 0; r < s.replicas; ++r)
                {
                  const ReplicaRun &run = results[first_job[i] + r];
                  e.wall                = std::max(e.wall, run.wall_seconds);
                  if (!run.ok)
                    {
                      ++failed;
                      e.ok = false;
                      if (e.failure.empty())
                        e.failure = "replica " + std::to_string(r) + " (seed " + std::to_string(seed + r) +
                                    "): " + run.failure;
                    }
                  e.replicas.push_back(run.values);
                }
            if (e.ok)
              {
                e.terms   = objective_terms(s.targets, e.replicas, all_replicas(), values(), measured());
                e.figures = simulated_figures(s.targets, e.replicas);
                e.objective = 0;
                for (double t : e.terms)
                  e.objective += t;
              }
            else
              e.objective = failure_penalty;
            std::string line = "calibrate: " + std::to_string(evaluations.size() + 1) + " [" + stage + "]";
            for (std::size_t k = 0; k < s.parameters.size(); ++k)
              line += " " + s.parameters[k].name + " = " + number(e.values[k]);
            if (e.ok)
              {
                line += " -> J = " + number(e.objective, 5) + " (";
                for (std::size_t k = 0; k < e.terms.size(); ++k)
                  line += (k ? " " : "") + number(e.terms[k], 3);
                line += ")";
              }
            else
              line += " -> failed: " + e.failure;
            line += ", " + number(e.wall, 3) + " s";
            say(log, line);
            objective.push_back(e.objective);
            evaluations.push_back(std::move(e));
          }
        return objective;
      }

      std::vector<unsigned> all_replicas() const
      {
        std::vector<unsigned> r(s.replicas);
        for (unsigned k = 0; k < s.replicas; ++k)
          r[k] = k;
        return r;
      }
      std::vector<double> values() const
      {
        std::vector<double> v;
        for (const auto &t : s.targets)
          v.push_back(t.value);
        return v;
      }
      std::vector<std::vector<double>> measured() const
      {
        std::vector<std::vector<double>> v;
        for (const auto &t : s.targets)
          v.push_back(t.measured);
        return v;
      }

      static constexpr double failure_penalty = 1e9;
      dealii::ParameterHandler &prm;
      const CalibrationSettings &s;
      std::uint64_t seed;
      RunFolder *log;
      std::exception_ptr error;
    };

    double nlopt_objective(unsigned n, const double *x, double *, void *data)
    {
      auto *c = static_cast<Calibrator *>(data);
      try
        {
          return c->evaluate({std::vector<double>(x, x + n)}, "optimiser")[0];
        }
      catch (...)
        {
          c->error = std::current_exception();
          return Calibrator::failure_penalty;
        }
    }

    nlopt_algorithm algorithm(const std::string &name)
    {
      return name == "cobyla" ? NLOPT_LN_COBYLA
             : name == "bobyqa" ? NLOPT_LN_BOBYQA
             : name == "neldermead" ? NLOPT_LN_NELDERMEAD
                                   : NLOPT_LN_SBPLX;
    }
  } // namespace

  // -------------------------------------------------------------------------
  CalibrationResult
    calibrate(dealii::ParameterHandler &prm, const CalibrationSettings &s, std::uint64_t seed, RunFolder *log)
  {
    const auto start = std::chrono::steady_clock::now();
    RestoreEntries restore(prm, s.parameters);
    const std::size_t d = s.parameters.size();
    Calibrator c(prm, s, seed, log);
    CalibrationResult res;
    res.seed = seed;
    {
      std::string line = "calibrate: " + std::to_string(d) + " free parameter(s), " +
                         std::to_string(s.targets.size()) + " target(s), " + std::to_string(s.replicas) +
                         " replicas per point (seeds " + std::to_string(seed) + " to " +
                         std::to_string(seed + s.replicas - 1) + ", the same at every point), optimiser " +
                         s.optimiser;
      say(log, line);
    }

    // 1. Pre-scan.
    std::vector<std::vector<double>> scan;
    const unsigned P = std::max(2u, s.scan_points);
    if (d <= 2)
      {
        const std::size_t n = d == 1 ? P : P * P;
        for (std::size_t i = 0; i < n; ++i)
          {
            std::vector<double> u(d);
            u[0] = static_cast<double>(i % P) / (P - 1);
            if (d == 2)
              u[1] = static_cast<double>(i / P) / (P - 1);
            scan.push_back(u);
          }
      }
    else
      {
        // Latin hypercube: P d strata per axis, one point in each.
        const std::size_t n = P * d;
        std::mt19937_64 rng(seed + 424242);
        scan.assign(n, std::vector<double>(d));
        for (std::size_t k = 0; k < d; ++k)
          {
            std::vector<std::size_t> perm(n);
            for (std::size_t i = 0; i < n; ++i)
              perm[i] = i;
            for (std::size_t i = n; i > 1; --i)
              std::swap(perm[i - 1], perm[rng() % i]);
            for (std::size_t i = 0; i < n; ++i)
              scan[i][k] = (perm[i] + dynamics::uniform01(rng)) / n;
          }
      }
    const auto scan_f = c.evaluate(scan, "scan");
    std::size_t best  = std::min_element(scan_f.begin(), scan_f.end()) - scan_f.begin();
    if (!c.evaluations[best].ok)
      throw SolverError("calibrate: every point of the pre-scan failed; the first: " + c.evaluations[0].failure);

    // 2. NLopt from the best scan point.
    std::vector<double> x = scan[best];
    if (s.optimiser != "none" && s.max_evaluations > 0)
      {
        nlopt_opt opt = nlopt_create(algorithm(s.optimiser), static_cast<unsigned>(d));
        nlopt_set_lower_bounds1(opt, 0.0);
        nlopt_set_upper_bounds1(opt, 1.0);
        nlopt_set_min_objective(opt, nlopt_objective, &c);
        nlopt_set_xtol_abs1(opt, s.tolerance);
        nlopt_set_maxeval(opt, static_cast<int>(s.max_evaluations));
        nlopt_set_initial_step1(opt, 0.5 / (d <= 2 ? P - 1 : P * d));
        double minf            = 0;
        const nlopt_result r   = nlopt_optimize(opt, x.data(), &minf);
        res.optimiser_message = std::string("NLopt ") + nlopt_algorithm_name(algorithm(s.optimiser)) + ": result " +
                                std::to_string(static_cast<int>(r)) +
                                (r == NLOPT_MAXEVAL_REACHED ? " (evaluation limit)"
                                 : r > 0                    ? " (converged)"
                                                            : " (failure)");
        nlopt_destroy(opt);
        if (c.error)
          std::rethrow_exception(c.error);
        say(log, "calibrate: " + res.optimiser_message);
      }
    {
      std::size_t b = 0;
      for (std::size_t j = 0; j < c.evaluations.size(); ++j)
        if (c.evaluations[j].objective < c.evaluations[b].objective)
          b = j;
      res.optimiser_best = c.evaluations[b].values;
      x                  = c.evaluations[b].unit;
    }

    // 3. Axial points for the curvature.
    std::vector<std::vector<double>> design;
    for (std::size_t k = 0; k < d; ++k)
      for (double sign : {-1.0, 1.0})
        {
          std::vector<double> u = x;
          u[k] += sign * s.design_step;
          if (u[k] < 0 || u[k] > 1)
            u[k] = x[k] - 2 * sign * s.design_step;
          u[k] = std::clamp(u[k], 0.0, 1.0);
          design.push_back(u);
        }
    c.evaluate(design, "design");

    // The fit on every good point.
    auto fit_of = [&](const std::vector<double> &objective) {
      std::vector<Eigen::VectorXd> u;
      std::vector<double> f;
      for (std::size_t j = 0; j < c.evaluations.size(); ++j)
        if (c.evaluations[j].ok)
          {
            u.push_back(Eigen::Map<const Eigen::VectorXd>(c.evaluations[j].unit.data(), d));
            f.push_back(objective[j]);
          }
      return fit_minimum(u, f, s.bandwidth);
    };
    std::vector<double> nominal;
    for (const auto &e : c.evaluations)
      nominal.push_back(e.objective);
    const QuadraticFit fit = fit_of(nominal);
    res.fitted_objective   = fit.value;
    res.best_unit.assign(fit.minimum.data(), fit.minimum.data() + d);

    // 4. The chamber at the best fit.
    c.evaluate({res.best_unit}, "best");
    const Evaluation &at_best = c.evaluations.back();
    res.best                  = at_best.values;
    res.objective             = at_best.objective;
    if (!at_best.ok)
      throw SolverError("calibrate: the chamber failed at the best fit: " + at_best.failure);
    res.terms   = at_best.terms;
    res.figures = at_best.figures;
    for (std::size_t k = 0; k < s.targets.size(); ++k)
      {
        const Target &t = s.targets[k];
        double m        = 0;
        if (t.quantity == Quantity::impact_set)
          m = (res.terms[k] - 1.0) / ad_sigma;
        else
          {
            m = (res.figures[k] - t.value) / t.sigma;
            if (t.bound == Bound::lower_bound)
              m = std::min(0.0, m);
            if (t.bound == Bound::upper_bound)
              m = std::max(0.0, m);
          }
        res.misfit_sigma.push_back(m);
        res.met.push_back(std::abs(m) <= s.misfit_tolerance || (t.quantity == Quantity::impact_set && m < 0));
      }

    // 5. Bootstrap.
    std::mt19937_64 rng(seed + 777);
    Eigen::MatrixXd boot(s.bootstrap, d);
    for (unsigned b = 0; b < s.bootstrap; ++b)
      {
        std::vector<double> values = c.values();
        auto measured              = c.measured();
        for (std::size_t k = 0; k < s.targets.size(); ++k)
          if (s.targets[k].quantity == Quantity::impact_set)
            {
              const auto &m = s.targets[k].measured;
              for (auto &v : measured[k])
                v = m[rng() % m.size()];
            }
          else
            values[k] += s.targets[k].sigma * dynamics::standard_normal(rng);
        std::vector<unsigned> use(s.replicas);
        for (auto &r : use)
          r = static_cast<unsigned>(rng() % s.replicas);
        std::vector<double> f;
        for (const auto &e : c.evaluations)
          {
            double j = Calibrator::failure_penalty;
            if (e.ok)
              {
                j = 0;
                for (double t : objective_terms(s.targets, e.replicas, use, values, measured))
                  j += t;
              }
            f.push_back(j);
          }
        const QuadraticFit fb = fit_of(f);
        for (std::size_t k = 0; k < d; ++k)
          boot(b, k) = s.parameters[k].from_unit(fb.minimum[k]);
      }
    res.bootstrap_values.assign(s.bootstrap * d, 0.0);
    for (unsigned b = 0; b < s.bootstrap; ++b)
      for (std::size_t k = 0; k < d; ++k)
        res.bootstrap_values[b * d + k] = boot(b, k);
    Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(d, d);
    if (s.bootstrap > 1)
      {
        const Eigen::RowVectorXd mean = boot.colwise().mean();
        const Eigen::MatrixXd centred = boot.rowwise() - mean;
        cov                           = centred.transpose() * centred / (s.bootstrap - 1);
      }
    res.std.resize(d);
    res.correlation.assign(d * d, 0.0);
    for (std::size_t i = 0; i < d; ++i)
      {
        res.std[i] = std::sqrt(cov(i, i));
        for (std::size_t k = 0; k < d; ++k)
          res.correlation[i * d + k] = i == k ? 1.0
                                       : cov(i, i) > 0 && cov(k, k) > 0 ? cov(i, k) / std::sqrt(cov(i, i) * cov(k, k))
                                                                        : 0.0;
      }

    // 6. Curvature: Hessian of the fit in unit coordinates.
    res.hessian.assign(d * d, 0.0);
    res.eigenvalues.assign(d, 0.0);
    res.eigenvectors.assign(d * d, 0.0);
    res.half_widths.assign(d, HUGE_VAL);
    res.flat.assign(d, true);
    res.std_hessian.assign(d, HUGE_VAL);
    if (fit.hessian.size() == static_cast<Eigen::Index>(d * d))
      {
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(fit.hessian);
        for (std::size_t i = 0; i < d; ++i)
          {
            res.eigenvalues[i] = eig.eigenvalues()[i];
            res.half_widths[i] = eig.eigenvalues()[i] > 0 ? std::sqrt(2.0 / eig.eigenvalues()[i]) : HUGE_VAL;
            res.flat[i]        = !(res.half_widths[i] <= 0.5);
            for (std::size_t k = 0; k < d; ++k)
              {
                res.hessian[i * d + k]      = fit.hessian(i, k);
                res.eigenvectors[k * d + i] = eig.eigenvectors()(k, i); // column i: vector i
              }
          }
        if (eig.eigenvalues().minCoeff() > 0)
          {
            const Eigen::MatrixXd cu = 2.0 * fit.hessian.inverse();
            for (std::size_t i = 0; i < d; ++i)
              res.std_hessian[i] = std::abs(s.parameters[i].derivative(res.best_unit[i])) * std::sqrt(cu(i, i));
          }
      }

    res.evaluations  = std::move(c.evaluations);
    res.chamber_runs = c.runs;
    res.failed_runs  = c.failed;
    res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return res;
  }
} // namespace usp::calibration
