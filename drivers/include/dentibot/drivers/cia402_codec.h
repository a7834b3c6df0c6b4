// CANopen (CiA 301) frames for a CiA 402 drive in profile velocity mode: NMT,
// expedited SDO, the two process data objects the handpiece driver maps,
// heartbeat and EMCY. Pure: CAN frames in and out, little-endian as CANopen
// is. The bench monitor decodes with the same functions.
#pragma once

#include <cstdint>

#include "dentibot/hal/can_bus.h"

namespace dentibot::drivers::canopen {

// Function codes (COB-ID = function code + node id for the defaults).
constexpr std::uint32_t kNmtId = 0x000, kSyncId = 0x080, kEmcyBase = 0x080, kTpdo1Base = 0x180, kRpdo1Base = 0x200,
                        kSdoTxBase = 0x580 /* server -> client */, kSdoRxBase = 0x600 /* client -> server */,
                        kHeartbeatBase = 0x700;

enum class NmtCommand : std::uint8_t {
  kStart = 0x01, kStop = 0x02, kPreOperational = 0x80, kResetNode = 0x81, kResetCommunication = 0x82
};
enum class NmtState : std::uint8_t { kBootUp = 0x00, kStopped = 0x04, kOperational = 0x05, kPreOperational = 0x7F };
const char* toString(NmtState s);
const char* toString(NmtCommand c);

// CiA 402 objects used here.
constexpr std::uint16_t kControlword = 0x6040, kStatusword = 0x6041, kModesOfOperation = 0x6060,
                        kTargetVelocity = 0x60FF, kVelocityActual = 0x606C, kTorqueActual = 0x6077,
                        kProfileAcceleration = 0x6083, kProfileDeceleration = 0x6084, kQuickStopDeceleration = 0x6085,
                        kProducerHeartbeat = 0x1017, kRpdo1Comm = 0x1400, kRpdo1Map = 0x1600, kTpdo1Comm = 0x1800,
                        kTpdo1Map = 0x1A00;
constexpr std::int8_t kProfileVelocityMode = 3;

// Controlword commands of the power state machine.
constexpr std::uint16_t kCwShutdown = 0x0006, kCwSwitchOn = 0x0007, kCwEnableOperation = 0x000F,
                        kCwQuickStop = 0x0002, kCwDisableVoltage = 0x0000, kCwFaultReset = 0x0080;

hal::CanFrame nmt(NmtCommand command, std::uint8_t node);

// Expedited SDO download of 1, 2 or 4 bytes.
hal::CanFrame sdoDownload(std::uint8_t node, std::uint16_t index, std::uint8_t subindex, std::uint32_t value,
                          std::uint8_t size);
hal::CanFrame sdoUpload(std::uint8_t node, std::uint16_t index, std::uint8_t subindex);

enum class SdoReplyKind : std::uint8_t { kNone = 0, kDownloadOk, kUploadData, kAbort };
struct SdoReply {
  SdoReplyKind kind = SdoReplyKind::kNone;
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::uint32_t value = 0;       // upload data or abort code
  std::uint8_t size = 0;         // upload data bytes
};
// The server's reply on 0x580 + node; kNone for any other frame.
SdoReply decodeSdoReply(std::uint8_t node, const hal::CanFrame& frame);
const char* sdoAbortText(std::uint32_t code);

struct Rpdo1 {  // controller -> drive
  std::uint16_t controlword = 0;
  std::int32_t target_velocity = 0;
};
struct Tpdo1 {  // drive -> controller
  std::uint16_t statusword = 0;
  std::int32_t velocity_actual = 0;
  std::int16_t torque_actual = 0;  // per mille of the rated torque
};
hal::CanFrame encodeRpdo1(std::uint32_t cob_id, const Rpdo1& pdo);
bool decodeRpdo1(const hal::CanFrame& frame, Rpdo1& pdo);  // DLC 6
hal::CanFrame encodeTpdo1(std::uint32_t cob_id, const Tpdo1& pdo);
bool decodeTpdo1(const hal::CanFrame& frame, Tpdo1& pdo);  // DLC 8

struct Emergency {
  std::uint16_t error_code = 0;
  std::uint8_t error_register = 0;
  std::uint8_t vendor[5] = {};
};
bool decodeEmergency(std::uint8_t node, const hal::CanFrame& frame, Emergency& emcy);
bool decodeHeartbeat(std::uint8_t node, const hal::CanFrame& frame, NmtState& state);

// A PDO mapping entry: index << 16 | subindex << 8 | bit length.
constexpr std::uint32_t mapEntry(std::uint16_t index, std::uint8_t subindex, std::uint8_t bits) {
  return static_cast<std::uint32_t>(index) << 16 | static_cast<std::uint32_t>(subindex) << 8 | bits;
}

}  // namespace dentibot::drivers::canopen
