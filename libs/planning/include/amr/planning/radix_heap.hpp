#pragma once

// Monotone radix heap over float keys (Ahuja, Mehlhorn, Orlin and Tarjan 1990): for searches
// whose popped keys never fall (A* with a consistent heuristic). Keys >= 0 order as their IEEE
// bit patterns do, so the heap buckets the uint32 bits: bucket 0 holds the keys equal to the
// last popped one, bucket i those whose highest bit differing from it is bit i - 1. Push is
// O(1); pop refills bucket 0 from the lowest nonempty bucket, and every entry moves to a lower
// bucket each time, at most 32 times: O(1) amortized against the binary heap's O(log n).
// - A key below the last popped one (float rounding of g + h, an ulp or two) is raised to it.
// - No decrease-key: the caller pushes a duplicate and skips the stale entries it pops.
// - Keys pushed equal to the last popped one pop last in, first out: in A*, the deepest vertex
//   along a tie first, much as the [f, h] tie-break of the indexed heap does.

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "amr/planning/grid_graph.hpp"

namespace amr::planning {

class RadixHeap {
 public:
  struct Entry {
    std::uint32_t key;  // bits of a float >= 0
    CellIndex cell;
  };

  void clear() {
    for (std::vector<Entry>& b : buckets_)
      b.clear();
    size_ = 0;
    last_ = 0;
  }
  bool empty() const { return size_ == 0; }
  std::size_t size() const { return size_; }
  /// Bytes held by the buckets.
  std::size_t memoryBytes() const {
    std::size_t bytes = 0;
    for (const std::vector<Entry>& b : buckets_)
      bytes += b.capacity() * sizeof(Entry);
    return bytes;
  }
  /// The last popped (or topped) key: every key in the heap is >= it.
  float lastKey() const { return std::bit_cast<float>(last_); }

  void push(CellIndex cell, float key) {
    std::uint32_t k = std::bit_cast<std::uint32_t>(key);
    if (k < last_) k = last_;
    buckets_[bucketOf(k)].push_back({k, cell});
    ++size_;
  }
  /// The entry with the smallest key (the last pushed of equal ones); the heap is not empty.
  Entry top() {
    if (buckets_[0].empty()) refill();
    return buckets_[0].back();
  }
  /// Removes top().
  void pop() {
    if (buckets_[0].empty()) refill();
    buckets_[0].pop_back();
    --size_;
  }
  /// Calls visit(entry) for every entry still queued, in no order.
  template <typename Visit>
  void forEach(Visit visit) const {
    for (const std::vector<Entry>& b : buckets_) {
      for (const Entry& e : b)
        visit(e);
    }
  }

 private:
  std::size_t bucketOf(std::uint32_t k) const {
    return static_cast<std::size_t>(std::bit_width(k ^ last_));
  }
  // Bucket 0 is empty: the smallest key of the lowest nonempty bucket becomes last_ and that
  // bucket's entries spread into lower buckets (those equal to it into bucket 0).
  void refill() {
    std::size_t i = 1;
    while (buckets_[i].empty())
      ++i;
    std::vector<Entry>& from = buckets_[i];
    std::uint32_t lo = from.front().key;
    for (const Entry& e : from)
      lo = e.key < lo ? e.key : lo;
    last_ = lo;
    for (const Entry& e : from)
      buckets_[bucketOf(e.key)].push_back(e);
    from.clear();
  }

  std::array<std::vector<Entry>, 33> buckets_;
  std::size_t size_ = 0;
  std::uint32_t last_ = 0;
};

}  // namespace amr::planning
