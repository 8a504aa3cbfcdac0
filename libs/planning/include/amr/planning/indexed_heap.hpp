#pragma once

// Indexed binary min-heap over vertices: insert, update (either way), remove, pop, in
// O(log n). Pop is bottom-up (Floyd: the hole sinks to a leaf along the smaller children, a
// branch-free choice, and the last entry rises from there: half the comparisons), and
// replaceTop() pops and pushes in one step. The heap keeps each vertex's place (its handle) in
// its own flat array, 4 bytes per vertex; membership is checked against the heap itself
// (handle < size and the entry names the vertex), so a new search is clear() alone: handles
// are never reset.

#include <bit>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "amr/planning/grid_graph.hpp"

namespace amr::planning {

/// Lexicographic two-part key (D* Lite's [k1, k2]; A* uses [f, h]). Both parts are >= 0 (or
/// +inf, never NaN), whose IEEE bit patterns order as the values do, so the comparison is one
/// unsigned 64-bit compare without branches.
struct Key {
  float k1 = kInfinity;
  float k2 = kInfinity;
  std::uint64_t packed() const {
    return (static_cast<std::uint64_t>(std::bit_cast<std::uint32_t>(k1)) << 32U) |
           std::bit_cast<std::uint32_t>(k2);
  }
  bool operator<(const Key& o) const { return packed() < o.packed(); }
};

class IndexedHeap {
 public:
  explicit IndexedHeap(std::size_t vertices) : handles_(vertices, kNoCell) {}

  struct Entry {
    Key key;
    CellIndex cell = kNoCell;
  };

  void reserve(std::size_t entries) { heap_.reserve(entries); }
  void clear() { heap_.clear(); }
  bool empty() const { return heap_.empty(); }
  std::size_t size() const { return heap_.size(); }
  /// Bytes held by the entries and the handles.
  std::size_t memoryBytes() const {
    return heap_.capacity() * sizeof(Entry) + handles_.capacity() * sizeof(std::uint32_t);
  }

  bool contains(CellIndex cell) const {
    const std::uint32_t h = handle(cell);
    return h < heap_.size() && heap_[h].cell == cell;
  }
  const Entry& top() const { return heap_.front(); }

  void push(CellIndex cell, const Key& key) {
    heap_.push_back({key, cell});
    siftUp(static_cast<std::uint32_t>(heap_.size() - 1));
  }
  /// New key for a cell in the heap.
  void update(CellIndex cell, const Key& key) {
    const std::uint32_t h = handle(cell);
    const bool up = key < heap_[h].key;
    heap_[h].key = key;
    if (up) {
      siftUp(h);
    } else {
      siftDown(h);
    }
  }
  void pushOrUpdate(CellIndex cell, const Key& key) {
    if (contains(cell)) {
      update(cell, key);
    } else {
      push(cell, key);
    }
  }
  void pop() {
    const CellIndex gone = heap_.front().cell;
    const Entry last = heap_.back();
    heap_.pop_back();
    handle(gone) = kNoCell;
    const auto n = static_cast<std::uint32_t>(heap_.size());
    if (n > 0) sinkAndRise(0, n, last);
  }
  void remove(CellIndex cell) { removeAt(handle(cell)); }
  /// A new key for every entry (key_of(cell)), then the heap order restored (Floyd's
  /// heapify, O(n)).
  template <typename KeyOf>
  void rekey(KeyOf key_of) {
    for (Entry& e : heap_)
      e.key = key_of(e.cell);
    heapify();
  }
  /// Adds a cell not in the heap without restoring the order: heapify() must follow before
  /// any other operation (bulk loading, O(1) each).
  void appendUnordered(CellIndex cell, const Key& key) {
    handle(cell) = static_cast<std::uint32_t>(heap_.size());
    heap_.push_back({key, cell});
  }
  /// Restores the heap order (Floyd, O(n)).
  void heapify() {
    const auto n = static_cast<std::uint32_t>(heap_.size());
    for (std::uint32_t h = n / 2; h-- > 0;)
      siftDown(h);
  }
  /// pop() then push(cell, key) in one sift (cell not in the heap), which stops at once when
  /// the new key is below the root's children.
  void replaceTop(CellIndex cell, const Key& key) {
    handle(heap_.front().cell) = kNoCell;
    const auto n = static_cast<std::uint32_t>(heap_.size());
    Entry* e = heap_.data();
    const Entry x{key, cell};
    if ((n < 2 || !(e[1].key < key)) && (n < 3 || !(e[2].key < key))) {
      e[0] = x;
      handle(cell) = 0;
      return;
    }
    sinkAndRise(0, n, x);
  }

 private:
  void removeAt(std::uint32_t h) {
    const std::uint32_t last = static_cast<std::uint32_t>(heap_.size() - 1);
    const CellIndex gone = heap_[h].cell;
    if (h != last) {
      const Key old = heap_[h].key;
      heap_[h] = heap_[last];
      handle(heap_[h].cell) = h;
      heap_.pop_back();
      if (heap_[h].key < old) {
        siftUp(h);
      } else {
        siftDown(h);
      }
    } else {
      heap_.pop_back();
    }
    handle(gone) = kNoCell;
  }
  // The hole at h sinks to a leaf along the smaller children (branch-free), then x rises.
  void sinkAndRise(std::uint32_t h, std::uint32_t n, const Entry& x) {
    Entry* e = heap_.data();
    std::uint32_t c = 2 * h + 1;
    while (c + 1 < n) {
      c += static_cast<std::uint32_t>(e[c + 1].key < e[c].key);
      e[h] = e[c];
      handle(e[h].cell) = h;
      h = c;
      c = 2 * h + 1;
    }
    if (c < n) {
      e[h] = e[c];
      handle(e[h].cell) = h;
      h = c;
    }
    while (h > 0) {
      const std::uint32_t parent = (h - 1) / 2;
      if (!(x.key < e[parent].key)) break;
      e[h] = e[parent];
      handle(e[h].cell) = h;
      h = parent;
    }
    e[h] = x;
    handle(x.cell) = h;
  }
  void siftUp(std::uint32_t h) {
    const Entry e = heap_[h];
    while (h > 0) {
      const std::uint32_t parent = (h - 1) / 2;
      if (!(e.key < heap_[parent].key)) break;
      heap_[h] = heap_[parent];
      handle(heap_[h].cell) = h;
      h = parent;
    }
    heap_[h] = e;
    handle(e.cell) = h;
  }
  void siftDown(std::uint32_t h) {
    const Entry e = heap_[h];
    const auto n = static_cast<std::uint32_t>(heap_.size());
    while (true) {
      std::uint32_t child = 2 * h + 1;
      if (child >= n) break;
      if (child + 1 < n && heap_[child + 1].key < heap_[child].key) ++child;
      if (!(heap_[child].key < e.key)) break;
      heap_[h] = heap_[child];
      handle(heap_[h].cell) = h;
      h = child;
    }
    heap_[h] = e;
    handle(e.cell) = h;
  }

  std::uint32_t& handle(CellIndex cell) { return handles_[cell]; }
  std::uint32_t handle(CellIndex cell) const { return handles_[cell]; }

  std::vector<Entry> heap_;
  std::vector<std::uint32_t> handles_;
};

}  // namespace amr::planning
