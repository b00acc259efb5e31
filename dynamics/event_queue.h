#pragma once
// The event calendar: a binary min-heap on time, O(log n) per operation.
// It does not know what an event is beyond its time and its owner's event
// counter. Invalidation is lazy: when a particle's velocity changes its
// counter is bumped, and any event recorded under an older count is dropped
// when it reaches the top (the simulation re-validates every event there).
// Each particle keeps exactly one live event of its own (its earliest), so
// the heap holds O(N) live entries; dead ones are swept out by compact()
// when they outnumber the live ones, which keeps memory O(N).
#include <algorithm>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "dynamics/aligned_allocator.h"

namespace usp::dynamics
{
  enum class EventType : std::uint8_t
  {
    pair,
    wall,
    top,
    bot,
    cell
  };

  struct Event
  {
    double time;
    std::uint32_t owner;
    std::uint32_t partner;       // pair: the other shot; wall/cell: axis * 2 + (1 if upper side)
    std::uint32_t owner_count;   // owner's event counter when predicted
    std::uint32_t partner_count; // partner's counter (pair events)
    EventType type;
  };
  static_assert(sizeof(Event) == 32, "two events per cache line");

  class EventQueue
  {
  public:
    bool empty() const
    {
      return heap.empty();
    }
    std::size_t size() const
    {
      return heap.size();
    }
    const Event &top() const
    {
      return heap.front();
    }
    void push(const Event &e)
    {
      heap.push_back(e);
      std::push_heap(heap.begin(), heap.end(), Later{});
    }
    void pop()
    {
      std::pop_heap(heap.begin(), heap.end(), Later{});
      heap.pop_back();
    }
    void clear()
    {
      heap.clear();
    }
    /// Drops every entry `dead` says is stale and rebuilds the heap.
    template <class Dead>
    void compact(Dead dead)
    {
      heap.erase(std::remove_if(heap.begin(), heap.end(), dead), heap.end());
      std::make_heap(heap.begin(), heap.end(), Later{});
    }
    const std::vector<Event> &entries() const
    {
      return heap;
    }
    /// Restores entries() as saved (already a heap): a restart continues
    /// with the very same calendar.
    void assign(std::vector<Event> entries)
    {
      heap = std::move(entries);
    }

  private:
    // Ties broken by owner and type so that the order of simultaneous events
    // is reproducible whatever the heap's history.
    // A function object, not a function pointer, so that the heap
    // algorithms inline it (a pointer cost a fifth of the run time).
    struct Later
    {
      bool operator()(const Event &a, const Event &b) const
      {
        if (a.time != b.time)
          return a.time > b.time;
        if (a.owner != b.owner)
          return a.owner > b.owner;
        return a.type > b.type;
      }
    };
    std::vector<Event> heap;
  };

  /// The simulation's calendar: exactly one pending event per particle
  /// (its earliest prediction, +inf if none). The event times are kept in
  /// groups of 8 consecutive particles (one cache line); a tournament tree,
  /// a complete binary tree over P >= n/8 leaves (leaf P + g is group g),
  /// holds in each node the earliest event below it. Setting a particle's
  /// event takes the minimum of its group (three rounds of pairwise
  /// selection, no branch) and walks from the group's leaf towards the
  /// root, stopping at the first node that does not change: no stale
  /// entries, no sweeping, memory O(N), and a tree 8x smaller than one leaf
  /// per particle (at N = 32000: 128 kB instead of 1 MB, so that it stays in
  /// the cache). Ties are broken by particle index, a total order: the order
  /// of simultaneous events does not depend on the tree's history (a
  /// restart rebuilds the tree from the pending events alone).
  class ParticleCalendar
  {
  public:
    void reset(std::size_t n)
    {
      pending.resize(n);
      for (std::size_t i = 0; i < n; ++i)
        pending[i] = Event{never, static_cast<std::uint32_t>(i), 0, 0, 0, EventType::cell};
      rebuild();
    }
    std::size_t size() const
    {
      return pending.size();
    }
    bool empty() const
    {
      return pending.empty() || !(tree[1].time < never);
    }
    /// The earliest pending event (not empty()).
    const Event &top() const
    {
      return pending[tree[1].who];
    }
    /// The owner of top(), read from the tree alone (not from the pending
    /// event, a cache miss at large N): its data can be requested first.
    std::uint32_t top_owner() const
    {
      return tree[1].who;
    }
    /// The partner of top() if a pair event, else its owner; from the tree
    /// alone likewise (the partner's data is requested with the owner's).
    std::uint32_t top_partner() const
    {
      return tree[1].partner;
    }
    /// Requests the memory set(i) will write (its pending event and group).
    void prefetch(std::uint32_t i) const
    {
#if defined(__GNUC__)
      __builtin_prefetch(&pending[i], 1);
      __builtin_prefetch(&groups[i / 8], 1);
#endif
    }
    void set(const Event &e)
    {
      pending[e.owner] = e;
      update(e.owner);
    }
    void cancel(std::uint32_t i)
    {
      pending[i].time = never;
      update(i);
    }
    /// Pending events by particle (time +inf: none).
    const AlignedVector<Event> &entries() const
    {
      return pending;
    }
    void assign(const std::vector<Event> &events)
    {
      pending.assign(events.begin(), events.end());
      rebuild();
    }

  private:
    static constexpr double never = std::numeric_limits<double>::infinity();
    struct Node
    {
      double time;
      std::uint32_t who;
      std::uint32_t partner; // pair: the partner, else who (top_partner)
      bool operator==(const Node &o) const
      {
        return time == o.time && who == o.who && partner == o.partner;
      }
    };
    // Node of particle i's pending event.
    Node node(std::uint32_t i, double time) const
    {
      const Event &e = pending[i];
      return Node{time, i, e.type == EventType::pair ? e.partner : i};
    }
    struct alignas(64) Group
    {
      double time[8];
    };
    // The earliest of group g (ties: the lower index).
    Node group_minimum(std::size_t g) const
    {
      const double *t = groups[g].time;
      double m[4];
      unsigned k[4];
      for (unsigned a = 0; a < 4; ++a)
        {
          const bool right = t[2 * a + 1] < t[2 * a];
          m[a]             = right ? t[2 * a + 1] : t[2 * a];
          k[a]             = 2 * a + (right ? 1u : 0u);
        }
      for (unsigned a = 0; a < 2; ++a)
        {
          const bool right = m[2 * a + 1] < m[2 * a];
          m[a]             = right ? m[2 * a + 1] : m[2 * a];
          k[a]             = right ? k[2 * a + 1] : k[2 * a];
        }
      const bool right = m[1] < m[0];
      return node(static_cast<std::uint32_t>(8 * g + (right ? k[1] : k[0])), right ? m[1] : m[0]);
    }
    void rebuild()
    {
      const std::size_t n_groups = (pending.size() + 7) / 8;
      groups.assign(std::max<std::size_t>(n_groups, 1), Group{});
      for (Group &g : groups)
        std::fill(g.time, g.time + 8, never);
      for (std::size_t i = 0; i < pending.size(); ++i)
        groups[i / 8].time[i % 8] = pending[i].time;
      leaves = 1;
      while (leaves < std::max<std::size_t>(n_groups, 2))
        leaves *= 2;
      tree.assign(2 * leaves, Node{never, 0, 0});
      for (std::size_t g = 0; g < leaves; ++g)
        tree[leaves + g] =
          8 * g < pending.size()
            ? group_minimum(g)
            : Node{never, static_cast<std::uint32_t>(8 * g), static_cast<std::uint32_t>(8 * g)};
      for (std::size_t k = leaves - 1; k >= 1; --k)
        tree[k] = tree[2 * k + 1].time < tree[2 * k].time ? tree[2 * k + 1] : tree[2 * k];
    }
    void update(std::uint32_t i)
    {
      // Every winner of a left subtree has a smaller index than any of the
      // right one, so the right child wins only if strictly earlier; the
      // walk stops at the first node that does not change (the ones above
      // then do not change either).
      groups[i / 8].time[i % 8] = pending[i].time;
      const Node leaf           = group_minimum(i / 8);
      std::size_t k             = leaves + i / 8;
      if (leaf == tree[k])
        return;
      tree[k] = leaf;
      for (k >>= 1; k >= 1; k >>= 1)
        {
          const std::size_t right = tree[2 * k + 1].time < tree[2 * k].time ? 1 : 0;
          const Node winner       = tree[2 * k + right];
          if (winner == tree[k])
            break;
          tree[k] = winner;
        }
    }
    AlignedVector<Event> pending; // 32 bytes each: on a cache line, never across two
    std::vector<Group> groups;
    std::vector<Node> tree;
    std::size_t leaves = 1;
  };
} // namespace usp::dynamics
