#include "dynamics/cell_list.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace usp::dynamics
{
  void CellList::setup(const std::array<double, 3> &box,
                       const std::array<bool, 3> &periodic,
                       double min_width,
                       double target_width,
                       std::size_t n_particles,
                       bool with_points)
  {
    for (int k = 0; k < 3; ++k)
      {
        const int n_max = std::max(1, static_cast<int>(std::floor(box[k] / min_width)));
        int nk = std::max(1, static_cast<int>(std::floor(box[k] / std::max(target_width, min_width))));
        nk     = std::min(nk, n_max);
        if (periodic[k] && nk < 3)
          {
            if (n_max < 3)
              throw std::invalid_argument(
                "cell list: a periodic axis must be at least 3 shot diameters long");
            nk = 3;
          }
        dims[k]   = nk;
        widths[k] = box[k] / nk;
      }
    const std::size_t total = static_cast<std::size_t>(dims[0]) * dims[1] * dims[2];
    if (total > 200000000)
      throw std::invalid_argument("cell list: more than 2e8 cells");
    capacity = 8;
    slots.assign(total * capacity, 0);
    where.assign(with_points ? total * capacity : 0, {{0, 0, 0}});
    count.assign(total, 0);
    slot_of.assign(n_particles, 0);
    cell.assign(n_particles, -1);
  }

  int CellList::coordinate(int axis, double x) const
  {
    const int i = static_cast<int>(std::floor(x / widths[axis]));
    return std::clamp(i, 0, dims[axis] - 1);
  }

  void CellList::grow()
  {
    const std::size_t old = capacity;
    capacity *= 2;
    std::vector<std::uint32_t> bigger(count.size() * capacity, 0);
    for (std::size_t c = 0; c < count.size(); ++c)
      std::copy(slots.begin() + c * old, slots.begin() + c * old + count[c], bigger.begin() + c * capacity);
    slots.swap(bigger);
    if (where.empty())
      return;
    std::vector<std::array<double, 3>> more(count.size() * capacity, {{0, 0, 0}});
    for (std::size_t c = 0; c < count.size(); ++c)
      std::copy(where.begin() + c * old, where.begin() + c * old + count[c], more.begin() + c * capacity);
    where.swap(more);
  }

  void CellList::insert(std::uint32_t p, int c)
  {
    if (count[c] == capacity)
      grow();
    cell[p]                                                    = c;
    slot_of[p]                                                 = count[c];
    slots[static_cast<std::size_t>(c) * capacity + count[c]++] = p;
  }

  void CellList::insert(std::uint32_t p, int c, const std::array<double, 3> &point)
  {
    insert(p, c);
    if (!where.empty())
      where[static_cast<std::size_t>(c) * capacity + slot_of[p]] = point;
  }

  void CellList::remove(std::uint32_t p)
  {
    const int c              = cell[p];
    const std::size_t base   = static_cast<std::size_t>(c) * capacity;
    const std::uint32_t last = slots[base + --count[c]];
    slots[base + slot_of[p]] = last;
    if (!where.empty())
      where[base + slot_of[p]] = where[base + count[c]];
    slot_of[last] = slot_of[p];
    cell[p]       = -1;
  }
} // namespace usp::dynamics
