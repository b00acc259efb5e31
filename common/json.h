#pragma once
// A small JSON writer for summary.json and parameters: flat objects of
// numbers, strings, booleans and number arrays, keys in insertion order.
// Doubles are written with 17 significant digits (round trip); NaN and
// infinities become null.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace usp
{
  class JsonObject
  {
  public:
    JsonObject &add(const std::string &key, double value);
    JsonObject &add(const std::string &key, long long value);
    JsonObject &add(const std::string &key, int value)
    {
      return add(key, static_cast<long long>(value));
    }
    JsonObject &add(const std::string &key, long value)
    {
      return add(key, static_cast<long long>(value));
    }
    JsonObject &add(const std::string &key, unsigned value)
    {
      return add(key, static_cast<long long>(value));
    }
    JsonObject &add(const std::string &key, unsigned long value)
    {
      return add(key, static_cast<long long>(value));
    }
    JsonObject &add(const std::string &key, unsigned long long value)
    {
      return add(key, static_cast<long long>(value));
    }
    JsonObject &add(const std::string &key, bool value);
    JsonObject &add(const std::string &key, const std::string &value);
    JsonObject &add(const std::string &key, const char *value)
    {
      return add(key, std::string(value));
    }
    JsonObject &add(const std::string &key, const std::vector<double> &values);
    /// A nested object, written verbatim (must be valid JSON).
    JsonObject &add_raw(const std::string &key, const std::string &json);
    JsonObject &add(const std::string &key, const JsonObject &object)
    {
      return add_raw(key, object.str());
    }

    std::string str(int indent = 2) const;

  private:
    std::vector<std::pair<std::string, std::string>> items;
  };

  std::string json_escape(const std::string &text);
  std::string json_number(double value);
} // namespace usp
