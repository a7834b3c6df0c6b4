// libFuzzer: the Meca500 text codecs on arbitrary bytes: the driver's reply
// and command codec, and the emulator's own request parser (what the plant's
// control port reads from any client); a response the emulator writes must
// read back whole through the driver's parser.
#include <cstddef>
#include <cstdint>

#include <cmath>
#include <string_view>

#include "dentibot/drivers/meca500_protocol.h"
#include "dentibot/sim/meca500_text.h"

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
  namespace robot = dentibot::sim::meca_text;
  robot::Request rq;
  if (robot::parseRequest(std::string_view(text, size), rq) == robot::RequestError::kNone) {
    (void)robot::isNamed(rq, "MoveJointsVel");
    char out[256];
    const std::size_t n = robot::writeStampedValues(out, sizeof out, 2210, 1000, rq.argument, rq.arguments);
    bool small = true;
    for (int i = 0; i < rq.arguments; ++i) small = small && std::fabs(rq.argument[i]) < 1e12;
    if (n > 0 && small) {
      Reply back;
      double v[9];
      int count = 0;
      if (!parseReply(out, n, back) || back.code != 2210 ||
          !parseNumbers(back.payload, back.payload_length, v, 9, count) || count != rq.arguments + 1) {
        __builtin_trap();  // the driver cannot read what the emulated robot wrote
      }
    }
  }
  return 0;
}
