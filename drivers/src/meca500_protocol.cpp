#include "dentibot/drivers/meca500_protocol.h"

#include <cctype>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace dentibot::drivers::meca {

bool isCommandError(std::uint16_t code) { return code >= 1000 && code < 2000; }
bool isStatusError(std::uint16_t code) { return code == kMotionError; }

bool parseReply(const char* m, std::size_t n, Reply& out) {
  std::size_t i = 0;
  while (i < n && m[i] != '[') ++i;  // anything before the first '[' is ignored
  if (i + 6 > n) return false;
  std::uint16_t code = 0;
  for (std::size_t k = 1; k <= 4; ++k) {
    const char c = m[i + k];
    if (c < '0' || c > '9') return false;
    code = static_cast<std::uint16_t>(code * 10 + (c - '0'));
  }
  if (m[i + 5] != ']') return false;
  i += 6;
  out.code = code;
  out.payload = m + i;
  out.payload_length = 0;
  if (i >= n) return true;  // "[CODE]" alone
  if (m[i] != '[') return false;
  std::size_t j = n;
  while (j > i + 1 && m[j - 1] != ']') --j;
  if (j <= i + 1) return false;
  out.payload = m + i + 1;
  out.payload_length = j - 1 - (i + 1);
  return true;
}

namespace {

constexpr double kPow10[] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11,
                             1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

// One decimal number in [a, b): [sign] digits [. digits] [e|E [sign] digits].
// Up to 18 significant digits are kept exactly in an integer and scaled by
// one exact power of ten (correctly rounded for the values the protocol
// carries); locale-independent, unlike strtod.
bool parseDecimal(const char* a, const char* b, double& out) {
  bool negative = false;
  if (a < b && (*a == '-' || *a == '+')) negative = *a++ == '-';
  std::uint64_t mantissa = 0;
  int digits = 0, scale = 0;
  bool any = false;
  for (; a < b && *a >= '0' && *a <= '9'; ++a, any = true) {
    if (digits < 18) {
      mantissa = mantissa * 10 + static_cast<std::uint64_t>(*a - '0');
      if (mantissa != 0) ++digits;
    } else {
      ++scale;
    }
  }
  if (a < b && *a == '.') {
    for (++a; a < b && *a >= '0' && *a <= '9'; ++a, any = true) {
      if (digits < 18) {
        mantissa = mantissa * 10 + static_cast<std::uint64_t>(*a - '0');
        if (mantissa != 0) ++digits;
        --scale;
      }
    }
  }
  if (!any) return false;
  if (a < b && (*a == 'e' || *a == 'E')) {
    ++a;
    bool eneg = false;
    if (a < b && (*a == '-' || *a == '+')) eneg = *a++ == '-';
    int e = 0;
    bool edigits = false;
    for (; a < b && *a >= '0' && *a <= '9'; ++a, edigits = true) e = e < 1000 ? e * 10 + (*a - '0') : e;
    if (!edigits) return false;
    scale += eneg ? -e : e;
  }
  if (a != b) return false;
  double v = static_cast<double>(mantissa);
  if (scale < 0) {
    v = -scale <= 22 ? v / kPow10[-scale] : v * std::pow(10.0, scale);
  } else if (scale > 0) {
    v = scale <= 22 ? v * kPow10[scale] : v * std::pow(10.0, scale);
  }
  if (!std::isfinite(v)) return false;
  out = negative ? -v : v;
  return true;
}

}  // namespace

bool parseNumbers(const char* text, std::size_t length, double* values, int max_values, int& count) {
  count = 0;
  if (length == 0) return true;
  const char* p = text;
  const char* end = text + length;
  for (;;) {
    const char* q = p;
    while (q < end && *q != ',') ++q;
    const char* a = p;
    const char* b = q;
    while (a < b && *a == ' ') ++a;
    while (b > a && b[-1] == ' ') --b;
    if (count >= max_values || !parseDecimal(a, b, values[count])) return false;
    ++count;
    if (q == end) return true;
    p = q + 1;
    if (p == end) return false;  // trailing comma
  }
}

bool parseStatusRobot(const Reply& r, StatusRobot& out) {
  if (r.code != kStatusRobot) return false;
  double v[7];
  int n = 0;
  if (!parseNumbers(r.payload, r.payload_length, v, 7, n) || n != 7) return false;
  bool* flags[7] = {&out.activated, &out.homed,        &out.simulation,     &out.error,
                    &out.paused,    &out.end_of_block, &out.end_of_movement};
  for (int i = 0; i < 7; ++i) {
    if (v[i] != 0.0 && v[i] != 1.0) return false;
    *flags[i] = v[i] == 1.0;
  }
  return true;
}

bool parseRtJoints(const Reply& r, RtJoints& out) {
  if (r.code != kRtJointPos) return false;
  double v[7];
  int n = 0;
  if (!parseNumbers(r.payload, r.payload_length, v, 7, n) || n != 7) return false;
  // Integer microseconds that fit the stamp (a larger value would be an
  // out-of-range conversion).
  if (!(v[0] >= 0 && v[0] < 9.0e18) || v[0] != std::floor(v[0])) return false;
  out.t_us = static_cast<std::int64_t>(v[0]);
  for (std::size_t i = 0; i < 6; ++i) out.q_deg[i] = v[i + 1];
  return true;
}

bool parseCommand(const char* m, std::size_t n, Command& out) {
  out = Command{};
  std::size_t i = 0;
  while (i < n && (m[i] == ' ' || m[i] == '\n' || m[i] == '\r')) ++i;
  std::size_t k = 0;
  while (i < n && (std::isalnum(static_cast<unsigned char>(m[i])) != 0 || m[i] == '_')) {
    if (k + 1 >= Command::kMaxName) return false;
    out.name[k++] = m[i++];
  }
  if (k == 0) return false;
  while (n > i && (m[n - 1] == ' ' || m[n - 1] == '\n' || m[n - 1] == '\r')) --n;  // a newline may end it too
  if (i == n) return true;
  if (m[i] != '(' || m[n - 1] != ')') return false;
  out.has_parentheses = true;
  return parseNumbers(m + i + 1, n - 1 - (i + 1), out.args.data(), Command::kMaxArgs, out.arg_count);
}

bool commandIs(const Command& c, const char* name) {
  std::size_t i = 0;
  for (; c.name[i] != '\0' && name[i] != '\0'; ++i) {
    if (std::tolower(static_cast<unsigned char>(c.name[i])) != std::tolower(static_cast<unsigned char>(name[i]))) {
      return false;
    }
  }
  return c.name[i] == '\0' && name[i] == '\0';
}

namespace {
// Appends v with six decimals (fixed point through an integer: exact
// rounding, no locale, much cheaper than printf); false when the buffer is
// exhausted or |v| is beyond 9e12.
bool appendFixed6(char* buf, std::size_t cap, std::size_t& len, double v) {
  if (!(std::fabs(v) < 9e12)) return false;
  const auto micro = static_cast<std::int64_t>(std::llround(v * 1e6));
  std::uint64_t m = static_cast<std::uint64_t>(micro < 0 ? -micro : micro);
  char digits[24];
  int n = 0;
  for (int i = 0; i < 6; ++i, m /= 10) digits[n++] = static_cast<char>('0' + m % 10);
  digits[n++] = '.';
  do {
    digits[n++] = static_cast<char>('0' + m % 10);
    m /= 10;
  } while (m != 0);
  if (micro < 0) digits[n++] = '-';
  if (len + static_cast<std::size_t>(n) + 1 > cap) return false;
  while (n > 0) buf[len++] = digits[--n];
  buf[len] = '\0';
  return true;
}
}  // namespace

std::size_t formatNumberList(char* buf, std::size_t cap, const double* values, int count) {
  std::size_t len = 0;
  if (cap == 0) return 0;
  buf[0] = '\0';
  for (int i = 0; i < count; ++i) {
    if (i > 0) {
      if (len + 1 >= cap) return 0;
      buf[len++] = ',';
    }
    if (!appendFixed6(buf, cap, len, values[i])) return 0;
  }
  return len;
}

std::size_t formatCommand(char* buf, std::size_t cap, const char* name) {
  const int w = std::snprintf(buf, cap, "%s", name);
  return (w < 0 || static_cast<std::size_t>(w) >= cap) ? 0 : static_cast<std::size_t>(w);
}

std::size_t formatCommand(char* buf, std::size_t cap, const char* name, const double* args, int count) {
  std::size_t len = formatCommand(buf, cap, name);
  if (len == 0 || len + 1 >= cap) return 0;
  buf[len++] = '(';
  const std::size_t list = formatNumberList(buf + len, cap - len, args, count);
  if (list == 0 && count > 0) return 0;
  len += list;
  if (len + 2 > cap) return 0;
  buf[len++] = ')';
  buf[len] = '\0';
  return len;
}

std::size_t formatReply(char* buf, std::size_t cap, std::uint16_t code, const char* payload) {
  const int w = std::snprintf(buf, cap, "[%04u][%s]", static_cast<unsigned>(code), payload);
  return (w < 0 || static_cast<std::size_t>(w) >= cap) ? 0 : static_cast<std::size_t>(w);
}

std::size_t formatReplyNumbers(char* buf, std::size_t cap, std::uint16_t code, std::int64_t stamp,
                               const double* values, int count) {
  const int w = std::snprintf(buf, cap, "[%04u][%" PRId64, static_cast<unsigned>(code), stamp);
  if (w < 0 || static_cast<std::size_t>(w) >= cap) return 0;
  std::size_t len = static_cast<std::size_t>(w);
  if (count > 0) {
    if (len + 1 >= cap) return 0;
    buf[len++] = ',';
    const std::size_t list = formatNumberList(buf + len, cap - len, values, count);
    if (list == 0) return 0;
    len += list;
  }
  if (len + 2 > cap) return 0;
  buf[len++] = ']';
  buf[len] = '\0';
  return len;
}

}  // namespace dentibot::drivers::meca
