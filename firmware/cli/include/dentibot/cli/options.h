// The command lines of every dentibot program: CLI11 with strict number
// checks and the options the programs share, each defined once here.
//   Number(lo, hi)   a decimal number, the whole text (no "0.5abc", no hex,
//                    no nan/inf), within [lo, hi]; the range is in the message
//   Integer(lo, hi)  decimal digits only (no "1.7", no "0x10", no octal)
// Errors name the option and the reason; runProgram() turns them into
// exit status 2 (0 for --help). Host code: exceptions are allowed here and
// never reach the controller's libraries.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <string>

namespace dentibot::cli {

CLI::Validator Number(double lo, double hi);
CLI::Validator Integer(long long lo, long long hi);

// Shared options.
CLI::Option* addSeed(CLI::App& app, std::uint32_t& seed);                 // --seed, the full unsigned 32-bit range
CLI::Option* addDuration(CLI::App& app, double& seconds, double max_s);   // --duration S, (0, max]
CLI::Option* addInsertionDepth(CLI::App& app, double& depth_m);           // --depth MM, [-5, 15] mm
CLI::Option* addInnerRate(CLI::App& app, double& hz);                     // --inner-hz 100|1000
CLI::Option* addFlexibilityGain(CLI::App& app, double& kf_N_per_mm);        // --kf N_PER_MM, [0, 10]; < 0 stays "published"
CLI::Option* addPoseFilter(CLI::App& app, double& theta);                  // --pose-filter T in [0, 0.999] | off (0)
CLI::Option* addLoopPose(CLI::App& app, bool& on_estimator);             // --loop-pose estimator | tracker
CLI::Option* addSideFriction(CLI::App& app, bool& in_chain);              // --side-friction rigid | chain
CLI::Option* addStringMeasurement(CLI::App& app, bool& cells);           // --string-measurement pose | cells
CLI::Option* addReversePrediction(CLI::App& app, double& horizon_s);       // --reverse-prediction MS, [0, 200]; < 0 stays "default"
CLI::Option* addSpeedTolerance(CLI::App& app, double& tolerance);          // --speed-tolerance T, [0, 0.5]; < 0 stays "default"
CLI::Option* addSpeedSigmas(CLI::App& app, double& sigmas);                // --speed-sigmas K, [0, 10]; < 0 stays "default"
CLI::Option* addFractureLoadedTorque(CLI::App& app, double& torque_Nm);     // --fracture-loaded-torque MNM, [0.5, 11]; < 0 stays "default"
CLI::Option* addSensors(CLI::App& app, bool& ideal);                       // --sensors realistic | ideal
CLI::Option* addRig(CLI::App& app, bool& design);                          // --rig toleranced | design
CLI::Option* addOnOff(CLI::App& app, const std::string& name, bool& value, const std::string& help);

// Parses argv with app and runs body; returns the exit status: 2 (with the
// message and a pointer to --help) on a usage error, 0 after --help.
int runProgram(CLI::App& app, int argc, char** argv, const std::function<int()>& body);

}  // namespace dentibot::cli
