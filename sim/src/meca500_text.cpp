#include "dentibot/sim/meca500_text.h"

#include <charconv>
#include <cmath>
#include <cstring>

namespace dentibot::sim::meca_text {

namespace {

constexpr bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }
constexpr char lower(char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; }
constexpr bool isNameChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

std::string_view trimmed(std::string_view s) {
  while (!s.empty() && isBlank(s.front())) s.remove_prefix(1);
  while (!s.empty() && isBlank(s.back())) s.remove_suffix(1);
  return s;
}

// One argument field: a decimal number, optionally signed.
RequestError parseArgument(std::string_view field, double& value) {
  field = trimmed(field);
  if (!field.empty() && field.front() == '+') field.remove_prefix(1);
  if (field.empty()) return RequestError::kSyntax;
  const char* end = field.data() + field.size();
  const auto [ptr, ec] = std::from_chars(field.data(), end, value);
  if (ec != std::errc() || ptr != end) return RequestError::kSyntax;
  return std::isfinite(value) ? RequestError::kNone : RequestError::kNotFinite;
}

// Appends text at out[used]; false when it does not fit with its NUL.
bool put(char* out, std::size_t capacity, std::size_t& used, std::string_view text) {
  if (used + text.size() + 1 > capacity) return false;
  std::memcpy(out + used, text.data(), text.size());
  used += text.size();
  out[used] = '\0';
  return true;
}

bool putCode(char* out, std::size_t capacity, std::size_t& used, std::uint16_t code) {
  if (code > 9999) return false;
  const char text[6] = {'[', static_cast<char>('0' + code / 1000), static_cast<char>('0' + code / 100 % 10),
                        static_cast<char>('0' + code / 10 % 10), static_cast<char>('0' + code % 10), ']'};
  return put(out, capacity, used, std::string_view(text, sizeof text));
}

template <typename Number, typename... Format>
bool putNumber(char* out, std::size_t capacity, std::size_t& used, Number v, Format... format) {
  char text[48];
  const auto [ptr, ec] = std::to_chars(text, text + sizeof text, v, format...);
  return ec == std::errc() && put(out, capacity, used, std::string_view(text, static_cast<std::size_t>(ptr - text)));
}

bool putValues(char* out, std::size_t capacity, std::size_t& used, const double* values, int count, bool comma_first) {
  for (int i = 0; i < count; ++i) {
    if ((i > 0 || comma_first) && !put(out, capacity, used, ",")) return false;
    if (!putNumber(out, capacity, used, values[i], std::chars_format::fixed, 6)) return false;
  }
  return true;
}

}  // namespace

RequestError parseRequest(std::string_view text, Request& out) {
  out = Request{};
  text = trimmed(text);
  std::size_t n = 0;
  while (n < text.size() && isNameChar(text[n])) ++n;
  if (n == 0 || n >= Request::kNameCapacity) return RequestError::kSyntax;
  std::memcpy(out.name, text.data(), n);
  std::string_view rest = trimmed(text.substr(n));
  if (rest.empty()) return RequestError::kNone;
  if (rest.front() != '(' || rest.back() != ')') return RequestError::kSyntax;
  rest = trimmed(rest.substr(1, rest.size() - 2));
  if (rest.empty()) return RequestError::kNone;  // "Name()"
  for (;;) {
    const std::size_t comma = rest.find(',');
    if (out.arguments == Request::kMaxArguments) return RequestError::kTooManyArguments;
    const RequestError e = parseArgument(rest.substr(0, comma), out.argument[out.arguments]);
    if (e != RequestError::kNone) return e;
    ++out.arguments;
    if (comma == std::string_view::npos) return RequestError::kNone;
    rest = rest.substr(comma + 1);
  }
}

bool isNamed(const Request& request, std::string_view name) {
  const std::string_view have(request.name);
  if (have.size() != name.size()) return false;
  for (std::size_t i = 0; i < have.size(); ++i) {
    if (lower(have[i]) != lower(name[i])) return false;
  }
  return true;
}

std::size_t writeResponse(char* out, std::size_t capacity, std::uint16_t code, std::string_view payload) {
  std::size_t used = 0;
  const bool ok = putCode(out, capacity, used, code) && put(out, capacity, used, "[") &&
                  put(out, capacity, used, payload) && put(out, capacity, used, "]");
  return ok ? used : 0;
}

std::size_t writeValues(char* out, std::size_t capacity, std::uint16_t code, const double* values, int count) {
  std::size_t used = 0;
  const bool ok = putCode(out, capacity, used, code) && put(out, capacity, used, "[") &&
                  putValues(out, capacity, used, values, count, false) && put(out, capacity, used, "]");
  return ok ? used : 0;
}

std::size_t writeStampedValues(char* out, std::size_t capacity, std::uint16_t code, std::int64_t stamp,
                               const double* values, int count) {
  std::size_t used = 0;
  const bool ok = putCode(out, capacity, used, code) && put(out, capacity, used, "[") &&
                  putNumber(out, capacity, used, stamp) && putValues(out, capacity, used, values, count, true) &&
                  put(out, capacity, used, "]");
  return ok ? used : 0;
}

}  // namespace dentibot::sim::meca_text
