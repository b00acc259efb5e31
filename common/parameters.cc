#include "common/parameters.h"

#include <deal.II/base/exceptions.h>

#include <algorithm>
#include <cctype>
#include <sstream>

#include "common/errors.h"

namespace usp
{
  namespace
  {
    std::string trim(const std::string &s)
    {
      const auto b = s.find_first_not_of(" \t\r\n");
      if (b == std::string::npos)
        return "";
      const auto e = s.find_last_not_of(" \t\r\n");
      return s.substr(b, e - b + 1);
    }

    // deal.II's exception text carries a banner, the source line and the
    // violated condition; the user needs only the "Additional information",
    // on one line.
    std::string essence(const std::exception &e)
    {
      std::string text      = e.what();
      const std::string key = "Additional information:";
      const auto pos        = text.find(key);
      if (pos != std::string::npos)
        text = text.substr(pos + key.size());
      const auto stack = text.find("Stacktrace:");
      if (stack != std::string::npos)
        text = text.substr(0, stack);
      std::string out;
      bool space = false;
      for (const char c : text)
        {
          if (c == '-' && !out.empty() && out.back() == '-')
            continue; // drop banners of dashes
          if (std::isspace(static_cast<unsigned char>(c)))
            space = !out.empty();
          else
            {
              if (space)
                out += ' ';
              out += c;
              space = false;
            }
        }
      // Remove any leftover trailing dash line.
      while (!out.empty() && (out.back() == '-' || out.back() == ' '))
        out.pop_back();
      // deal.II calls a string source "input string": use the real name.
      for (const std::string what : {"of file <input string>", "of file <>", "of file < >"})
        {
          const auto p = out.find(what);
          if (p != std::string::npos)
            out.erase(p, what.size());
        }
      return out;
    }
  } // namespace

  void parse_parameters(dealii::ParameterHandler &prm, const std::string &text, const std::string &source)
  {
    const std::string body = trim(text);
    try
      {
        if (!body.empty() && body.front() == '{')
          {
            std::istringstream in(body);
            prm.parse_input_from_json(in, false);
          }
        else
          prm.parse_input_from_string(text, "", false);
      }
    catch (const std::exception &e)
      {
        throw InputError(source + ": " + essence(e));
      }
  }

  void set_parameter(dealii::ParameterHandler &prm, const std::string &assignment)
  {
    const auto eq = assignment.find('=');
    if (eq == std::string::npos)
      throw InputError("--set '" + assignment + "': expected \"Section/Entry=value\"");
    const std::string path  = trim(assignment.substr(0, eq));
    const std::string value = trim(assignment.substr(eq + 1));

    // Check the subsections exist before entering them: deal.II would
    // silently create nothing and then fail on the entry with a less clear
    // message.
    std::vector<std::string> sections;
    std::string rest = path;
    for (std::size_t slash; (slash = rest.find('/')) != std::string::npos; rest = rest.substr(slash + 1))
      sections.push_back(trim(rest.substr(0, slash)));
    const std::string entry = trim(rest);
    if (!sections.empty() && !prm.subsection_path_exists(sections))
      throw InputError("--set '" + assignment + "': there is no subsection '" +
                       path.substr(0, path.size() - rest.size() - 1) + "'");
    for (const auto &s : sections)
      prm.enter_subsection(s);
    try
      {
        prm.set(entry, value);
      }
    catch (const std::exception &e)
      {
        for (std::size_t i = 0; i < sections.size(); ++i)
          prm.leave_subsection();
        throw InputError("--set '" + assignment + "': " + essence(e));
      }
    for (std::size_t i = 0; i < sections.size(); ++i)
      prm.leave_subsection();
  }

  std::string parameters_as_prm(const dealii::ParameterHandler &prm)
  {
    std::ostringstream s;
    prm.print_parameters(s, dealii::ParameterHandler::ShortPRM);
    return s.str();
  }

  std::string parameters_as_json(const dealii::ParameterHandler &prm)
  {
    std::ostringstream s;
    prm.print_parameters(s, dealii::ParameterHandler::ShortJSON);
    return s.str();
  }

  std::string parameters_documented(const dealii::ParameterHandler &prm, bool json)
  {
    std::ostringstream s;
    prm.print_parameters(s, json ? dealii::ParameterHandler::JSON : dealii::ParameterHandler::PRM);
    return s.str();
  }

  std::vector<double> parse_double_list(const std::string &text, const std::string &entry)
  {
    std::vector<double> values;
    std::stringstream s(text);
    std::string item;
    while (std::getline(s, item, ','))
      {
        item = trim(item);
        if (item.empty())
          continue;
        try
          {
            std::size_t used = 0;
            values.push_back(std::stod(item, &used));
            if (used != item.size())
              throw std::invalid_argument(item);
          }
        catch (const std::exception &)
          {
            throw InputError("entry '" + entry + "': '" + item + "' is not a number");
          }
      }
    return values;
  }
} // namespace usp
