// Checks the supervision GUI's screenshots (dentibot-gui --screenshots):
// for each one, that the canal and the file are visible where the window
// says it drew them (pixels of their colours in those regions, none of the
// file's colour in an empty corner), and that the state label is the state
// the black box recorded for that tick (read by dentibot-blackbox, a
// separate decoder).
//   gui_shot_check SHOTS_DIR STATES_CSV     STATES_CSV: dentibot-blackbox FILE csv --fields tick,out.state
// Exit status 0 when every check passes, 1 otherwise, 2 on bad input.
#include <QColor>
#include <QImage>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "dentibot/fsm/procedure_state_machine.h"

namespace {

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

QColor fromHex(const std::string& hex) { return QColor(QString::fromStdString("#" + hex)); }

double hueDistance(double a, double b) {
  const double d = std::fabs(a - b);
  return std::fmin(d, 360.0 - d);
}

// Pixels of roughly this colour: its hue, saturated and bright enough (the
// shading of the surfaces changes brightness, the canal's transparency
// lowers saturation).
int countLike(const QImage& img, int x0, int y0, int x1, int y1, const QColor& c, double max_hue_deg, double min_sat) {
  int n = 0;
  for (int y = std::max(0, y0); y <= std::min(img.height() - 1, y1); ++y) {
    for (int x = std::max(0, x0); x <= std::min(img.width() - 1, x1); ++x) {
      const QColor p = img.pixelColor(x, y);
      const double sat = static_cast<double>(p.hsvSaturationF()), val = static_cast<double>(p.valueF());
      const double hue = static_cast<double>(p.hsvHueF()) * 360.0, want = static_cast<double>(c.hsvHueF()) * 360.0;
      if (sat >= min_sat && val >= 0.25 && hueDistance(hue, want) <= max_hue_deg) {
        ++n;
      }
    }
  }
  return n;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: gui_shot_check SHOTS_DIR STATES_CSV\n");
    return 2;
  }
  const std::string dir = argv[1];
  std::map<unsigned long long, int> state_at;
  {
    std::ifstream states(argv[2]);
    std::string line;
    if (!std::getline(states, line) || line != "tick,out.state") {
      std::fprintf(stderr, "%s: not a tick,out.state CSV\n", argv[2]);
      return 2;
    }
    while (std::getline(states, line)) {
      const auto f = splitCsv(line);
      if (f.size() == 2) state_at[std::stoull(f[0])] = std::stoi(f[1]);
    }
  }
  std::ifstream shots(dir + "/shots.csv");
  std::string line;
  if (!std::getline(shots, line)) {
    std::fprintf(stderr, "%s/shots.csv: cannot be read\n", dir.c_str());
    return 2;
  }
  int failures = 0, rows = 0;
  auto fail = [&](const std::string& what) {
    std::printf("FAIL %s\n", what.c_str());
    ++failures;
  };
  while (std::getline(shots, line)) {
    const auto f = splitCsv(line);
    if (f.size() != 22) {
      std::fprintf(stderr, "shots.csv: a row of %zu fields: %s\n", f.size(), line.c_str());
      return 2;
    }
    ++rows;
    const std::string name = f[2];
    QImage img;
    if (!img.load(QString::fromStdString(dir + "/" + name))) {
      fail(name + ": not a readable PNG");
      continue;
    }
    img = img.convertToFormat(QImage::Format_RGB32);
    const unsigned long long tick = std::stoull(f[1]);
    const auto s = state_at.find(tick);
    if (s == state_at.end()) {
      fail(name + ": tick " + f[1] + " is not in the black box");
    } else {
      const std::string recorded = dentibot::fsm::toString(static_cast<dentibot::fsm::ProcedureState>(s->second));
      if (recorded != f[3]) fail(name + ": the state label says \"" + f[3] + "\", the black box \"" + recorded + "\"");
    }
    const int cx0 = std::stoi(f[6]), cy0 = std::stoi(f[7]), cx1 = std::stoi(f[8]), cy1 = std::stoi(f[9]);
    const int fx0 = std::stoi(f[10]) - 4, fy0 = std::stoi(f[11]) - 4, fx1 = std::stoi(f[12]) + 4, fy1 = std::stoi(f[13]) + 4;
    const QColor canal = fromHex(f[14]), file = fromHex(f[15]);
    if (cx0 < 0 || fx0 < -4) {
      fail(name + ": the canal or the file is not drawn");
      continue;
    }
    const int canal_area = (cx1 - cx0 + 1) * (cy1 - cy0 + 1);
    const int canal_px = countLike(img, cx0, cy0, cx1, cy1, canal, 20.0, 0.15);
    const int file_px = countLike(img, fx0, fy0, fx1, fy1, file, 15.0, 0.4);
    // An empty corner of the canal view (its bottom right), clear of both.
    const int ex1 = std::stoi(f[19]) - 10, ey1 = std::stoi(f[20]) - 10, ex0 = ex1 - 60, ey0 = ey1 - 60;
    const bool corner_clear = (ex0 > cx1 || ex1 < cx0 || ey0 > cy1 || ey1 < cy0) && (ex0 > fx1 || ex1 < fx0 || ey0 > fy1 || ey1 < fy0);
    const int stray = corner_clear ? countLike(img, ex0, ey0, ex1, ey1, file, 15.0, 0.4) : 0;
    std::printf("%s: state %s; canal %d of %d px in its region; file %d px in its region; %d file-coloured px in an empty corner%s\n",
                name.c_str(), f[3].c_str(), canal_px, canal_area, file_px, stray, corner_clear ? "" : " (not checked: overlapped)");
    if (canal_px < 200 || canal_px < canal_area / 10) fail(name + ": the canal is not visible in its region");
    if (file_px < 100) fail(name + ": the file is not visible in its region");
    if (stray > 0) fail(name + ": the file's colour appears where nothing is drawn");
  }
  if (rows == 0) fail("shots.csv lists no screenshot");
  std::printf("%d screenshots, %d failures\n", rows, failures);
  return failures == 0 ? 0 : 1;
}
