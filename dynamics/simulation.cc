#include "dynamics/simulation.h"

#include <algorithm>
#include <cmath>
#include <istream>
#include <ostream>
#include <sstream>

namespace usp::dynamics
{
  double ChamberParameters::shot_mass() const
  {
    return shot_density * M_PI / 6.0 * shot_diameter * shot_diameter * shot_diameter;
  }
  double ChamberParameters::angular_frequency() const
  {
    return 2.0 * M_PI * frequency;
  }

  double standard_normal(std::mt19937_64 &rng)
  {
    double u = 0;
    do
      u = uniform01(rng);
    while (u <= 0.0);
    const double w = uniform01(rng);
    return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * M_PI * w);
  }

  Simulation::Simulation(const ChamberParameters &parameters)
      : prm(parameters)
  {
    radius   = prm.shot_radius();
    diameter = prm.shot_diameter;
    mass     = prm.shot_mass();
    acc      = Eigen::Vector3d(0, 0, -prm.gravity);
    box      = {{prm.length, prm.width, prm.height}};
    for (int k = 0; k < 3; ++k)
      periodic[k] = prm.boundary[k] == Boundary::periodic;
    has_plate       = !periodic[2];
    plate.amplitude = prm.sonotrode_model == SonotrodeModel::exact ? prm.amplitude : 0.0;
    plate.omega     = prm.angular_frequency();
    plate.phase     = prm.phase;
    if (!(diameter > 0) || !(mass > 0))
      throw std::invalid_argument("shot diameter and density must be positive");
    if (has_plate && prm.amplitude >= radius)
      throw std::invalid_argument("sonotrode amplitude must be smaller than the shot radius");

    setup_cells();
    particles.resize(prm.shot_count);
    place_randomly();
    rebuild_calendar();
    energy_initial = kinetic_energy() + potential_energy();
  }

  void Simulation::setup_cells()
  {
    // As narrow as allowed (one diameter): measured fastest from packing
    // 0.1 to 0.4 and in the chamber, since pair checks cost more than the
    // extra cell crossings. In a dilute box at most about 8 cells per shot,
    // so that memory stays O(N).
    const double volume = box[0] * box[1] * box[2];
    const double target =
      prm.cell_size > 0
        ? prm.cell_size
        : std::max(diameter, std::cbrt(volume / (8.0 * std::max<std::size_t>(1, prm.shot_count))));
    grid.setup(box, periodic, diameter * (1.0 + 1e-12), target, prm.shot_count);
  }

  int Simulation::box_cell(const Eigen::Vector3d &r) const
  {
    return grid.index(grid.coordinate(0, r[0]), grid.coordinate(1, r[1]), grid.coordinate(2, r[2]));
  }

  void Simulation::place_randomly()
  {
    std::mt19937_64 rng(prm.seed);
    std::array<double, 3> lo, hi;
    for (int k = 0; k < 3; ++k)
      {
        lo[k] = periodic[k] ? 0.0 : radius;
        hi[k] = periodic[k] ? box[k] : box[k] - radius;
      }
    if (has_plate)
      lo[2] = radius + plate.amplitude;
    if (prm.initial_height > 0 && has_plate)
      hi[2] = std::min(hi[2], prm.initial_height);
    for (int k = 0; k < 3; ++k)
      if (!(hi[k] > lo[k]))
        {
          std::ostringstream msg;
          msg << "no room for a shot of diameter " << diameter << " m along axis "
              << "xyz"[k];
          throw PlacementError(msg.str());
        }
    // Random sequential addition jams near packing 0.38; beyond 0.3 it gets
    // slow, so refuse early with a clear message.
    const double free_volume = (hi[0] - lo[0] + (periodic[0] ? 0 : diameter)) *
                               (hi[1] - lo[1] + (periodic[1] ? 0 : diameter)) *
                               (hi[2] - lo[2] + (periodic[2] ? 0 : diameter));
    const double packing = prm.shot_count * M_PI / 6.0 * diameter * diameter * diameter / free_volume;
    if (packing > 0.3)
      {
        std::ostringstream msg;
        msg << prm.shot_count << " shot of " << diameter * 1e3 << " mm fill " << packing
            << " of the placement volume; random placement needs at most 0.3 (fewer shot, a larger chamber "
               "or a "
               "larger initial height)";
        throw PlacementError(msg.str());
      }
    const std::size_t max_attempts = 1000 * prm.shot_count + 10000;
    std::size_t attempts           = 0;
    for (std::uint32_t i = 0; i < particles.size(); ++i)
      {
        for (;;)
          {
            if (++attempts > max_attempts)
              {
                std::ostringstream msg;
                msg << "could not place shot " << i << " of " << particles.size() << " without overlap after "
                    << max_attempts << " attempts";
                throw PlacementError(msg.str());
              }
            Eigen::Vector3d r;
            for (int k = 0; k < 3; ++k)
              r[k] = lo[k] + (hi[k] - lo[k]) * uniform01(rng);
            const int c   = box_cell(r);
            const auto cc = grid.coordinates(c);
            bool free     = true;
            for (int dz = -1; dz <= 1 && free; ++dz)
              for (int dy = -1; dy <= 1 && free; ++dy)
                for (int dx = -1; dx <= 1 && free; ++dx)
                  {
                    std::array<int, 3> q{{cc[0] + dx, cc[1] + dy, cc[2] + dz}};
                    bool skip = false;
                    for (int k = 0; k < 3; ++k)
                      if (q[k] < 0 || q[k] >= grid.n(k))
                        {
                          if (!periodic[k])
                            skip = true;
                          q[k] = (q[k] + grid.n(k)) % grid.n(k);
                        }
                    if (skip)
                      continue;
                    const int qc                 = grid.index(q[0], q[1], q[2]);
                    const std::uint32_t *members = grid.members(qc);
                    for (std::uint32_t m = 0; m < grid.size(qc); ++m)
                      {
                        const std::uint32_t j = members[m];
                        Eigen::Vector3d d     = particles[j].r - r;
                        for (int k = 0; k < 3; ++k)
                          if (periodic[k])
                            d[k] -= box[k] * std::round(d[k] / box[k]);
                        if (d.squaredNorm() < diameter * diameter * (1.0 + 1e-9))
                          {
                            free = false;
                            break;
                          }
                      }
                  }
            if (!free)
              continue;
            Eigen::Vector3d dir(standard_normal(rng), standard_normal(rng), standard_normal(rng));
            const double norm = dir.norm();
            particles[i].r    = r;
            particles[i].v =
              norm > 0 ? Eigen::Vector3d(dir * (prm.initial_speed / norm)) : Eigen::Vector3d::Zero();
            particles[i].t       = now;
            particles[i].counter = 0;
            grid.insert(i, c);
            break;
          }
      }
  }

  void Simulation::set_state(const std::vector<Eigen::Vector3d> &positions,
                             const std::vector<Eigen::Vector3d> &velocities)
  {
    if (positions.size() != velocities.size())
      throw std::invalid_argument("set_state: as many velocities as positions");
    prm.shot_count = positions.size();
    now            = observed;
    setup_cells();
    particles.assign(positions.size(), Particle{});
    shot_id.clear();
    for (std::uint32_t i = 0; i < positions.size(); ++i)
      {
        Eigen::Vector3d r = positions[i];
        for (int k = 0; k < 3; ++k)
          if (periodic[k])
            r[k] -= box[k] * std::floor(r[k] / box[k]);
        particles[i] = Particle{r, velocities[i], now, 0};
        grid.insert(i, box_cell(r));
      }
    rebuild_calendar();
    energy_initial  = kinetic_energy() + potential_energy();
    energy_contacts = 0;
  }

  void Simulation::reorder()
  {
    // Shot that are neighbours in space become neighbours in memory (sorted
    // by cell), so the neighbour scans of large systems hit the cache: the
    // collision rate at N = 1e5 was half that at N = 1e3 without it. The
    // calendar is rebuilt from the current state, which finds the same
    // events. Deterministic: triggered by the event count.
    events_at_reorder = count.events();
    if (particles.size() < 4096)
      return;
    std::vector<std::uint32_t> order(particles.size());
    for (std::uint32_t i = 0; i < order.size(); ++i)
      order[i] = i;
    std::stable_sort(order.begin(), order.end(), [this](std::uint32_t a, std::uint32_t b) {
      return grid.cell_of(a) < grid.cell_of(b);
    });
    std::vector<Particle> sorted(particles.size());
    std::vector<std::uint32_t> ids(particles.size()), cells(particles.size());
    for (std::uint32_t k = 0; k < order.size(); ++k)
      {
        sorted[k] = particles[order[k]];
        ids[k]    = shot_id[order[k]];
        cells[k]  = static_cast<std::uint32_t>(grid.cell_of(order[k]));
      }
    particles.swap(sorted);
    shot_id.swap(ids);
    if (!spin.empty())
      {
        std::vector<Eigen::Vector3d> spun(spin.size());
        for (std::uint32_t k = 0; k < order.size(); ++k)
          spun[k] = spin[order[k]];
        spin.swap(spun);
      }
    for (std::uint32_t k = 0; k < shot_id.size(); ++k)
      slot_of_shot[shot_id[k]] = k;
    setup_cells();
    for (std::uint32_t k = 0; k < particles.size(); ++k)
      grid.insert(k, static_cast<int>(cells[k])); // the cells the events left them in
    queue.clear();
    for (std::uint32_t i = 0; i < particles.size(); ++i)
      predict(i);
  }

  void Simulation::rebuild_calendar()
  {
    if (shot_id.size() != particles.size())
      {
        shot_id.resize(particles.size());
        slot_of_shot.resize(particles.size());
        for (std::uint32_t i = 0; i < particles.size(); ++i)
          shot_id[i] = slot_of_shot[i] = i;
      }
    if (prm.tangential_model == TangentialModel::rough)
      spin.assign(particles.size(), Eigen::Vector3d::Zero());
    queue.clear();
    for (std::uint32_t i = 0; i < particles.size(); ++i)
      predict(i);
  }

  Eigen::Vector3d Simulation::position(std::size_t i) const
  {
    const Particle &p = particles[slot_of_shot[i]];
    const double s    = observed - p.t;
    return p.r + p.v * s + 0.5 * acc * (s * s);
  }

  Eigen::Vector3d Simulation::velocity(std::size_t i) const
  {
    const Particle &p = particles[slot_of_shot[i]];
    return p.v + acc * (observed - p.t);
  }

  double Simulation::kinetic_energy() const
  {
    double e = 0;
    for (std::size_t i = 0; i < particles.size(); ++i)
      e += velocity(i).squaredNorm();
    return 0.5 * mass * e + rotational_energy();
  }

  double Simulation::rotational_energy() const
  {
    double e = 0;
    for (const Eigen::Vector3d &w : spin)
      e += w.squaredNorm();
    return 0.5 * 0.4 * mass * radius * radius * e;
  }

  Eigen::Vector3d Simulation::angular_velocity(std::size_t i) const
  {
    return spin.empty() ? Eigen::Vector3d::Zero() : spin[slot_of_shot[i]];
  }

  double Simulation::potential_energy() const
  {
    double e = 0;
    for (std::size_t i = 0; i < particles.size(); ++i)
      e += position(i)[2];
    return mass * prm.gravity * e;
  }

  double Simulation::energy_ledger_residual() const
  {
    return kinetic_energy() + potential_energy() - energy_initial - energy_contacts;
  }

  void Simulation::advance(std::uint32_t i)
  {
    Particle &p    = particles[i];
    const double s = now - p.t;
    p.r += p.v * s + 0.5 * acc * (s * s);
    p.v += acc * s;
    p.t = now;
  }

  void Simulation::predict(std::uint32_t i)
  {
    const Particle &p       = particles[i];
    const double s0         = now - p.t;
    const Eigen::Vector3d r = p.r + p.v * s0 + 0.5 * acc * (s0 * s0);
    const Eigen::Vector3d v = p.v + acc * s0;
    const double g          = prm.gravity;

    Event best{no_event, i, 0, p.counter, 0, EventType::cell};
    auto offer = [&best](double s, EventType type, std::uint32_t partner, std::uint32_t partner_count) {
      if (s < best.time)
        {
          best.time          = s;
          best.type          = type;
          best.partner       = partner;
          best.partner_count = partner_count;
        }
    };

    // Cell crossings: the face ahead for a straight axis; for z with gravity
    // the ascending root for the upper face and the descending one for the
    // lower face, so that a shot sitting on the face it just crossed is not
    // sent back at s = 0.
    const int c   = grid.cell_of(i);
    const auto cc = grid.coordinates(c);
    for (int k = 0; k < 3; ++k)
      {
        const bool up_edge  = cc[k] == grid.n(k) - 1 && !periodic[k];
        const bool low_edge = cc[k] == 0 && !periodic[k];
        const double lo = grid.lower(k, cc[k]), hi = grid.upper(k, cc[k]);
        const double ak = k == 2 ? g : 0.0;
        if (!up_edge)
          {
            double s = ak != 0.0 ? ascending_crossing(r[k], v[k], ak, hi)
                                 : (v[k] > 0.0 ? std::max(0.0, (hi - r[k]) / v[k]) : no_event);
            offer(s, EventType::cell, static_cast<std::uint32_t>(2 * k + 1), 0);
          }
        if (!low_edge)
          {
            double s = ak != 0.0 ? descending_crossing(r[k], v[k], ak, lo)
                                 : (v[k] < 0.0 ? std::max(0.0, (lo - r[k]) / v[k]) : no_event);
            offer(s, EventType::cell, static_cast<std::uint32_t>(2 * k), 0);
          }
      }
    // Side walls.
    for (int k = 0; k < 2; ++k)
      {
        if (periodic[k])
          continue;
        if (v[k] > 0.0)
          offer(std::max(0.0, (box[k] - radius - r[k]) / v[k]),
                EventType::wall,
                static_cast<std::uint32_t>(2 * k + 1),
                0);
        else if (v[k] < 0.0)
          offer(std::max(0.0, (radius - r[k]) / v[k]), EventType::wall, static_cast<std::uint32_t>(2 * k), 0);
      }
    // The sample.
    if (has_plate)
      offer(ascending_crossing(r[2], v[2], g, box[2] - radius), EventType::top, 5, 0);

    // Pairs in the 27 neighbouring cells, images shifted across periodic faces.
    const double D2 = diameter * diameter;
    for (int dz = -1; dz <= 1; ++dz)
      {
        int qz    = cc[2] + dz;
        double sz = 0;
        if (qz < 0 || qz >= grid.n(2))
          {
            if (!periodic[2])
              continue;
            sz = qz < 0 ? -box[2] : box[2];
            qz = qz < 0 ? grid.n(2) - 1 : 0;
          }
        for (int dy = -1; dy <= 1; ++dy)
          {
            int qy    = cc[1] + dy;
            double sy = 0;
            if (qy < 0 || qy >= grid.n(1))
              {
                if (!periodic[1])
                  continue;
                sy = qy < 0 ? -box[1] : box[1];
                qy = qy < 0 ? grid.n(1) - 1 : 0;
              }
            for (int dx = -1; dx <= 1; ++dx)
              {
                int qx    = cc[0] + dx;
                double sx = 0;
                if (qx < 0 || qx >= grid.n(0))
                  {
                    if (!periodic[0])
                      continue;
                    sx = qx < 0 ? -box[0] : box[0];
                    qx = qx < 0 ? grid.n(0) - 1 : 0;
                  }
                const int qc                  = grid.index(qx, qy, qz);
                const std::uint32_t *members  = grid.members(qc);
                const std::uint32_t n_members = grid.size(qc);
                for (std::uint32_t m = 0; m < n_members; ++m)
                  {
                    const std::uint32_t j = members[m];
                    const Particle &q     = particles[j];
                    const double sj = now - q.t, hj = 0.5 * sj * sj;
                    const double rx = q.r[0] + q.v[0] * sj + acc[0] * hj + sx - r[0];
                    const double ry = q.r[1] + q.v[1] * sj + acc[1] * hj + sy - r[1];
                    const double rz = q.r[2] + q.v[2] * sj + acc[2] * hj + sz - r[2];
                    const double ux = q.v[0] + acc[0] * sj - v[0];
                    const double uy = q.v[1] + acc[1] * sj - v[1];
                    const double uz = q.v[2] + acc[2] * sj - v[2];
                    const double b  = rx * ux + ry * uy + rz * uz;
                    if (b >= 0.0 || j == i)
                      continue; // receding pairs never collide
                    const double excess = rx * rx + ry * ry + rz * rz - D2;
                    // s >= excess / (2 |b|): a pair that cannot beat the best event
                    // so far is dropped before the square root and the division.
                    if (excess > -2.0 * b * best.time)
                      continue;
                    double s = 0.0; // overlapping by round-off and approaching: collide now
                    if (excess > 0.0)
                      {
                        const double disc = b * b - (ux * ux + uy * uy + uz * uz) * excess;
                        if (disc < 0.0)
                          continue; // they miss
                        s = excess / (std::sqrt(disc) - b);
                      }
                    offer(s, EventType::pair, j, q.counter);
                  }
              }
          }
      }

    // The sonotrode last: its root search stops at the earliest other event.
    if (has_plate)
      {
        const double horizon = best.time == no_event ? prm.end_time + 1.0 : now + best.time;
        double t_contact;
        if (prm.sonotrode_model == SonotrodeModel::exact)
          {
            long steps = 0;
            t_contact  = next_contact_exact(plate, now, r[2], v[2], radius, g, horizon, &steps);
            count.sonotrode_steps += static_cast<std::uint64_t>(steps);
          }
        else
          t_contact = next_contact_fixed_plane(now, r[2], v[2], radius, g, horizon);
        if (t_contact != no_event)
          offer(t_contact - now, EventType::bot, 4, 0);
      }

    if (best.time == no_event)
      return;
    best.time += now;
    queue.push(best);
    // Dead entries are swept when they outnumber the live ones (one per
    // particle). Only those of an outdated owner: an entry whose partner
    // changed is still its owner's one event, and must reach the top to
    // have the owner re-predicted (sweeping it lost shot through walls).
    if (queue.size() > 4 * particles.size() + 1024)
      queue.compact([this](const Event &e) { return e.owner_count != particles[e.owner].counter; });
  }

  bool Simulation::step(double limit)
  {
    for (;;)
      {
        if (queue.empty())
          return false;
        const Event e = queue.top();
        if (e.time > limit)
          return false;
        queue.pop();
        if (e.owner_count != particles[e.owner].counter)
          {
            ++count.stale;
            continue;
          }
        if (e.type == EventType::pair && e.partner_count != particles[e.partner].counter)
          {
            // The owner's one event is gone: find its next one from now.
            ++count.stale;
            ++count.repredicted;
            predict(e.owner);
            continue;
          }
        now      = std::max(now, e.time);
        observed = now;
        execute(e);
        if (count.events() - events_at_reorder > 64 * particles.size() + 100000)
          reorder();
        return true;
      }
  }

  void Simulation::run_until(double t,
                             const std::function<void(double)> &progress,
                             std::uint64_t progress_events)
  {
    std::uint64_t n = 0;
    while (step(t))
      if (progress && ++n % progress_events == 0)
        progress(now);
    observed = std::max(now, t);
  }

  void Simulation::execute(const Event &e)
  {
    const std::uint32_t i = e.owner;
    switch (e.type)
      {
        case EventType::cell: {
          ++count.cell;
          advance(i);
          const int axis = static_cast<int>(e.partner / 2);
          const bool up  = e.partner % 2 == 1;
          auto cc        = grid.coordinates(grid.cell_of(i));
          cc[axis] += up ? 1 : -1;
          if (cc[axis] >= grid.n(axis))
            {
              cc[axis] = 0;
              particles[i].r[axis] -= box[axis];
            }
          else if (cc[axis] < 0)
            {
              cc[axis] = grid.n(axis) - 1;
              particles[i].r[axis] += box[axis];
            }
          grid.remove(i);
          grid.insert(i, grid.index(cc[0], cc[1], cc[2]));
          // The trajectory did not change: events others hold with i stay valid.
          predict(i);
          break;
        }
      case EventType::pair:
        ++count.pair;
        collide_pair(i, e.partner);
        predict(i);
        predict(e.partner);
        break;
      case EventType::wall:
        ++count.wall;
        collide_surface(i, wall_surface, static_cast<int>(e.partner / 2), e.partner % 2 == 1);
        predict(i);
        break;
      case EventType::top:
        ++count.top;
        collide_surface(i, top_surface, 2, true);
        predict(i);
        break;
      case EventType::bot:
        ++count.bot;
        collide_surface(i, bot_surface, 2, false);
        predict(i);
        break;
      }
  }

  double Simulation::restitution(int surface, double u)
  {
    if (u < prm.elastic_below)
      {
        ++count.regularised;
        return 1.0;
      }
    return prm.restitution[surface](u);
  }

  void Simulation::book(int surface, double e_before, double e_after, double dvz)
  {
    energy_contacts += e_after - e_before;
    if (now < prm.warm_up_time)
      return;
    ledger.contacts[surface] += 1;
    ledger.energy_change[surface] += e_after - e_before;
    ledger.impulse_z[surface] += mass * dvz;
  }

  void Simulation::collide_pair(std::uint32_t a, std::uint32_t b)
  {
    advance(a);
    advance(b);
    Particle &pa = particles[a], &pb = particles[b];
    Eigen::Vector3d n = pb.r - pa.r;
    for (int k = 0; k < 3; ++k)
      if (periodic[k])
        n[k] -= box[k] * std::round(n[k] / box[k]);
    n.normalize();
    const Eigen::Vector3d g_rel = pa.v - pb.v;
    const double u              = g_rel.dot(n);
    const double inertia        = 0.4 * mass * radius * radius;
    const bool rough            = !spin.empty();
    auto spin_energy            = [&]() {
      return rough ? 0.5 * inertia * (spin[a].squaredNorm() + spin[b].squaredNorm()) : 0.0;
    };
    const double e_before  = 0.5 * mass * (pa.v.squaredNorm() + pb.v.squaredNorm()) + spin_energy();
    const double vz_before = pa.v[2] + pb.v[2];
    if (u > 0.0)
      {
        const bool elastic = u < prm.elastic_below;
        count.regularised += elastic;
        const double c = elastic ? 1.0 : prm.restitution[shot_surface](u);
        if (rough && !elastic)
          {
            const Eigen::Vector3d g_c = g_rel + radius * (spin[a] + spin[b]).cross(n);
            const Eigen::Vector3d g_t = g_c - g_c.dot(n) * n;
            const double j_n          = 0.5 * mass * (1.0 + c) * u;
            Eigen::Vector3d j_t       = (mass / 7.0) * (1.0 + prm.rough_tangential_restitution) * g_t;
            const double limit = prm.friction_coefficient * j_n, jt = j_t.norm();
            if (jt > limit)
              j_t *= limit / jt; // sliding: Coulomb
            const Eigen::Vector3d J = j_n * n + j_t;
            pa.v -= J / mass;
            pb.v += J / mass;
            const Eigen::Vector3d dw = -n.cross(J) / (0.4 * mass * radius);
            spin[a] += dw;
            spin[b] += dw;
          }
        else
          {
            const double mu           = elastic ? 1.0 : prm.tangential_restitution;
            const Eigen::Vector3d g_t = g_rel - u * n;
            const Eigen::Vector3d dv  = (0.5 * (1.0 + c) * u) * n + (0.5 * (1.0 - mu)) * g_t;
            pa.v -= dv;
            pb.v += dv;
          }
        if (now >= prm.warm_up_time)
          ledger.pair_virial += mass * diameter * 0.5 * (1.0 + c) * u;
      }
    ++pa.counter;
    ++pb.counter;
    book(shot_surface,
         e_before,
         0.5 * mass * (pa.v.squaredNorm() + pb.v.squaredNorm()) + spin_energy(),
         pa.v[2] + pb.v[2] - vz_before);
  }

  void Simulation::collide_surface(std::uint32_t i, int surface, int axis, bool upper)
  {
    advance(i);
    Particle &p                  = particles[i];
    const Eigen::Vector3d before = p.v;
    const double inertia         = 0.4 * mass * radius * radius;
    const bool rough             = !spin.empty();
    const double e_before =
      0.5 * mass * before.squaredNorm() + (rough ? 0.5 * inertia * spin[i].squaredNorm() : 0.0);
    // Both sonotrode models give the plate the sine's velocity.
    double w =
      surface == bot_surface ? prm.amplitude * plate.omega * std::cos(plate.omega * now + plate.phase) : 0.0;
    const double rel       = p.v[axis] - w; // normal relative velocity, sign along +axis
    const bool approaching = upper ? rel > 0.0 : rel < 0.0;
    bool contact           = approaching;
    if (!approaching && surface == bot_surface && prm.sonotrode_model == SonotrodeModel::fixed_plane &&
        p.v[axis] < 0.0)
      {
        // The plate recedes faster than the shot falls: the cheap model
        // reflects off a still plate (see sonotrode.h).
        w       = 0.0;
        contact = true;
      }
    if (contact)
      {
        const double u     = std::abs(p.v[axis] - w);
        const bool elastic = u < prm.elastic_below;
        const double c     = restitution(surface, u);
        if (rough && !elastic)
          {
            Eigen::Vector3d n_out         = Eigen::Vector3d::Zero();
            n_out[axis]                   = upper ? 1.0 : -1.0;
            Eigen::Vector3d wall_velocity = Eigen::Vector3d::Zero();
            wall_velocity[axis]           = w;
            const Eigen::Vector3d g_c     = p.v - wall_velocity + radius * spin[i].cross(n_out);
            const double g_n              = g_c.dot(n_out); // = u > 0
            const Eigen::Vector3d g_t     = g_c - g_n * n_out;
            const double p_n              = mass * (1.0 + c) * g_n;
            Eigen::Vector3d p_t = -(2.0 / 7.0) * mass * (1.0 + prm.rough_tangential_restitution) * g_t;
            const double limit = prm.friction_coefficient * p_n, pt = p_t.norm();
            if (pt > limit)
              p_t *= limit / pt;
            const Eigen::Vector3d P = -p_n * n_out + p_t;
            p.v += P / mass;
            spin[i] += n_out.cross(P) / (0.4 * mass * radius);
          }
        else
          {
            p.v[axis] = w + (upper ? -c * u : c * u);
            if (!elastic)
              for (int k = 0; k < 3; ++k)
                if (k != axis)
                  p.v[k] *= prm.tangential_restitution;
          }
      }
    ++p.counter;
    book(surface,
         e_before,
         0.5 * mass * p.v.squaredNorm() + (rough ? 0.5 * inertia * spin[i].squaredNorm() : 0.0),
         p.v[2] - before[2]);
    if (surface == top_surface && record_impacts && now >= prm.warm_up_time && approaching)
      {
        SampleImpact hit;
        hit.time            = now;
        hit.shot            = shot_id[i];
        hit.x               = p.r[0];
        hit.y               = p.r[1];
        hit.velocity_before = before;
        hit.velocity_after  = p.v;
        hit.normal_velocity = before[2];
        const double speed  = before.norm();
        hit.angle_deg = speed > 0 ? std::acos(std::clamp(before[2] / speed, -1.0, 1.0)) * 180.0 / M_PI : 0.0;
        sample_impacts.push_back(hit);
      }
  }

  double Simulation::max_overlap() const
  {
    double worst = 0;
    for (std::uint32_t i = 0; i < particles.size(); ++i)
      {
        const Eigen::Vector3d ri = position(i);
        for (std::uint32_t j = i + 1; j < particles.size(); ++j)
          {
            Eigen::Vector3d d = position(j) - ri;
            for (int k = 0; k < 3; ++k)
              if (periodic[k])
                d[k] -= box[k] * std::round(d[k] / box[k]);
            if (std::abs(d[0]) > diameter || std::abs(d[1]) > diameter || std::abs(d[2]) > diameter)
              continue;
            worst = std::max(worst, 1.0 - d.norm() / diameter);
          }
      }
    return worst;
  }

  double Simulation::min_plate_gap() const
  {
    if (!has_plate)
      return no_event;
    const double zs = prm.sonotrode_model == SonotrodeModel::exact ? plate.position(now) : 0.0;
    double gap      = no_event;
    for (std::size_t i = 0; i < particles.size(); ++i)
      gap = std::min(gap, position(i)[2] - radius - zs);
    return gap;
  }

  namespace
  {
    const char checkpoint_magic[8] = {'U', 'S', 'P', 'C', 'H', 'K', '0', '1'};

    template <class T>
    void put(std::ostream &out, const T &value)
    {
      out.write(reinterpret_cast<const char *>(&value), sizeof(T));
    }
    template <class T>
    void put_vector(std::ostream &out, const std::vector<T> &values)
    {
      put(out, static_cast<std::uint64_t>(values.size()));
      out.write(reinterpret_cast<const char *>(values.data()),
                static_cast<std::streamsize>(values.size() * sizeof(T)));
    }
    template <class T>
    void get(std::istream &in, T &value)
    {
      if (!in.read(reinterpret_cast<char *>(&value), sizeof(T)))
        throw std::runtime_error("checkpoint: truncated file");
    }
    template <class T>
    void get_vector(std::istream &in, std::vector<T> &values)
    {
      std::uint64_t n = 0;
      get(in, n);
      if (n > (std::uint64_t(1) << 36))
        throw std::runtime_error("checkpoint: corrupt file");
      values.resize(n);
      if (!in.read(reinterpret_cast<char *>(values.data()), static_cast<std::streamsize>(n * sizeof(T))))
        throw std::runtime_error("checkpoint: truncated file");
    }
  } // namespace

  void Simulation::save_checkpoint(std::ostream &out) const
  {
    out.write(checkpoint_magic, sizeof checkpoint_magic);
    put(out, static_cast<std::uint64_t>(particles.size()));
    put(out, diameter);
    put(out, box);
    put(out, now);
    put(out, observed);
    put(out, count);
    put(out, ledger);
    put(out, energy_initial);
    put(out, energy_contacts);
    put(out, events_at_reorder);
    put_vector(out, particles);
    put_vector(out, shot_id);
    // Cell members in slot order: the order of the neighbour scans, hence
    // of ties, is part of the state.
    std::vector<std::uint32_t> cells;
    for (std::size_t c = 0; c < grid.n_cells(); ++c)
      {
        cells.push_back(grid.size(static_cast<int>(c)));
        for (std::uint32_t m = 0; m < grid.size(static_cast<int>(c)); ++m)
          cells.push_back(grid.members(static_cast<int>(c))[m]);
      }
    put_vector(out, cells);
    put_vector(out, queue.entries());
    put_vector(out, sample_impacts);
    put_vector(out, spin);
    if (!out)
      throw std::runtime_error("checkpoint: write failed");
  }

  void Simulation::load_checkpoint(std::istream &in)
  {
    char magic[8];
    if (!in.read(magic, sizeof magic) || !std::equal(magic, magic + 8, checkpoint_magic))
      throw std::runtime_error("checkpoint: not a usp chamber checkpoint (or of another version)");
    std::uint64_t n = 0;
    double d        = 0;
    std::array<double, 3> b{};
    get(in, n);
    get(in, d);
    get(in, b);
    if (n != particles.size() || d != diameter || b != box)
      throw std::runtime_error(
        "checkpoint: written for other parameters (number or diameter of shot, chamber size)");
    get(in, now);
    get(in, observed);
    get(in, count);
    get(in, ledger);
    get(in, energy_initial);
    get(in, energy_contacts);
    get(in, events_at_reorder);
    get_vector(in, particles);
    get_vector(in, shot_id);
    std::vector<std::uint32_t> cells;
    get_vector(in, cells);
    std::vector<Event> entries;
    get_vector(in, entries);
    get_vector(in, sample_impacts);
    get_vector(in, spin);
    if (spin.size() != (prm.tangential_model == TangentialModel::rough ? n : 0))
      throw std::runtime_error("checkpoint: written with another tangential model (rough spheres or not)");
    if (particles.size() != n || shot_id.size() != n)
      throw std::runtime_error("checkpoint: corrupt file");
    slot_of_shot.resize(n);
    for (std::uint32_t k = 0; k < n; ++k)
      slot_of_shot[shot_id[k]] = k;
    setup_cells();
    std::size_t pos = 0;
    for (std::size_t c = 0; c < grid.n_cells(); ++c)
      {
        if (pos >= cells.size())
          throw std::runtime_error("checkpoint: corrupt cell table");
        const std::uint32_t members = cells[pos++];
        for (std::uint32_t m = 0; m < members; ++m)
          grid.insert(cells.at(pos++), static_cast<int>(c));
      }
    queue.assign(std::move(entries));
  }

  bool Simulation::calendar_consistent() const
  {
    std::vector<char> live(particles.size(), 0);
    for (const Event &e : queue.entries())
      if (e.owner_count == particles[e.owner].counter)
        live[e.owner] = 1;
    for (std::size_t i = 0; i < particles.size(); ++i)
      if (!live[i] && (particles[i].v.squaredNorm() > 0 || prm.gravity > 0))
        return false;
    return true;
  }

  bool Simulation::outside_box(double tol) const
  {
    for (std::size_t i = 0; i < particles.size(); ++i)
      {
        const Eigen::Vector3d r = position(i);
        for (int k = 0; k < 3; ++k)
          if (!periodic[k] &&
              (r[k] < radius - tol - (k == 2 ? prm.amplitude : 0.0) || r[k] > box[k] - radius + tol))
            return true;
      }
    return false;
  }
} // namespace usp::dynamics
