#include "dentibot/cli/options.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>

namespace dentibot::cli {

namespace {

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

bool decimalFloat(const std::string& t, double& v) {
  if (t.empty()) return false;
  // Digits, one point, an exponent: nothing else (no hex floats, no inf/nan).
  for (char c : t) {
    if (!((c >= '0' && c <= '9') || c == '.' || c == 'e' || c == 'E' || c == '+' || c == '-')) return false;
  }
  char* end = nullptr;
  errno = 0;
  v = std::strtod(t.c_str(), &end);
  return end == t.c_str() + t.size() && errno != ERANGE && std::isfinite(v);
}

}  // namespace

CLI::Validator Number(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& t) -> std::string {
        double v = 0;
        if (!decimalFloat(t, v)) return "\"" + t + "\" is not a decimal number";
        if (v < lo || v > hi) return t + " is out of range [" + fmt(lo) + ", " + fmt(hi) + "]";
        return {};
      },
      "NUMBER in [" + fmt(lo) + ", " + fmt(hi) + "]");
}

CLI::Validator Integer(long long lo, long long hi) {
  return CLI::Validator(
      [lo, hi](std::string& t) -> std::string {
        std::size_t i = (!t.empty() && (t[0] == '-' || t[0] == '+')) ? 1 : 0;
        if (i == t.size()) return "\"" + t + "\" is not an integer";
        for (std::size_t k = i; k < t.size(); ++k)
          if (t[k] < '0' || t[k] > '9') return "\"" + t + "\" is not a decimal integer";
        errno = 0;
        const long long v = std::strtoll(t.c_str(), nullptr, 10);
        if (errno == ERANGE || v < lo || v > hi) {
          return t + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
        }
        // CLI11 converts with base 0: hand it no leading zeros (octal).
        t = std::to_string(v);
        return {};
      },
      "INTEGER in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

CLI::Option* addSeed(CLI::App& app, std::uint32_t& seed) {
  return app.add_option("--seed", seed, "seed of the plant's errors and noise")
      ->check(Integer(0, 4294967295LL))
      ->capture_default_str();
}

CLI::Option* addDuration(CLI::App& app, double& seconds, double max_s) {
  return app.add_option("--duration", seconds, "simulated seconds")->check(Number(0.01, max_s))->capture_default_str();
}

CLI::Option* addInsertionDepth(CLI::App& app, double& depth_m) {
  return app
      .add_option_function<double>(
          "--depth", [&depth_m](double mm) { depth_m = mm * 1e-3; },
          "insertion depth of the file tip below the canal entrance at the start, mm (negative: above it)")
      ->check(Number(-5.0, 15.0));
}

CLI::Option* addInnerRate(CLI::App& app, double& hz) {
  return app.add_option("--inner-hz", hz, "inner-loop rate, 100 or 1000 Hz")
      ->check(CLI::IsMember({"100", "1000"}))
      ->capture_default_str();
}

CLI::Option* addFlexibilityGain(CLI::App& app, double& kf_N_per_mm) {
  return app.add_option("--kf", kf_N_per_mm, "flexibility compensator gain k_f on x and y, N/mm (default: 0.8, as published)")
      ->check(Number(0.0, 10.0));
}

CLI::Option* addPoseFilter(CLI::App& app, double& theta) {
  return app
      .add_option_function<std::string>(
          "--pose-filter", [&theta](const std::string& v) { theta = v == "off" ? 0.0 : std::strtod(v.c_str(), nullptr); },
          "smoothing theta of the patient-pose filter in [0, 1), or off (the raw PTM pose, as published); default 0.9")
      ->check(CLI::IsMember({"off"}) | Number(0.0, 0.999));
}

CLI::Option* addLoopPose(CLI::App& app, bool& on_estimator) {
  return app
      .add_option_function<std::string>(
          "--loop-pose", [&on_estimator](const std::string& v) { on_estimator = v == "estimator"; },
          "the tooth pose the position loop follows: tracker (the alpha-beta filter of --pose-filter, the\n"
          "default) | estimator (the Kalman patient-pose estimator; docs/pose-estimator.md)")
      ->check(CLI::IsMember({"estimator", "tracker"}));
}

CLI::Option* addSideFriction(CLI::App& app, bool& in_chain) {
  return app
      .add_option_function<std::string>(
          "--side-friction", [&in_chain](const std::string& v) { in_chain = v == "chain"; },
          "the plant: the wall's friction on the bent file's lateral contacts reaches the handpiece through\n"
          "the feed chain's compliance, as the cutting engagement's does (chain, the default), or rigidly\n"
          "(rigid; docs/file-model.md)")
      ->check(CLI::IsMember({"rigid", "chain"}));
}

CLI::Option* addStringMeasurement(CLI::App& app, bool& cells) {
  return app
      .add_option_function<std::string>(
          "--string-measurement", [&cells](const std::string& v) { cells = v == "cells"; },
          "how the patient-pose estimator reads the strings: each string's quantiser cell (cells, the\n"
          "default) | the PTM's solved pose (pose; docs/pose-estimator.md)")
      ->check(CLI::IsMember({"pose", "cells"}));
}

namespace {
// An option given in milli-units (ms, mN*m) and kept in SI.
CLI::Option* addMilli(CLI::App& app, const std::string& name, double& si, const std::string& help, double lo,
                      double hi) {
  return app.add_option_function<double>(name, [&si](double milli) { si = milli * 1e-3; }, help)->check(Number(lo, hi));
}
// A plain number within [lo, hi].
CLI::Option* addBounded(CLI::App& app, const std::string& name, double& value, const std::string& help, double lo,
                        double hi) {
  return app.add_option(name, value, help)->check(Number(lo, hi));
}
}  // namespace

CLI::Option* addReversePrediction(CLI::App& app, double& horizon_s) {
  return addMilli(app, "--reverse-prediction", horizon_s,
                  "procedure: the state machine's predictive Reverse with this horizon, ms (default 35; 0: off, the\n"
                  "threshold alone; docs/obstruction.md)",
                  0.0, 200.0);
}

CLI::Option* addFractureLoadedTorque(CLI::App& app, double& torque_Nm) {
  return addMilli(app, "--fracture-loaded-torque", torque_Nm,
                  "procedure: the torque from which the fracture check takes the cutting file as loaded, mN*m\n"
                  "(default 1.5; docs/fracture.md)",
                  0.5, 11.0);
}

CLI::Option* addSpeedTolerance(CLI::App& app, double& tolerance) {
  return addBounded(app, "--speed-tolerance", tolerance,
                    "S3's tolerance over its limits: it freezes beyond (1 + T) times 2.5 mm/s and 1 deg/s\n"
                    "(default 0.10; docs/pose-estimator.md)",
                    0.0, 0.5);
}

CLI::Option* addSpeedSigmas(CLI::App& app, double& sigmas) {
  return addBounded(app, "--speed-sigmas", sigmas,
                    "S3 judges the pose estimator's speeds less this many of their standard deviations (default 5;\n"
                    "docs/pose-estimator.md)",
                    0.0, 10.0);
}

CLI::Option* addSensors(CLI::App& app, bool& ideal) {
  return app
      .add_option_function<std::string>(
          "--sensors", [&ideal](const std::string& v) { ideal = v == "ideal"; },
          "realistic (default) | ideal (no quantisation, noise or arm errors)")
      ->check(CLI::IsMember({"realistic", "ideal"}));
}

CLI::Option* addRig(CLI::App& app, bool& design) {
  return app
      .add_option_function<std::string>(
          "--rig", [&design](const std::string& v) { design = v == "design"; },
          "toleranced (default: built within its tolerances and calibrated, docs/calibration.md) | design (built exactly\n"
          "to the drawings and the controller given them, as the wire bench's plant and robot)")
      ->check(CLI::IsMember({"toleranced", "design"}));
}

CLI::Option* addOnOff(CLI::App& app, const std::string& name, bool& value, const std::string& help) {
  return app
      .add_option_function<std::string>(
          name, [&value](const std::string& v) { value = v == "on"; }, help + (value ? " (default on)" : " (default off)"))
      ->check(CLI::IsMember({"on", "off"}));
}

int runProgram(CLI::App& app, int argc, char** argv, const std::function<int()>& body) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    std::cout << app.help("", CLI::AppFormatMode::All);
    return 0;
  } catch (const CLI::ParseError& e) {
    std::cerr << app.get_name() << ": " << e.what() << "\n(" << app.get_name() << " --help lists the options)\n";
    return 2;
  }
  return body();
}

}  // namespace dentibot::cli
