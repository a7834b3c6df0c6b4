#include "dentibot/drivers/string_pot_calibration.h"

#include <cmath>

namespace dentibot::drivers {

std::array<PotFit, hal::kAdcChannels> fitPotCalibration(const PotCalibrationPoint* p, std::size_t n) {
  std::array<PotFit, hal::kAdcChannels> fits{};
  for (int s = 0; s < hal::kAdcChannels; ++s) {
    PotFit& f = fits[static_cast<std::size_t>(s)];
    // Centred sums: numerically sound for volts around a large offset.
    double mv = 0, ml = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (p[i].string != s) continue;
      ++f.points;
      mv += p[i].volts;
      ml += p[i].length_m;
    }
    if (f.points < 2) continue;
    mv /= f.points;
    ml /= f.points;
    double svv = 0, svl = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (p[i].string != s) continue;
      svv += (p[i].volts - mv) * (p[i].volts - mv);
      svl += (p[i].volts - mv) * (p[i].length_m - ml);
    }
    if (!(svv > 1e-12)) continue;
    f.metres_per_volt = svl / svv;
    f.fixed_length_m = ml - f.metres_per_volt * mv;
    double ss = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (p[i].string != s) continue;
      const double r = p[i].length_m - (f.fixed_length_m + f.metres_per_volt * p[i].volts);
      ss += r * r;
      f.max_residual_m = std::fmax(f.max_residual_m, std::fabs(r));
    }
    f.rms_residual_m = std::sqrt(ss / f.points);
    f.ok = std::isfinite(f.metres_per_volt) && std::isfinite(f.fixed_length_m);
  }
  return fits;
}

}  // namespace dentibot::drivers
