#include "dentibot/drivers/cia402_codec.h"

namespace dentibot::drivers::canopen {

namespace {

void putLe(std::uint8_t* p, std::uint32_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint32_t getLe(const std::uint8_t* p, int bytes) {
  std::uint32_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}
bool isStandardData(const hal::CanFrame& f) {
  return (f.id & (hal::CanFrame::kEffFlag | hal::CanFrame::kRtrFlag | hal::CanFrame::kErrFlag)) == 0;
}

}  // namespace

const char* toString(NmtState s) {
  switch (s) {
    case NmtState::kBootUp: return "boot-up";
    case NmtState::kStopped: return "stopped";
    case NmtState::kOperational: return "operational";
    case NmtState::kPreOperational: return "pre-operational";
  }
  return "unknown";
}

const char* toString(NmtCommand c) {
  switch (c) {
    case NmtCommand::kStart: return "start";
    case NmtCommand::kStop: return "stop";
    case NmtCommand::kPreOperational: return "enter-pre-operational";
    case NmtCommand::kResetNode: return "reset-node";
    case NmtCommand::kResetCommunication: return "reset-communication";
  }
  return "unknown";
}

hal::CanFrame nmt(NmtCommand command, std::uint8_t node) {
  hal::CanFrame f;
  f.id = kNmtId;
  f.len = 2;
  f.data[0] = static_cast<std::uint8_t>(command);
  f.data[1] = node;
  return f;
}

hal::CanFrame sdoDownload(std::uint8_t node, std::uint16_t index, std::uint8_t subindex, std::uint32_t value,
                          std::uint8_t size) {
  hal::CanFrame f;
  f.id = kSdoRxBase + node;
  f.len = 8;
  // ccs 1, expedited, size indicated; n = 4 - size unused bytes.
  const std::uint8_t n = static_cast<std::uint8_t>(4 - (size == 1 || size == 2 ? size : 4));
  f.data[0] = static_cast<std::uint8_t>(0x23 | (n << 2));
  putLe(f.data + 1, index, 2);
  f.data[3] = subindex;
  putLe(f.data + 4, value, 4 - n);
  return f;
}

hal::CanFrame sdoUpload(std::uint8_t node, std::uint16_t index, std::uint8_t subindex) {
  hal::CanFrame f;
  f.id = kSdoRxBase + node;
  f.len = 8;
  f.data[0] = 0x40;
  putLe(f.data + 1, index, 2);
  f.data[3] = subindex;
  return f;
}

SdoReply decodeSdoReply(std::uint8_t node, const hal::CanFrame& f) {
  SdoReply r;
  if (!isStandardData(f) || f.id != kSdoTxBase + node || f.len != 8) return r;
  r.index = static_cast<std::uint16_t>(getLe(f.data + 1, 2));
  r.subindex = f.data[3];
  const std::uint8_t cmd = f.data[0];
  if (cmd == 0x60) {
    r.kind = SdoReplyKind::kDownloadOk;
  } else if (cmd == 0x80) {
    r.kind = SdoReplyKind::kAbort;
    r.value = getLe(f.data + 4, 4);
  } else if ((cmd & 0xE3) == 0x43) {  // scs 2, expedited, size indicated
    r.kind = SdoReplyKind::kUploadData;
    r.size = static_cast<std::uint8_t>(4 - ((cmd >> 2) & 0x3));
    r.value = getLe(f.data + 4, r.size);
  }
  return r;
}

const char* sdoAbortText(std::uint32_t code) {
  switch (code) {
    case 0x05040000: return "SDO protocol timed out";
    case 0x05040001: return "command specifier not valid";
    case 0x06010000: return "unsupported access to an object";
    case 0x06010002: return "attempt to write a read-only object";
    case 0x06020000: return "object does not exist in the object dictionary";
    case 0x06040041: return "object cannot be mapped to the PDO";
    case 0x06040042: return "the number and length of the mapped objects exceed the PDO length";
    case 0x06070010: return "data type does not match, length of service parameter does not match";
    case 0x06090011: return "sub-index does not exist";
    case 0x06090030: return "invalid value for parameter";
    case 0x06090031: return "value of parameter written too high";
    case 0x06090032: return "value of parameter written too low";
    case 0x08000000: return "general error";
    case 0x08000020: return "data cannot be transferred or stored to the application";
    case 0x08000022: return "data cannot be transferred because of the present device state";
  }
  return "unknown abort code";
}

hal::CanFrame encodeRpdo1(std::uint32_t cob_id, const Rpdo1& p) {
  hal::CanFrame f;
  f.id = cob_id;
  f.len = 6;
  putLe(f.data, p.controlword, 2);
  putLe(f.data + 2, static_cast<std::uint32_t>(p.target_velocity), 4);
  return f;
}

bool decodeRpdo1(const hal::CanFrame& f, Rpdo1& p) {
  if (!isStandardData(f) || f.len != 6) return false;
  p.controlword = static_cast<std::uint16_t>(getLe(f.data, 2));
  p.target_velocity = static_cast<std::int32_t>(getLe(f.data + 2, 4));
  return true;
}

hal::CanFrame encodeTpdo1(std::uint32_t cob_id, const Tpdo1& p) {
  hal::CanFrame f;
  f.id = cob_id;
  f.len = 8;
  putLe(f.data, p.statusword, 2);
  putLe(f.data + 2, static_cast<std::uint32_t>(p.velocity_actual), 4);
  putLe(f.data + 6, static_cast<std::uint16_t>(p.torque_actual), 2);
  return f;
}

bool decodeTpdo1(const hal::CanFrame& f, Tpdo1& p) {
  if (!isStandardData(f) || f.len != 8) return false;
  p.statusword = static_cast<std::uint16_t>(getLe(f.data, 2));
  p.velocity_actual = static_cast<std::int32_t>(getLe(f.data + 2, 4));
  p.torque_actual = static_cast<std::int16_t>(static_cast<std::uint16_t>(getLe(f.data + 6, 2)));
  return true;
}

bool decodeEmergency(std::uint8_t node, const hal::CanFrame& f, Emergency& e) {
  if (!isStandardData(f) || f.id != kEmcyBase + node || f.len != 8) return false;
  e.error_code = static_cast<std::uint16_t>(getLe(f.data, 2));
  e.error_register = f.data[2];
  for (int i = 0; i < 5; ++i) e.vendor[i] = f.data[3 + i];
  return true;
}

bool decodeHeartbeat(std::uint8_t node, const hal::CanFrame& f, NmtState& s) {
  if (!isStandardData(f) || f.id != kHeartbeatBase + node || f.len != 1) return false;
  const std::uint8_t v = f.data[0] & 0x7F;
  if (v != 0x00 && v != 0x04 && v != 0x05 && v != 0x7F) return false;
  s = static_cast<NmtState>(v);
  return true;
}

}  // namespace dentibot::drivers::canopen
