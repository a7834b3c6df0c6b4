// libFuzzer: the canal model line parser and the safety checks on what it
// parsed (the model sets the working length).
#include <cstddef>
#include <cstdint>
#include <string>

#include "dentibot/control/canal_path.h"
#include "dentibot/firmware/canal_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string line(reinterpret_cast<const char*>(data), size);
  dentibot::control::CanalModel m;
  if (dentibot::control::parseCanalModel(line.c_str(), m)) {
    char why[128];
    if (dentibot::firmware::checkCanalModel(m, why, sizeof why)) {
      (void)dentibot::control::insertionDepth(m, dentibot::control::Vec3(0, 0, 5e-3));
      (void)m.apexDepth();
    }
  }
  return 0;
}
