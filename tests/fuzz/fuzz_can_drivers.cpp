// libFuzzer: the ATI NETCANOEM and CiA 402 drivers and their codecs, and the
// SocketCAN error-frame decoder, fed CAN frames cut from the input (16-byte
// struct can_frame records), time advancing 10 ms per tick.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "dentibot/drivers/ati_netcan_driver.h"
#include "dentibot/drivers/can_error_frame.h"
#include "dentibot/drivers/cia402_codec.h"
#include "dentibot/drivers/cia402_handpiece.h"

#include "manual_clock.h"

namespace {
using namespace dentibot;

using Clock = test_support::ManualClock;

struct ReplayBus final : hal::CanBus {
  const std::uint8_t* data = nullptr;
  std::size_t size = 0, pos = 0;
  int per_tick = 0;
  hal::CanIoResult send(const hal::CanFrame&) override { return hal::CanIoResult::kOk; }
  hal::CanIoResult receive(hal::CanFrame& f, hal::TimeNs) override {
    if (pos + 16 > size || per_tick <= 0) return hal::CanIoResult::kWouldBlock;
    --per_tick;
    std::memcpy(&f.id, data + pos, 4);
    f.len = data[pos + 4];
    if (f.len > 8) f.len = 8;  // the transport refuses longer records
    std::memcpy(f.data, data + pos + 8, 8);
    pos += 16;
    const drivers::canerr::ErrorFrameInfo e = drivers::canerr::decode(f);
    char text[256];
    (void)drivers::canerr::describe(e, text, sizeof text);
    (void)drivers::canerr::nextBusState(drivers::canerr::BusState::kErrorActive, e);
    drivers::canopen::Tpdo1 t;
    (void)drivers::canopen::decodeTpdo1(f, t);
    (void)drivers::canopen::decodeSdoReply(1, f);
    return hal::CanIoResult::kOk;
  }
  hal::CanBusCounters counters() const override { return {}; }
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Clock clock;
  ReplayBus ati_bus, drive_bus;
  ati_bus.data = drive_bus.data = data;
  ati_bus.size = drive_bus.size = size;
  drivers::AtiNetCanDriver ati(ati_bus, clock, drivers::AtiDriverConfig{});
  drivers::Cia402Handpiece hp(drive_bus, clock, drivers::Cia402Config{});
  hal::WrenchSample w;
  hal::HandpieceState h;
  for (int k = 0; k < 300 && (ati_bus.pos + 16 <= size || drive_bus.pos + 16 <= size); ++k) {
    ati_bus.per_tick = drive_bus.per_tick = 4;
    clock.t += 10'000'000;
    (void)ati.requestSample();
    (void)ati.read(w);
    (void)hp.command({200.0, k % 2 == 0 ? hal::SpinDirection::kForward : hal::SpinDirection::kReverse});
    (void)hp.read(h);
    if (k % 29 == 0) hp.resetFault();
  }
  return 0;
}
