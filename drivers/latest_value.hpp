#pragma once
// Latest-value mailbox between exactly one writer thread and any number of reader threads
// (style.md §1 realtime_tools, §5 PX4 generation counters). The writer never waits; a reader
// never waits either: try_get() gives the newest complete value, or nothing if none was ever
// written (or, rarely, if the writer kept overwriting it during every bounded retry).
//
// Each value carries a generation number (1 for the first set(), +1 per set()). A reader that
// remembers the last generation it consumed can tell a fresh value from a stale one still sitting
// in the box, and trip a watchdog after N stale cycles.
//
// Implementation: a sequence lock whose payload is stored as atomic 64-bit words (release stores,
// acquire loads; cf. Boehm, "Can seqlocks get along with programming language memory models?",
// 2012), so there is no data race in the C++ sense and ThreadSanitizer can check it (no fences).
// On x86-64 these are plain moves. No locks, no allocation; readers never see a torn value.

#include <array>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <optional>
#include <type_traits>

namespace hilstation::drivers {

template <class T>
struct Versioned {
  T value{};
  std::uint64_t generation = 0;  // 1 for the first value ever set, +1 per set()
};

template <class T>
class LatestValue {
  static_assert(std::is_trivially_copyable_v<T>, "LatestValue<T> copies T as raw words");
  static_assert(std::is_default_constructible_v<T>,
                "LatestValue<T> needs a default T to copy into");

 public:
  // Bounded number of read attempts while a set() is in progress; each one costs one copy of T.
  static constexpr int kReadAttempts = 16;

  LatestValue() noexcept = default;
  LatestValue(const LatestValue&) = delete;
  LatestValue& operator=(const LatestValue&) = delete;

  // Writer side (one thread only). Wait-free, noexcept.
  void set(const T& value) noexcept {
    std::array<std::uint64_t, kWords> buffer{};
    std::memcpy(buffer.data(), &value, sizeof(T));
    const std::uint64_t seq = seq_.load(std::memory_order_relaxed);
    seq_.store(seq + 1, std::memory_order_relaxed);  // odd: write in progress
    for (std::size_t i = 0; i < kWords; ++i) {
      // Release: a reader that loads this word also sees the odd sequence stored before it.
      words_[i].store(buffer[i], std::memory_order_release);
    }
    seq_.store(seq + 2, std::memory_order_release);  // even: stable
  }

  // Reader side (any thread). Lock-free; never returns a torn value.
  [[nodiscard]] std::optional<Versioned<T>> try_get() const noexcept {
    for (int attempt = 0; attempt < kReadAttempts; ++attempt) {
      const std::uint64_t before = seq_.load(std::memory_order_acquire);
      if (before == 0) {
        return std::nullopt;  // never written
      }
      if ((before & 1U) != 0) {
        continue;  // writer in the middle of set()
      }
      std::array<std::uint64_t, kWords> buffer{};
      for (std::size_t i = 0; i < kWords; ++i) {
        // Acquire: the re-check of the sequence below cannot move above these loads.
        buffer[i] = words_[i].load(std::memory_order_acquire);
      }
      if (seq_.load(std::memory_order_relaxed) == before) {
        Versioned<T> out;
        std::memcpy(static_cast<void*>(&out.value), buffer.data(), sizeof(T));
        out.generation = before / 2;
        return out;
      }
    }
    return std::nullopt;
  }

  // The value only if it is newer than `last_generation` (the generation the caller consumed).
  [[nodiscard]] std::optional<Versioned<T>> try_get_newer(
      std::uint64_t last_generation) const noexcept {
    if (generation() <= last_generation) {
      return std::nullopt;
    }
    auto v = try_get();
    if (v && v->generation <= last_generation) {
      return std::nullopt;
    }
    return v;
  }

  // Generation of the newest completed set() (0 if none). Cheap: one atomic load.
  [[nodiscard]] std::uint64_t generation() const noexcept {
    return seq_.load(std::memory_order_acquire) / 2;
  }

 private:
  static constexpr std::size_t kWords =
      (sizeof(T) + sizeof(std::uint64_t) - 1) / sizeof(std::uint64_t);

  alignas(64) std::atomic<std::uint64_t> seq_{0};
  std::array<std::atomic<std::uint64_t>, kWords> words_{};
};

}  // namespace hilstation::drivers
