// The simulator's deterministic random numbers: xorshift64* (Vigna), small,
// allocation-free and identical on every platform. Each model seeds its own
// stream so that adding draws in one model does not shift another's.
#pragma once

#include <cmath>
#include <cstdint>

namespace dentibot::sim {

class Xorshift64Star {
 public:
  explicit constexpr Xorshift64Star(std::uint64_t state) : s_(state) {}

  std::uint64_t next() {
    s_ ^= s_ >> 12;
    s_ ^= s_ << 25;
    s_ ^= s_ >> 27;
    return s_ * 2685821657736338717ULL;
  }
  // Uniform in [-1, 1).
  double uniformSigned() { return static_cast<double>(next() >> 11) * (2.0 / 9007199254740992.0) - 1.0; }
  // Uniform in (0, 1).
  double uniformOpen() { return (static_cast<double>(next() >> 11) + 0.5) * (1.0 / 9007199254740992.0); }
  // Standard normal (Box-Muller).
  double gaussian() {
    const double a = uniformOpen(), b = uniformOpen();
    return std::sqrt(-2.0 * std::log(a)) * std::cos(6.283185307179586 * b);
  }

 private:
  std::uint64_t s_;
};

}  // namespace dentibot::sim
