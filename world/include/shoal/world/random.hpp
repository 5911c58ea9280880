#pragma once
// Counter-based random numbers (docs/ARCHITECTURE.md, Determinism). A draw is a pure
// function of (run seed, node, stream, sim time, index): it does not depend
// on how many draws came before, nor on message arrival order. The mixer is
// SplitMix64's finaliser applied to a running hash of the key (a bijective,
// well-tested 64-bit mix); Gaussians come from Box-Muller on two such draws.
#include <cstdint>
#include <cstring>
#include <string_view>

#include "shoal/world/fnv1a.h"

namespace shoal::world {

// FNV-1a-64 of a name (fnv1a.h), so streams and nodes can be keyed by readable names.
constexpr std::uint64_t HashName(std::string_view s) { return shoal_fnv1a64(s.data(), s.size()); }

// The bits of a double (for hashing a state exactly: -0.0 and 0.0 differ).
inline std::uint64_t Bits(double x) {
  std::uint64_t u;
  std::memcpy(&u, &x, sizeof u);
  return u;
}

constexpr std::uint64_t Mix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// A keyed generator: Key(seed, node, stream) then Uniform/Gaussian(t, i).
class CounterRng {
 public:
  CounterRng(std::uint64_t seed, std::string_view node, std::string_view stream)
      : key_(Mix64(Mix64(seed ^ HashName(node)) ^ HashName(stream))) {}
  CounterRng(std::uint64_t seed, std::uint64_t node_id, std::uint64_t stream_id)
      : key_(Mix64(Mix64(seed ^ node_id) ^ stream_id)) {}

  // 64 random bits for counter (utime, index).
  std::uint64_t Bits(std::int64_t utime, std::uint64_t index = 0) const {
    return Mix64(Mix64(key_ ^ static_cast<std::uint64_t>(utime)) ^ index);
  }
  // Uniform in (0, 1): never exactly 0, so log() is safe.
  double Uniform(std::int64_t utime, std::uint64_t index = 0) const {
    return (static_cast<double>(Bits(utime, index) >> 11) + 0.5) * (1.0 / 9007199254740992.0);
  }
  // Standard normal (mean 0, stddev 1).
  double Gaussian(std::int64_t utime, std::uint64_t index = 0) const;

 private:
  std::uint64_t key_;
};

}  // namespace shoal::world
