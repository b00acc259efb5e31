#include "common/json.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace usp
{
  std::string json_escape(const std::string &text)
  {
    std::string out = "\"";
    for (const char c : text)
      switch (c)
        {
        case '"':
          out += "\\\"";
          break;
        case '\\':
          out += "\\\\";
          break;
        case '\n':
          out += "\\n";
          break;
        case '\t':
          out += "\\t";
          break;
        case '\r':
          out += "\\r";
          break;
        default:
          if (static_cast<unsigned char>(c) < 0x20)
            {
              char buffer[8];
              std::snprintf(buffer, sizeof(buffer), "\\u%04x", c);
              out += buffer;
            }
          else
            out += c;
        }
    return out + "\"";
  }

  std::string json_number(double value)
  {
    if (!std::isfinite(value))
      return "null";
    char buffer[32];
    std::snprintf(buffer, sizeof(buffer), "%.17g", value);
    return buffer;
  }

  JsonObject &JsonObject::add(const std::string &key, double value)
  {
    items.emplace_back(key, json_number(value));
    return *this;
  }

  JsonObject &JsonObject::add(const std::string &key, long long value)
  {
    items.emplace_back(key, std::to_string(value));
    return *this;
  }

  JsonObject &JsonObject::add(const std::string &key, bool value)
  {
    items.emplace_back(key, value ? "true" : "false");
    return *this;
  }

  JsonObject &JsonObject::add(const std::string &key, const std::string &value)
  {
    items.emplace_back(key, json_escape(value));
    return *this;
  }

  JsonObject &JsonObject::add(const std::string &key, const std::vector<double> &values)
  {
    std::string s = "[";
    for (std::size_t i = 0; i < values.size(); ++i)
      s += (i ? ", " : "") + json_number(values[i]);
    items.emplace_back(key, s + "]");
    return *this;
  }

  JsonObject &JsonObject::add_raw(const std::string &key, const std::string &json)
  {
    items.emplace_back(key, json);
    return *this;
  }

  std::string JsonObject::str(int indent) const
  {
    const std::string pad(indent, ' ');
    std::ostringstream s;
    s << "{";
    for (std::size_t i = 0; i < items.size(); ++i)
      {
        // Nested objects keep their own layout; indent their inner lines.
        std::string value = items[i].second;
        for (std::size_t p = value.find('\n'); p != std::string::npos; p = value.find('\n', p + 1))
          value.insert(p + 1, pad);
        s << (i ? "," : "") << "\n" << pad << json_escape(items[i].first) << ": " << value;
      }
    s << (items.empty() ? "}" : "\n}");
    return s.str();
  }
} // namespace usp
