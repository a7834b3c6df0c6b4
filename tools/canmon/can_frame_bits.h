// How many bit times a classic CAN frame occupies on the wire (ISO 11898-1):
// start of frame, arbitration, control and data fields and the CRC-15 with
// their stuff bits (a complementary bit after five equal ones), then CRC
// delimiter, ACK slot and delimiter, end of frame (7) and the intermission
// (3). The bench monitor's bus load is the sum over the frames seen divided
// by the bit rate. Error frames reported by the controller are not frames
// on the wire and count 0.
#pragma once

#include <cstdint>

#include "dentibot/hal/can_bus.h"

namespace dentibot::canmon {

// The CRC-15 of CAN (polynomial 0x4599) over bits[0..count) (one bit per byte).
std::uint16_t canCrc15(const std::uint8_t* bits, int count);

// Bit times without stuff bits: 47 + 8 * DLC (standard id), 67 + 8 * DLC
// (extended id); remote frames carry no data.
int unstuffedFrameBits(const hal::CanFrame& frame);

// Bit times including the stuff bits of this frame's actual content.
int frameBits(const hal::CanFrame& frame);

}  // namespace dentibot::canmon
