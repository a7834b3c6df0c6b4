#include "can_frame_bits.h"

namespace dentibot::canmon {

namespace {

using hal::CanFrame;

constexpr int kTrailerBits = 1 + 1 + 1 + 7 + 3;  // CRC delimiter, ACK slot, ACK delimiter, EOF, intermission

struct BitString {
  std::uint8_t bits[160] = {};
  int count = 0;
  void put(std::uint32_t value, int width) {
    for (int b = width - 1; b >= 0; --b) bits[count++] = static_cast<std::uint8_t>((value >> b) & 1U);
  }
};

bool isRemote(const CanFrame& f) { return (f.id & CanFrame::kRtrFlag) != 0; }
int dataBytes(const CanFrame& f) { return isRemote(f) ? 0 : (f.len > 8 ? 8 : f.len); }

}  // namespace

std::uint16_t canCrc15(const std::uint8_t* bits, int count) {
  std::uint16_t crc = 0;
  for (int i = 0; i < count; ++i) {
    const bool next = ((bits[i] & 1U) != 0) != (((crc >> 14) & 1U) != 0);
    crc = static_cast<std::uint16_t>((crc << 1) & 0x7FFF);
    if (next) crc ^= 0x4599;
  }
  return crc;
}

int unstuffedFrameBits(const CanFrame& frame) {
  if ((frame.id & CanFrame::kErrFlag) != 0) return 0;
  const bool extended = (frame.id & CanFrame::kEffFlag) != 0;
  return (extended ? 67 : 47) + 8 * dataBytes(frame);
}

int frameBits(const CanFrame& frame) {
  if ((frame.id & CanFrame::kErrFlag) != 0) return 0;
  const bool extended = (frame.id & CanFrame::kEffFlag) != 0;
  const std::uint32_t rtr = isRemote(frame) ? 1U : 0U;
  const std::uint32_t dlc = frame.len > 8 ? 8U : frame.len;
  BitString s;
  s.put(0, 1);  // SOF
  if (extended) {
    const std::uint32_t id = frame.id & CanFrame::kEffMask;
    s.put(id >> 18, 11);  // base id
    s.put(1, 1);          // SRR
    s.put(1, 1);          // IDE
    s.put(id & 0x3FFFF, 18);
    s.put(rtr, 1);
    s.put(0, 2);  // r1, r0
  } else {
    s.put(frame.id & CanFrame::kSffMask, 11);
    s.put(rtr, 1);
    s.put(0, 2);  // IDE, r0
  }
  s.put(dlc, 4);
  for (int b = 0; b < dataBytes(frame); ++b) s.put(frame.data[b], 8);
  s.put(canCrc15(s.bits, s.count), 15);

  int stuff = 0;
  int run = 0;
  int last = -1;
  for (int i = 0; i < s.count; ++i) {
    if (s.bits[i] == last) {
      ++run;
    } else {
      last = s.bits[i];
      run = 1;
    }
    if (run == 5) {  // the stuff bit, of the other level, starts the next run
      ++stuff;
      last = 1 - last;
      run = 1;
    }
  }
  return s.count + stuff + kTrailerBits;
}

}  // namespace dentibot::canmon
