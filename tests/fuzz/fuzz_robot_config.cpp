// libFuzzer: the robot's TOML configuration parser and validation.
#include <cstddef>
#include <cstdint>
#include <string>

#include "dentibot/firmware/robot/robot_config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  dentibot::firmware::robot::RobotConfig c;
  dentibot::firmware::robot::ConfigProblems p;
  (void)dentibot::firmware::robot::parseRobotConfig(text, "fuzz.toml", c, p);
  return 0;
}
