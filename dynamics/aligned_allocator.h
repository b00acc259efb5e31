#pragma once
// A std::vector allocator whose storage starts on a cache line (64 bytes).
// The default allocator returns large blocks 16 bytes past a page start, so
// a 64-byte neighbour list or a 32-byte event then straddles two cache
// lines, and each is two misses instead of one (docs/theory_chamber.md
// section 7).
#include <cstddef>
#include <new>
#include <vector>

namespace usp::dynamics
{
  template <class T>
  struct CacheLineAllocator
  {
    using value_type                   = T;
    static constexpr std::size_t bytes = 64;
    CacheLineAllocator()               = default;
    template <class U>
    CacheLineAllocator(const CacheLineAllocator<U> &)
    {}
    T *allocate(std::size_t n)
    {
      return static_cast<T *>(::operator new(n * sizeof(T), std::align_val_t(bytes)));
    }
    void deallocate(T *p, std::size_t)
    {
      ::operator delete(p, std::align_val_t(bytes));
    }
    template <class U>
    bool operator==(const CacheLineAllocator<U> &) const
    {
      return true;
    }
    template <class U>
    bool operator!=(const CacheLineAllocator<U> &) const
    {
      return false;
    }
  };

  /// A vector on cache-line boundaries.
  template <class T>
  using AlignedVector = std::vector<T, CacheLineAllocator<T>>;
} // namespace usp::dynamics
