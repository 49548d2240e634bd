#pragma once
// Bounded single-producer / single-consumer queue on a ring preallocated at construction
// (design.md §3): the control thread pushes telemetry records, the logger thread pops them.
//
// try_push() never blocks and never allocates; when the ring is full it returns false and counts a
// drop (the control thread must not wait for the disk). try_pop() never blocks. Lock-free: one
// atomic index per side, each on its own cache line, with a cached copy of the other side's index.
// Exactly one thread may push and exactly one (other) thread may pop.

#include <atomic>
#include <cassert>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <type_traits>
#include <utility>

namespace hilstation::daemon {

template <class T>
class SpscQueue {
  static_assert(std::is_default_constructible_v<T> && std::is_move_assignable_v<T>,
                "slots are default-constructed once and move-assigned afterwards");

 public:
  // Allocates `capacity` slots now (the only allocation). Precondition: capacity >= 1.
  explicit SpscQueue(std::size_t capacity) : capacity_(capacity), slots_(new T[capacity]) {
    assert(capacity >= 1);
  }
  SpscQueue(const SpscQueue&) = delete;
  SpscQueue& operator=(const SpscQueue&) = delete;

  // Producer side. Returns false (and counts a drop) when the queue is full.
  bool try_push(const T& item) noexcept(std::is_nothrow_copy_assignable_v<T>) {
    return emplace_slot([&](T& slot) { slot = item; });
  }
  bool try_push(T&& item) noexcept(std::is_nothrow_move_assignable_v<T>) {
    return emplace_slot([&](T& slot) { slot = std::move(item); });
  }

  // Consumer side. Moves the oldest item into `out`; false if the queue is empty.
  bool try_pop(T& out) noexcept(std::is_nothrow_move_assignable_v<T>) {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head == cached_tail_) {
      cached_tail_ = tail_.load(std::memory_order_acquire);
      if (head == cached_tail_) {
        return false;
      }
    }
    out = std::move(slots_[index(head)]);
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  std::optional<T> try_pop() noexcept(
      std::is_nothrow_move_assignable_v<T>&& std::is_nothrow_default_constructible_v<T>) {
    T out{};
    if (!try_pop(out)) {
      return std::nullopt;
    }
    return out;
  }

  [[nodiscard]] std::size_t capacity() const noexcept { return capacity_; }
  // Approximate from any thread other than the two ends; exact from either end.
  [[nodiscard]] std::size_t size() const noexcept {
    const std::uint64_t tail = tail_.load(std::memory_order_acquire);
    const std::uint64_t head = head_.load(std::memory_order_acquire);
    return tail >= head ? static_cast<std::size_t>(tail - head) : 0;
  }
  [[nodiscard]] bool empty() const noexcept { return size() == 0; }
  // Items refused by try_push because the queue was full. Readable from any thread.
  [[nodiscard]] std::uint64_t dropped() const noexcept {
    return dropped_.load(std::memory_order_relaxed);
  }
  // Items accepted by try_push. Readable from any thread.
  [[nodiscard]] std::uint64_t pushed() const noexcept {
    return tail_.load(std::memory_order_relaxed);
  }

 private:
  template <class Assign>
  bool emplace_slot(Assign&& assign) {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail - cached_head_ >= capacity_) {
      cached_head_ = head_.load(std::memory_order_acquire);
      if (tail - cached_head_ >= capacity_) {
        dropped_.store(dropped_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
        return false;
      }
    }
    assign(slots_[index(tail)]);
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  [[nodiscard]] std::size_t index(std::uint64_t counter) const noexcept {
    return static_cast<std::size_t>(counter % capacity_);
  }

  const std::size_t capacity_;
  const std::unique_ptr<T[]> slots_;
  // Producer-owned line.
  alignas(64) std::atomic<std::uint64_t> tail_{0};  // next slot to write (total pushed)
  std::uint64_t cached_head_ = 0;
  std::atomic<std::uint64_t> dropped_{0};
  // Consumer-owned line.
  alignas(64) std::atomic<std::uint64_t> head_{0};  // next slot to read (total popped)
  std::uint64_t cached_tail_ = 0;
};

}  // namespace hilstation::daemon
