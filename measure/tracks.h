#pragma once
// Tracked shot positions (camera tracks) and the velocity estimator that
// turns them into sample impacts, the way the study measured (model.md
// section 3). No deal.II here.
//
// Coordinates are the chamber's (x along the length, y across, z up; SI),
// positions are shot centres. One camera sees the X-Z plane; a second camera
// at 90 degrees adds y. The shot touches the sample (z = H) when its centre
// is at the contact plane z_c = H - D/2.
//
// Pair velocity of frames k, k+1 (dt_k = t_{k+1} - t_k):
//     u_k = (r_{k+1} - r_k) / dt_k.
// On a free-flight parabola r(t) = r_0 + v_0 t + a t^2/2 this is exactly the
// velocity at the mid time (t_k + t_{k+1})/2 (central difference); read as the
// velocity at frame k or k+1 it is off by -/+ a dt_k/2, i.e. g dt/2 in z.
//
// Impact detection: interval (t_k, t_{k+1}] holds an impact when the clean
// incoming pair k-1 (frames k-1, k) gives at frame k an upward vertical
// velocity w = u_{k-1,z} - g dt_{k-1}/2 > 0 and its parabola
//     z(s) = z_k + w s - g s^2/2,   0 <= s <= dt_k,
// reaches z_c - delta (delta: the detection distance, a noise allowance).
// The earliest such interval is taken; the next one (whose pair straddles the
// impact) is skipped. Contact time t_c = t_k + s_c, s_c the first root of
// z(s) = z_c; if s_c > dt_k (frame k+1 within delta below the plane, contact
// after it) the impact is left to the next interval, whose incoming pair is
// clean; if the noisy parabola falls short of z_c, s_c is its highest point
// in the interval.
// Normal velocity estimators:
//   two frame: Vz = u_{k-1,z} (the study's). Biased by +g (t_c - t_mid),
//     t_mid = (t_{k-1} + t_k)/2: between g dt/2 and 3 g dt/2, mean g dt for
//     impacts uniform in the frame phase.
//   ballistic: Vz = w - g s_c (the parabola extrapolated to the contact
//     plane): exact on noise-free free flight.
// Tangential components are u_{k-1,x} (and u_{k-1,y}): gravity does not act
// on them. Incidence angle theta = atan(|v_t| / Vz), v_t = vx (one camera: in
// the camera plane) or (vx, vy) (two cameras: 3-D). Position noise sigma gives
// each pair velocity component a standard deviation sqrt(2) sigma / dt.
// The rebound velocity comes from the pair after the straddling one, if any.
#include <cstdint>
#include <string>
#include <vector>

namespace usp::measure
{
  struct Track
  {
    std::int64_t id = 0;
    std::vector<double> t, x, y, z; // s, m (y empty: one camera)
    std::vector<std::size_t> line;  // CSV line of each point (0: not from a file)
    bool has_y() const
    {
      return !y.empty();
    }
  };

  struct CsvOptions
  {
    double position_scale = 1.0; // CSV unit -> m (1e-3 for mm)
    double frame_rate     = 0;   // Hz, for a `frame` column (0: a `frame` column is an error)
    /// Largest plausible speed between two frames of a track, m/s. Shot in
    /// an ultrasonic chamber moves at a few m/s (the sonotrode's peak speed
    /// 2 pi Fr A is 6.3 m/s in the study; the largest recorded normal
    /// velocity is 11.5 m/s) and air-blast shot peening stays below 100 m/s; a file
    /// in mm read as m gives 1000 times the speed. Above it: InputError
    /// naming 'Measure/Tracks/Position unit'.
    double max_speed = 100.0;
  };

  /// Parses CSV text: a header naming the columns `track`, `time` (s) or
  /// `frame`, `x`, `z` and optionally `y` (any order, other columns ignored),
  /// then one row per point; '#' starts a comment; blank lines are skipped.
  /// Within a track the times must increase. Every track needs >= 2 points.
  /// The speed between two successive points of a track must not exceed
  /// options.max_speed (a unit error, named with the two lines).
  /// Throws InputError "SOURCE line N: ..." on any defect.
  std::vector<Track>
    parse_tracks_csv(const std::string &text, const std::string &source, const CsvOptions &options);
  std::vector<Track> read_tracks_csv(const std::string &path, const CsvOptions &options);

  /// CSV text of the tracks (header track,time,x,z[,y]; SI units; 12
  /// significant digits), readable by parse_tracks_csv.
  std::string tracks_csv(const std::vector<Track> &tracks, const std::string &comment = "");

  enum class Estimator
  {
    two_frame,
    ballistic
  };

  struct EstimatorSettings
  {
    double gravity            = 9.81; // m/s^2
    double contact_height     = 0;    // z_c = H - D/2, m
    double detection_distance = 2e-4; // delta, m
    Estimator estimator       = Estimator::ballistic;
  };

  struct MeasuredImpact
  {
    std::int64_t track = 0;
    double time        = 0;      // t_c, s
    double x = 0, y = 0;         // contact point, m (y = NaN with one camera)
    double vx = 0, vy = 0;       // tangential velocity, m/s (vy = NaN with one camera)
    double normal_velocity  = 0; // Vz at contact, m/s (> 0 towards the sample)
    double angle_deg        = 0; // incidence: 0 normal, 90 grazing
    double rebound_velocity = 0; // -Vz after (m/s, > 0), NaN if no pair after
    double frame_interval   = 0; // dt of the incoming pair, s
    std::size_t line        = 0; // CSV line of frame k (0: not from a file)
    bool three_d            = false;
  };

  /// The impacts of one track (see the header comment).
  std::vector<MeasuredImpact> detect_impacts(const Track &track, const EstimatorSettings &settings);
  std::vector<MeasuredImpact> detect_impacts(const std::vector<Track> &tracks,
                                             const EstimatorSettings &settings);

  const char *to_string(Estimator e);
} // namespace usp::measure
