#include "dentibot/firmware/canal_file.h"

#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace dentibot::firmware {

bool checkCanalModel(const control::CanalModel& m, char* error, std::size_t cap) {
  const auto bad = [&](const char* why) {
    std::snprintf(error, cap, "%s", why);
    return false;
  };
  if (m.name[0] == '\0' || std::memchr(m.name, '\0', sizeof m.name) == nullptr) return bad("no name, or longer than 15 characters");
  if (!(m.length_mm >= 1.0 && m.length_mm <= 40.0)) return bad("canal length outside [1, 40] mm");
  if (!(m.apex_radius_mm > 0.0)) return bad("apex radius must be above 0");
  if (!(m.entrance_radius_mm >= m.apex_radius_mm)) return bad("entrance radius must be at least the apex radius");
  if (!(m.entrance_radius_mm < 5.0)) return bad("entrance radius of 5 mm or more");
  if (!(m.radius_exponent >= 0.5 && m.radius_exponent <= 6.0)) return bad("radius exponent outside [0.5, 6]");
  for (double c : m.g)
    if (!std::isfinite(c)) return bad("non-finite coefficient in x(z)");
  for (double c : m.h)
    if (!std::isfinite(c)) return bad("non-finite coefficient in y(z)");
  // The path within 10 mm of the axis over the canal's depth.
  for (int i = 0; i <= 40; ++i) {
    const double z = m.length_mm * 1e-3 * i / 40.0;
    const control::Vec3 c = m.centre(z);
    if (!c.allFinite() || std::hypot(c.x(), c.y()) > 10e-3) return bad("the central path leaves 10 mm around the axis");
  }
  return true;
}

bool loadCanalFile(const char* path, control::CanalModel& model, char* error, std::size_t cap) {
  struct stat st {};
  if (::stat(path, &st) != 0) {
    std::snprintf(error, cap, "%s: %s", path, std::strerror(errno));
    return false;
  }
  if (!S_ISREG(st.st_mode) || st.st_size > (1 << 20)) {
    std::snprintf(error, cap, "%s: not a regular file of at most 1 MiB", path);
    return false;
  }
  std::FILE* in = std::fopen(path, "r");
  if (in == nullptr) {
    std::snprintf(error, cap, "%s: %s", path, std::strerror(errno));
    return false;
  }
  // Lines of any length: a model line is short, so a longer one is malformed.
  char line[1024];
  std::size_t len = 0;
  bool too_long = false, found = false, done = false;
  int number = 0;
  for (int ch = 0; !done;) {
    ch = std::fgetc(in);
    if (ch != '\n' && ch != EOF) {
      if (len + 1 < sizeof line) {
        line[len++] = static_cast<char>(ch);
      } else {
        too_long = true;
      }
      continue;
    }
    ++number;
    line[len] = '\0';
    const char* p = line;
    while (*p == ' ' || *p == '\t' || *p == '\r') ++p;
    if (*p != '#' && *p != '\0') {
      if (too_long || !control::parseCanalModel(line, model)) {
        std::snprintf(error, cap, "%s:%d: %s", path, number, too_long ? "line too long for a canal model" : "malformed canal model line");
        std::fclose(in);
        return false;
      }
      found = true;
      done = true;
    } else if (too_long && *p != '#') {
      std::snprintf(error, cap, "%s:%d: line too long for a canal model", path, number);
      std::fclose(in);
      return false;
    }
    len = 0;
    too_long = false;
    if (ch == EOF) done = true;
  }
  std::fclose(in);
  if (!found) {
    std::snprintf(error, cap, "%s: no canal model in it", path);
    return false;
  }
  char why[128];
  if (!checkCanalModel(model, why, sizeof why)) {
    std::snprintf(error, cap, "%s: %s: %s", path, model.name, why);
    return false;
  }
  return true;
}

}  // namespace dentibot::firmware
