// libFuzzer: the Meca500 reply and command codec on arbitrary bytes.
#include <cstddef>
#include <cstdint>

#include "dentibot/drivers/meca500_protocol.h"

using namespace dentibot::drivers::meca;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const char* text = reinterpret_cast<const char*>(data);
  Reply r;
  if (parseReply(text, size, r)) {
    StatusRobot s;
    (void)parseStatusRobot(r, s);
    RtJoints j;
    (void)parseRtJoints(r, j);
    double v[8];
    int n = 0;
    (void)parseNumbers(r.payload, r.payload_length, v, 8, n);
  }
  Command c;
  if (parseCommand(text, size, c)) {
    char buf[160];
    (void)formatCommand(buf, sizeof buf, c.name, c.args.data(), c.arg_count);
    (void)commandIs(c, "MoveJointsVel");
  }
  return 0;
}
