// Little-endian byte writers and readers for the records the controller
// writes (telemetry datagrams, black-box records): the same bytes on every
// host. Doubles travel as their IEEE-754 bit patterns. No bounds checks: the
// caller sizes the buffer (every record is of fixed size).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace dentibot::firmware {

class LeWriter {
 public:
  explicit LeWriter(std::uint8_t* p) : p_(p) {}
  void u8(std::uint8_t v) { *p_++ = v; }
  void u16(std::uint16_t v) { bytes(v, 2); }
  void u32(std::uint32_t v) { bytes(v, 4); }
  void u64(std::uint64_t v) { bytes(v, 8); }
  void i16(std::int16_t v) { bytes(static_cast<std::uint16_t>(v), 2); }
  void i32(std::int32_t v) { bytes(static_cast<std::uint32_t>(v), 4); }
  void i64(std::int64_t v) { bytes(static_cast<std::uint64_t>(v), 8); }
  void f64(double v) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &v, sizeof bits);
    bytes(bits, 8);
  }
  void f64s(const std::array<double, 6>& v) {
    for (double x : v) f64(x);
  }
  std::uint8_t* position() const { return p_; }

 private:
  void bytes(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) *p_++ = static_cast<std::uint8_t>(v >> (8 * i));
  }
  std::uint8_t* p_;
};

class LeReader {
 public:
  explicit LeReader(const std::uint8_t* p) : p_(p) {}
  std::uint8_t u8() { return *p_++; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(bytes(2)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(bytes(4)); }
  std::uint64_t u64() { return bytes(8); }
  std::int16_t i16() { return static_cast<std::int16_t>(static_cast<std::uint16_t>(bytes(2))); }
  std::int32_t i32() { return static_cast<std::int32_t>(static_cast<std::uint32_t>(bytes(4))); }
  std::int64_t i64() { return static_cast<std::int64_t>(bytes(8)); }
  double f64() {
    const std::uint64_t bits = bytes(8);
    double v = 0;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  void f64s(std::array<double, 6>& v) {
    for (double& x : v) x = f64();
  }
  const std::uint8_t* position() const { return p_; }

 private:
  std::uint64_t bytes(int n) {
    std::uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(*p_++) << (8 * i);
    return v;
  }
  const std::uint8_t* p_;
};

}  // namespace dentibot::firmware
