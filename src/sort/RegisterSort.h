#pragma once
// Register-based sort (RS), thesis section 5.3, listing 5.5: a fully unrolled insertion sort over
// a constant-size local array, so every index is a compile-time constant and the compiler can keep
// the keys in registers (or at worst in fixed stack slots) instead of indexing memory.
//
// It is an insertion network with two kinds of conditionals:
//  - outer ones on n, so a list shorter than kMax runs only the first n - 1 insertions (no
//    padding, the network shrinks to the list);
//  - inner early exits, so each insertion stops swapping once its key is in place.
// BMA instantiates it per depth-complexity interval (kMax = 8, 16, 32), so a pixel pays only for
// its interval's maximum, and blockSort's scalar path uses registerSort<32> for each block.
#include <cstdint>
#include <utility>

namespace deepimage::sort {

namespace detail {

// Inserts r[kJ] into the sorted r[0, kJ) by adjacent swaps, stopping at the first pair already in
// order (listing 5.5's "not in order, so continue"). The recursion nests each next compare inside
// the previous swap, which is exactly the listing's shape once inlined.
template <int kJ>
[[gnu::always_inline]] inline void rsInsert(uint64_t* r) {
  if constexpr (kJ > 0) {
    if (r[kJ - 1] > r[kJ]) {
      std::swap(r[kJ - 1], r[kJ]);
      rsInsert<kJ - 1>(r);
    }
  }
}

// The outer conditionals: insertion kJ + 1 runs only if that key exists; && stops the fold at the
// first missing key, so a short list skips every later test.
template <int... kJ>
[[gnu::always_inline]] inline void rsNetwork(uint64_t* r, int n,
                                             std::integer_sequence<int, kJ...>) {
  (void)((n > kJ + 1 && (rsInsert<kJ + 1>(r), true)) && ...);
}

template <int... kI>
[[gnu::always_inline]] inline void rsLoad(uint64_t* r, const uint64_t* keys, int n,
                                          std::integer_sequence<int, kI...>) {
  (void)((kI < n && (r[kI] = keys[kI], true)) && ...);
}

template <int... kI>
[[gnu::always_inline]] inline void rsStore(const uint64_t* r, uint64_t* keys, int n,
                                           std::integer_sequence<int, kI...>) {
  (void)((kI < n && (keys[kI] = r[kI], true)) && ...);
}

}  // namespace detail

// Sorts keys[0, n) ascending, 0 <= n <= kMax. Any uint64_t values.
template <int kMax>
inline void registerSort(uint64_t* keys, int n) {
  static_assert(kMax >= 1 && kMax <= 64, "RS is meant for register-sized lists");
  // Zeroed so the compiler sees no read of an unset slot; slots >= n are never compared.
  uint64_t r[kMax] = {};
  detail::rsLoad(r, keys, n, std::make_integer_sequence<int, kMax>());
  detail::rsNetwork(r, n, std::make_integer_sequence<int, kMax - 1>());
  detail::rsStore(r, keys, n, std::make_integer_sequence<int, kMax>());
}

}  // namespace deepimage::sort
