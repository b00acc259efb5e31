#pragma once
// Small helpers shared by the pipeline's node runs (axisymmetric and 3D):
// quantiles of the impact distribution and the node files that let a
// restarted run reuse finished impact model runs.
#include <algorithm>
#include <cmath>
#include <exception>
#include <string>
#include <vector>

#include "common/hdf5_file.h"
#include "common/run_folder.h"

namespace usp::coupling
{
  /// The Q quantile of V (linear between the order statistics); 0 if V is empty.
  inline double quantile(std::vector<double> v, double q)
  {
    if (v.empty())
      return 0;
    std::sort(v.begin(), v.end());
    const double x      = q * (v.size() - 1);
    const std::size_t i = static_cast<std::size_t>(std::floor(x));
    return i + 1 < v.size() ? v[i] + (x - i) * (v[i + 1] - v[i]) : v.back();
  }

  /// Reads the record of a node file written by save_node_record. False if
  /// the file is missing, truncated or was written with another KEY (the
  /// parameters that change the result): the node is then recomputed.
  inline bool load_node_record(const std::string &path, const std::string &key, std::vector<double> &data)
  {
    if (!file_exists(path))
      return false;
    try
      {
        H5Reader r(path);
        if (r.attribute("impact_parameters") != key)
          return false;
        data = r.read("record");
        return true;
      }
    catch (const std::exception &)
      {
        return false;
      }
  }

  inline void save_node_record(const std::string &path,
                               const std::string &key,
                               const std::vector<double> &data,
                               const std::string &units,
                               const std::string &description)
  {
    H5Writer w(path);
    w.set_attribute("impact_parameters", key);
    w.write("record", data, units, description);
    w.close();
  }
} // namespace usp::coupling
