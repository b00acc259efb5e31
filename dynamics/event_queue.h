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
} // namespace usp::dynamics
