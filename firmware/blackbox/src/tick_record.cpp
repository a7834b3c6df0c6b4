#include "dentibot/firmware/blackbox/tick_record.h"

#include <zlib.h>

#include <cinttypes>
#include <cstdio>
#include <type_traits>

#include "dentibot/firmware/le_bytes.h"

namespace dentibot::firmware::blackbox {

namespace {

// The visitors of visitTick: count (without allocating: the record's size
// is asked for at start-up inside runs that must not allocate), write,
// read; Layout below gives the names and places, for tools.
struct Counter {
  std::size_t n = 0;
  void u8(const char*, const char*, const std::uint8_t&) { n += 1; }
  void u16(const char*, const char*, const std::uint16_t&) { n += 2; }
  void u32(const char*, const char*, const std::uint32_t&) { n += 4; }
  void u64(const char*, const char*, const std::uint64_t&) { n += 8; }
  void i16(const char*, const char*, const std::int16_t&) { n += 2; }
  void i32(const char*, const char*, const std::int32_t&) { n += 4; }
  void i64(const char*, const char*, const std::int64_t&) { n += 8; }
  void f64(const char*, const char*, const double&) { n += 8; }
  void f64s6(const char*, const char*, const std::array<double, 6>&) { n += 48; }
  void flag(const char*, const char*, const bool&) { n += 1; }
  template <typename E>
  void enum8(const char*, const char*, const E&) {
    static_assert(sizeof(E) == 1);
    n += 1;
  }
};

struct Writer {
  LeWriter w;
  void u8(const char*, const char*, std::uint8_t v) { w.u8(v); }
  void u16(const char*, const char*, std::uint16_t v) { w.u16(v); }
  void u32(const char*, const char*, std::uint32_t v) { w.u32(v); }
  void u64(const char*, const char*, std::uint64_t v) { w.u64(v); }
  void i16(const char*, const char*, std::int16_t v) { w.i16(v); }
  void i32(const char*, const char*, std::int32_t v) { w.i32(v); }
  void i64(const char*, const char*, std::int64_t v) { w.i64(v); }
  void f64(const char*, const char*, double v) { w.f64(v); }
  void f64s6(const char*, const char*, const std::array<double, 6>& v) { w.f64s(v); }
  void flag(const char*, const char*, bool v) { w.u8(v ? 1 : 0); }
  template <typename E>
  void enum8(const char*, const char*, E v) {
    w.u8(static_cast<std::uint8_t>(static_cast<std::underlying_type_t<E>>(v)));
  }
};

struct Reader {
  LeReader r;
  void u8(const char*, const char*, std::uint8_t& v) { v = r.u8(); }
  void u16(const char*, const char*, std::uint16_t& v) { v = r.u16(); }
  void u32(const char*, const char*, std::uint32_t& v) { v = r.u32(); }
  void u64(const char*, const char*, std::uint64_t& v) { v = r.u64(); }
  void i16(const char*, const char*, std::int16_t& v) { v = r.i16(); }
  void i32(const char*, const char*, std::int32_t& v) { v = r.i32(); }
  void i64(const char*, const char*, std::int64_t& v) { v = r.i64(); }
  void f64(const char*, const char*, double& v) { v = r.f64(); }
  void f64s6(const char*, const char*, std::array<double, 6>& v) { r.f64s(v); }
  void flag(const char*, const char*, bool& v) { v = r.u8() != 0; }
  template <typename E>
  void enum8(const char*, const char*, E& v) {
    v = static_cast<E>(static_cast<std::underlying_type_t<E>>(r.u8()));
  }
};

// The layout, field by field.
struct Layout {
  using Type = TickField::Type;
  std::vector<TickField> fields;
  std::size_t at = sizeof kTickMagic;

  void add(const char* group, const char* name, Type t, std::size_t n) {
    fields.push_back(TickField{*group == '\0' ? std::string(name) : std::string(group) + "." + name, t, at, n});
    at += n;
  }
  void u8(const char* g, const char* n, const std::uint8_t&) { add(g, n, Type::kU8, 1); }
  void u16(const char* g, const char* n, const std::uint16_t&) { add(g, n, Type::kU16, 2); }
  void u32(const char* g, const char* n, const std::uint32_t&) { add(g, n, Type::kU32, 4); }
  void u64(const char* g, const char* n, const std::uint64_t&) { add(g, n, Type::kU64, 8); }
  void i16(const char* g, const char* n, const std::int16_t&) { add(g, n, Type::kI16, 2); }
  void i32(const char* g, const char* n, const std::int32_t&) { add(g, n, Type::kI32, 4); }
  void i64(const char* g, const char* n, const std::int64_t&) { add(g, n, Type::kI64, 8); }
  void f64(const char* g, const char* n, const double&) { add(g, n, Type::kF64, 8); }
  void f64s6(const char* g, const char* n, const std::array<double, 6>&) {
    for (int i = 0; i < 6; ++i) add(g, (std::string(n) + "_" + std::to_string(i)).c_str(), Type::kF64, 8);
  }
  void flag(const char* g, const char* n, const bool&) { add(g, n, Type::kFlag, 1); }
  template <typename E>
  void enum8(const char* g, const char* n, const E&) {
    add(g, n, Type::kU8, 1);
  }
};


void vec(LeWriter& w, const control::Vec6& v) {
  for (int i = 0; i < 6; ++i) w.f64(v[i]);
}

}  // namespace

const char* toString(TickField::Type t) {
  switch (t) {
    case TickField::Type::kU8: return "u8";
    case TickField::Type::kU16: return "u16";
    case TickField::Type::kU32: return "u32";
    case TickField::Type::kU64: return "u64";
    case TickField::Type::kI16: return "i16";
    case TickField::Type::kI32: return "i32";
    case TickField::Type::kI64: return "i64";
    case TickField::Type::kF64: return "f64";
    case TickField::Type::kFlag: return "bool";
  }
  return "?";
}

std::vector<TickField> tickFieldLayout() {
  Layout l;
  const TickRecord r;
  visitTick(l, r);
  return l.fields;
}

std::uint32_t crc32Of(const std::uint8_t* p, std::size_t n) {
  return static_cast<std::uint32_t>(crc32(crc32(0L, Z_NULL, 0), p, static_cast<uInt>(n)));
}

std::size_t tickRecordSize() {
  static const std::size_t size = [] {
    Counter c;
    const TickRecord r;
    visitTick(c, r);
    return sizeof kTickMagic + c.n + 4;
  }();
  return size;
}

std::string fieldValue(const std::uint8_t* encoded, const TickField& f) {
  LeReader r(encoded + f.offset);
  char b[48];
  switch (f.type) {
    case TickField::Type::kU8: std::snprintf(b, sizeof b, "%u", static_cast<unsigned>(r.u8())); break;
    case TickField::Type::kFlag: std::snprintf(b, sizeof b, "%u", r.u8() != 0 ? 1u : 0u); break;
    case TickField::Type::kU16: std::snprintf(b, sizeof b, "%u", static_cast<unsigned>(r.u16())); break;
    case TickField::Type::kU32: std::snprintf(b, sizeof b, "%" PRIu32, r.u32()); break;
    case TickField::Type::kU64: std::snprintf(b, sizeof b, "%" PRIu64, r.u64()); break;
    case TickField::Type::kI16: std::snprintf(b, sizeof b, "%d", static_cast<int>(r.i16())); break;
    case TickField::Type::kI32: std::snprintf(b, sizeof b, "%" PRId32, r.i32()); break;
    case TickField::Type::kI64: std::snprintf(b, sizeof b, "%" PRId64, r.i64()); break;
    case TickField::Type::kF64: std::snprintf(b, sizeof b, "%.17g", r.f64()); break;
  }
  return b;
}

void encodeTick(const TickRecord& record, std::uint8_t* out) {
  for (std::size_t i = 0; i < sizeof kTickMagic; ++i) out[i] = kTickMagic[i];
  Writer w{LeWriter(out + sizeof kTickMagic)};
  visitTick(w, record);
  const std::size_t n = static_cast<std::size_t>(w.w.position() - out);
  LeWriter(out + n).u32(crc32Of(out, n));
}

const char* toString(TickDecode d) {
  switch (d) {
    case TickDecode::kOk: return "ok";
    case TickDecode::kBadMagic: return "not a tick record (magic)";
    case TickDecode::kBadCrc: return "CRC-32 mismatch";
  }
  return "unknown";
}

TickDecode decodeTick(const std::uint8_t* in, TickRecord& out) {
  for (std::size_t i = 0; i < sizeof kTickMagic; ++i) {
    if (in[i] != kTickMagic[i]) return TickDecode::kBadMagic;
  }
  const std::size_t n = tickRecordSize() - 4;
  if (LeReader(in + n).u32() != crc32Of(in, n)) return TickDecode::kBadCrc;
  Reader r{LeReader(in + sizeof kTickMagic)};
  visitTick(r, out);
  return TickDecode::kOk;
}

std::uint32_t digest(const ControllerRecord& c) {
  std::uint8_t buf[512];
  LeWriter w(buf);
  w.u64(c.tick);
  w.i64(c.t_ns);
  vec(w, c.p_meas);
  vec(w, c.error);
  vec(w, c.twist_F);
  for (int i = 0; i < control::kArmJoints; ++i) w.f64(c.qdot[i]);
  vec(w, c.p_adm);
  vec(w, c.wrench_F);
  w.u8(c.ptm_status);
  w.u8(c.ptm_iterations);
  w.u8(static_cast<std::uint8_t>(c.verdict));
  w.u8(static_cast<std::uint8_t>(c.reason));
  w.u8(c.rate_limited ? 1 : 0);
  w.f64(c.condition);
  w.u8(static_cast<std::uint8_t>(c.state));
  w.u8(static_cast<std::uint8_t>(c.transition));
  w.f64(c.depth);
  w.f64(c.desired_force);
  w.f64(c.spin_rpm);
  w.u8(c.apex_warning ? 1 : 0);
  w.f64s(c.q_rad);
  w.u8(c.pose_valid ? 1 : 0);
  w.i64(c.arm_age_ns);
  w.i64(c.pots_age_ns);
  w.i64(c.wrench_age_ns);
  w.u8(c.handpiece_read ? 1 : 0);
  w.f64(c.handpiece_speed_rpm);
  w.f64(c.handpiece_torque_nm);
  w.i64(c.prev_wake_latency_ns);
  w.i64(c.prev_tick_work_ns);
  return crc32Of(buf, static_cast<std::size_t>(w.position() - buf));
}

}  // namespace dentibot::firmware::blackbox
