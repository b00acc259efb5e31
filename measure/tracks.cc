#include "measure/tracks.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <sstream>

#include "common/errors.h"
#include "common/run_folder.h"

namespace usp::measure
{
  namespace
  {
    std::string trim(const std::string &s)
    {
      const auto a = s.find_first_not_of(" \t\r");
      if (a == std::string::npos)
        return "";
      const auto b = s.find_last_not_of(" \t\r");
      return s.substr(a, b - a + 1);
    }

    std::vector<std::string> split(const std::string &line)
    {
      std::vector<std::string> out;
      std::string field;
      std::istringstream in(line);
      while (std::getline(in, field, ','))
        out.push_back(trim(field));
      if (!line.empty() && line.back() == ',')
        out.push_back("");
      return out;
    }

    std::string lower(std::string s)
    {
      for (char &c : s)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      return s;
    }
  } // namespace

  std::vector<Track>
    parse_tracks_csv(const std::string &text, const std::string &source, const CsvOptions &options)
  {
    std::istringstream in(text);
    std::string raw;
    std::size_t line_no = 0;
    int col_track = -1, col_time = -1, col_frame = -1, col_x = -1, col_y = -1, col_z = -1;
    std::size_t n_columns = 0, header_line = 0;
    std::map<std::int64_t, std::size_t> index; // track id -> position in `tracks`
    std::vector<Track> tracks;
    auto where = [&](std::size_t l) { return source + " line " + std::to_string(l) + ": "; };
    while (std::getline(in, raw))
      {
        ++line_no;
        std::string line = raw.substr(0, raw.find('#'));
        if (trim(line).empty())
          continue;
        const auto fields = split(line);
        if (header_line == 0)
          {
            header_line = line_no;
            n_columns   = fields.size();
            for (std::size_t k = 0; k < fields.size(); ++k)
              {
                const std::string name = lower(fields[k]);
                int *slot              = name == "track"   ? &col_track
                                         : name == "time"  ? &col_time
                                         : name == "frame" ? &col_frame
                                         : name == "x"     ? &col_x
                                         : name == "y"     ? &col_y
                                         : name == "z"     ? &col_z
                                                           : nullptr;
                if (slot)
                  {
                    if (*slot >= 0)
                      throw InputError(where(line_no) + "column '" + name + "' appears twice in the header");
                    *slot = static_cast<int>(k);
                  }
              }
            std::string missing;
            if (col_track < 0)
              missing += " track";
            if (col_time < 0 && col_frame < 0)
              missing += " time (or frame)";
            if (col_x < 0)
              missing += " x";
            if (col_z < 0)
              missing += " z";
            if (!missing.empty())
              throw InputError(where(line_no) + "the header '" + trim(line) + "' lacks the column(s)" +
                               missing + " (needs track, time or frame, x, z and optionally y)");
            if (col_time >= 0 && col_frame >= 0)
              throw InputError(where(line_no) + "the header has both 'time' and 'frame': give one");
            if (col_frame >= 0 && !(options.frame_rate > 0))
              throw InputError(where(line_no) + "a 'frame' column needs the camera's frame rate "
                                                "('Measure/Camera/Frame rate' > 0)");
            continue;
          }
        if (fields.size() != n_columns)
          throw InputError(where(line_no) + "expected " + std::to_string(n_columns) +
                           " comma-separated fields " + "(as the header on line " +
                           std::to_string(header_line) + "), found " + std::to_string(fields.size()));
        auto number = [&](int col, const char *name) {
          const std::string &f = fields[col];
          char *end            = nullptr;
          errno                = 0;
          const double v       = std::strtod(f.c_str(), &end);
          if (f.empty() || end != f.c_str() + f.size() || errno == ERANGE || !std::isfinite(v))
            throw InputError(where(line_no) + "'" + f + "' in column '" + name + "' is not a finite number");
          return v;
        };
        auto integer = [&](int col, const char *name) {
          const double v = number(col, name);
          if (v != std::floor(v) || std::fabs(v) > 9e15)
            throw InputError(where(line_no) + "'" + fields[col] + "' in column '" + name +
                             "' is not an integer");
          return static_cast<std::int64_t>(v);
        };
        const std::int64_t id = integer(col_track, "track");
        const double t =
          col_time >= 0 ? number(col_time, "time") : integer(col_frame, "frame") / options.frame_rate;
        auto it = index.find(id);
        if (it == index.end())
          {
            it = index.emplace(id, tracks.size()).first;
            tracks.emplace_back();
            tracks.back().id = id;
          }
        Track &tr = tracks[it->second];
        if (!tr.t.empty() && !(t > tr.t.back()))
          throw InputError(where(line_no) + "track " + std::to_string(id) + ": time " + std::to_string(t) +
                           " s does not increase (previous point of the track on line " +
                           std::to_string(tr.line.back()) + ")");
        tr.t.push_back(t);
        tr.x.push_back(number(col_x, "x") * options.position_scale);
        tr.z.push_back(number(col_z, "z") * options.position_scale);
        if (col_y >= 0)
          tr.y.push_back(number(col_y, "y") * options.position_scale);
        tr.line.push_back(line_no);
      }
    if (header_line == 0)
      throw InputError(source + ": no header line (empty file?); expected e.g. 'track,time,x,z'");
    if (tracks.empty())
      throw InputError(source + " line " + std::to_string(header_line) + ": a header but no data rows");
    for (const Track &tr : tracks)
      if (tr.t.size() < 2)
        throw InputError(where(tr.line.front()) + "track " + std::to_string(tr.id) +
                         " has a single point; a velocity needs at least two");
    for (const Track &tr : tracks)
      for (std::size_t k = 1; k < tr.t.size(); ++k)
        {
          const double dx = tr.x[k] - tr.x[k - 1], dz = tr.z[k] - tr.z[k - 1];
          const double dy    = tr.has_y() ? tr.y[k] - tr.y[k - 1] : 0.0;
          const double speed = std::sqrt(dx * dx + dy * dy + dz * dz) / (tr.t[k] - tr.t[k - 1]);
          if (speed > options.max_speed)
            {
              char buf[64];
              std::snprintf(buf, sizeof buf, "%.4g", speed);
              throw InputError(
                where(tr.line[k]) + "track " + std::to_string(tr.id) + " moves at " + buf +
                " m/s since line " + std::to_string(tr.line[k - 1]) + ", above " +
                std::to_string(static_cast<int>(options.max_speed)) +
                " m/s, faster than any peening shot: are the positions in " +
                (options.position_scale == 1.0 ? "mm? (entry 'Measure/Tracks/Position unit' = m; set mm)"
                                               : "another unit? (entry 'Measure/Tracks/Position unit')") +
                (col_frame >= 0 ? " Or is the frame rate (entry 'Measure/Camera/Frame rate') wrong?" : ""));
            }
        }
    return tracks;
  }

  std::vector<Track> read_tracks_csv(const std::string &path, const CsvOptions &options)
  {
    return parse_tracks_csv(read_file(path), path, options);
  }

  std::string tracks_csv(const std::vector<Track> &tracks, const std::string &comment)
  {
    std::ostringstream out;
    if (!comment.empty())
      {
        std::istringstream c(comment);
        std::string l;
        while (std::getline(c, l))
          out << "# " << l << "\n";
      }
    const bool y = !tracks.empty() && tracks.front().has_y();
    out << (y ? "track,time,x,z,y\n" : "track,time,x,z\n");
    char buf[160];
    for (const Track &tr : tracks)
      for (std::size_t k = 0; k < tr.t.size(); ++k)
        {
          if (y)
            std::snprintf(buf,
                          sizeof buf,
                          "%lld,%.12g,%.12g,%.12g,%.12g\n",
                          static_cast<long long>(tr.id),
                          tr.t[k],
                          tr.x[k],
                          tr.z[k],
                          tr.y[k]);
          else
            std::snprintf(buf,
                          sizeof buf,
                          "%lld,%.12g,%.12g,%.12g\n",
                          static_cast<long long>(tr.id),
                          tr.t[k],
                          tr.x[k],
                          tr.z[k]);
          out << buf;
        }
    return out.str();
  }

  const char *to_string(Estimator e)
  {
    return e == Estimator::two_frame ? "two frame" : "ballistic";
  }

  std::vector<MeasuredImpact> detect_impacts(const Track &tr, const EstimatorSettings &s)
  {
    std::vector<MeasuredImpact> out;
    const std::size_t n = tr.t.size();
    const double g = s.gravity, zc = s.contact_height;
    const bool y3    = tr.has_y();
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t k = 1; k + 1 < n; ++k)
      {
        const double dt0 = tr.t[k] - tr.t[k - 1], dt1 = tr.t[k + 1] - tr.t[k];
        const double uz = (tr.z[k] - tr.z[k - 1]) / dt0;
        const double w  = uz - 0.5 * g * dt0; // vertical velocity at frame k
        if (!(w > 0))
          continue;
        // Highest point of z(s) = z_k + w s - g s^2/2 over [0, dt1].
        const double s_apex = g > 0 ? w / g : std::numeric_limits<double>::infinity();
        const double s_top  = std::min(s_apex, dt1);
        const double z_top  = tr.z[k] + w * s_top - 0.5 * g * s_top * s_top;
        if (z_top < zc - s.detection_distance)
          continue;
        // First root of z(s) = zc for s >= 0 (no upper bound: the frame may be
        // within delta below the plane with the contact just after the next
        // frame time); the apex if the parabola stays below.
        double sc;
        const double h = zc - tr.z[k];
        if (h <= 0)
          sc = 0;
        else
          {
            const double disc = w * w - 2 * g * h;
            if (disc >= 0)
              {
                sc = (2 * h) / (w + std::sqrt(disc)); // first root, stable form of (w - sqrt(disc))/g
                // Frame k+1 lies within delta below the plane and the contact
                // comes after it: the next interval holds the impact, and its
                // incoming pair (k, k+1) is clean.
                if (sc > dt1 && k + 2 < n)
                  continue;
              }
            else
              sc = std::min(s_apex, dt1); // a noisy parabola falling short: its highest point
          }
        MeasuredImpact m;
        m.track          = tr.id;
        m.time           = tr.t[k] + sc;
        m.frame_interval = dt0;
        m.line           = tr.line.empty() ? 0 : tr.line[k];
        m.three_d        = y3;
        m.vx             = (tr.x[k] - tr.x[k - 1]) / dt0;
        m.x              = tr.x[k] + m.vx * sc;
        if (y3)
          {
            m.vy = (tr.y[k] - tr.y[k - 1]) / dt0;
            m.y  = tr.y[k] + m.vy * sc;
          }
        else
          m.vy = m.y = nan;
        m.normal_velocity = s.estimator == Estimator::two_frame ? uz : std::max(0.0, w - g * sc);
        const double vt   = y3 ? std::hypot(m.vx, m.vy) : std::fabs(m.vx);
        m.angle_deg       = std::atan2(vt, m.normal_velocity) * 180.0 / M_PI;
        // Rebound: the pair k+1 (frames k+1, k+2), after the straddling pair k.
        m.rebound_velocity = nan;
        if (k + 2 < n)
          {
            const double dt2 = tr.t[k + 2] - tr.t[k + 1];
            const double u2  = (tr.z[k + 2] - tr.z[k + 1]) / dt2;
            if (s.estimator == Estimator::two_frame)
              m.rebound_velocity = -u2;
            else
              {
                // Back along the outgoing parabola from its mid time to t_c.
                const double t_mid = tr.t[k + 1] + 0.5 * dt2;
                m.rebound_velocity = -(u2 + g * (t_mid - m.time));
              }
          }
        out.push_back(m);
        ++k; // the next pair straddles the impact
      }
    return out;
  }

  std::vector<MeasuredImpact> detect_impacts(const std::vector<Track> &tracks, const EstimatorSettings &s)
  {
    std::vector<MeasuredImpact> all;
    for (const Track &t : tracks)
      {
        const auto one = detect_impacts(t, s);
        all.insert(all.end(), one.begin(), one.end());
      }
    std::sort(all.begin(), all.end(), [](const MeasuredImpact &a, const MeasuredImpact &b) {
      return a.time < b.time;
    });
    return all;
  }
} // namespace usp::measure
