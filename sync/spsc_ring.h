#pragma once
// A lock-free single-producer single-consumer ring buffer: the buffer between the paper's
// high-priority save_locations() task (producer) and the lower-priority sender task (consumer),
// which V+ synchronises with TAS. Overflow policy: TryPush on a full ring refuses the new item and
// counts it in overflows(); the producer decides what to do (the controller simulator drops the
// location and reports the count). Nothing is ever lost silently.

#include <atomic>
#include <cstddef>
#include <optional>
#include <vector>

namespace povscan::sync {

/// Fixed-capacity SPSC queue; one thread may push, one other thread may pop.
template <typename T>
class SpscRing {
 public:
  /// A ring holding up to `capacity` items.
  explicit SpscRing(size_t capacity) : slots_(capacity + 1) {}

  /// Producer: appends `item`; returns false (and counts an overflow) if the ring is full.
  bool TryPush(const T& item) {
    const size_t head = head_.load(std::memory_order_relaxed);
    const size_t next = (head + 1) % slots_.size();
    if (next == tail_.load(std::memory_order_acquire)) {
      overflows_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    slots_[head] = item;
    head_.store(next, std::memory_order_release);
    return true;
  }

  /// Consumer: removes the oldest item, or nullopt if the ring is empty.
  std::optional<T> TryPop() {
    const size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return std::nullopt;
    T item = slots_[tail];
    tail_.store((tail + 1) % slots_.size(), std::memory_order_release);
    return item;
  }

  /// Pushes refused because the ring was full.
  size_t overflows() const { return overflows_.load(std::memory_order_relaxed); }
  /// The capacity given at construction.
  size_t capacity() const { return slots_.size() - 1; }

 private:
  std::vector<T> slots_;
  alignas(64) std::atomic<size_t> head_{0};
  alignas(64) std::atomic<size_t> tail_{0};
  std::atomic<size_t> overflows_{0};
};

}  // namespace povscan::sync
