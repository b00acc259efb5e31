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
  /// (its earliest prediction, +inf if none) in a tournament tree, a complete
  /// binary tree over P >= n leaves (leaf P + i is particle i) whose inner
  /// nodes hold the earliest event below them. Setting a particle's event
  /// walks from its leaf to the root, log2 P levels reading sibling pairs
  /// that share a cache line: no stale entries, no sweeping, memory O(N).
  /// Ties are broken by particle index, a total order: the order of
  /// simultaneous events does not depend on the tree's history (a restart
  /// rebuilds the tree from the pending events alone).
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
    const std::vector<Event> &entries() const
    {
      return pending;
    }
    void assign(std::vector<Event> events)
    {
      pending = std::move(events);
      rebuild();
    }

  private:
    static constexpr double never = std::numeric_limits<double>::infinity();
    struct Node
    {
      double time;
      std::uint32_t who;
    };
    static bool earlier(const Node &a, const Node &b)
    {
      return a.time < b.time || (a.time == b.time && a.who < b.who);
    }
    void rebuild()
    {
      leaves = 1;
      while (leaves < std::max<std::size_t>(pending.size(), 2))
        leaves *= 2;
      tree.assign(2 * leaves, Node{never, 0});
      for (std::size_t k = 0; k < leaves; ++k)
        tree[leaves + k] = Node{k < pending.size() ? pending[k].time : never, static_cast<std::uint32_t>(k)};
      for (std::size_t k = leaves - 1; k >= 1; --k)
        tree[k] = earlier(tree[2 * k + 1], tree[2 * k]) ? tree[2 * k + 1] : tree[2 * k];
    }
    void update(std::uint32_t i)
    {
      std::size_t k = leaves + i;
      tree[k].time  = pending[i].time;
      for (k >>= 1; k >= 1; k >>= 1)
        {
          const Node &l = tree[2 * k], &r = tree[2 * k + 1];
          tree[k] = earlier(r, l) ? r : l;
        }
    }
    std::vector<Event> pending;
    std::vector<Node> tree;
    std::size_t leaves = 1;
  };
} // namespace usp::dynamics
