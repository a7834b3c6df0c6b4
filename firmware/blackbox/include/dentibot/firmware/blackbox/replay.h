// Deterministic replay (`dentibot replay FILE`): the controller core is
// rebuilt from the configuration in the black box's header and run tick by
// tick on the recorded inputs — each device call answered with the sample
// the driver returned then, each task run with the clock reading it had,
// each tick's timing report handed over as it was. The core is recorded
// again through the same tap, and the new record of each tick is compared
// with the old one field by field, bit for bit: the commands to the arm and
// the handpiece, the verdict, the state, the digest of the published record,
// and which devices were called. The first difference names its tick and
// field.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "dentibot/firmware/blackbox/blackbox_file.h"

namespace dentibot::firmware::blackbox {

// The first field in which two tick records differ ("" when they agree),
// with both values: "out.verdict: recorded 0, replayed 2".
std::string firstDifference(const TickRecord& recorded, const TickRecord& replayed);

enum class ReplayOutcome : std::uint8_t {
  kMatched = 0,   // every tick's record reproduced bit for bit
  kDiffers,       // a tick's record differs (first_difference says where)
  kIncomplete,    // matched up to a gap or a corrupt record, where the replay stopped
};
const char* toString(ReplayOutcome o);

struct ReplayResult {
  ReplayOutcome outcome = ReplayOutcome::kMatched;
  std::uint64_t ticks = 0;             // ticks replayed
  std::uint64_t first_tick = 0, last_tick = 0;
  std::uint64_t differing_tick = 0;    // kDiffers
  std::string first_difference;        // kDiffers
  std::uint64_t stopped_after_tick = 0;  // kIncomplete: the last tick before the gap
  ReadReport read;
  FileHeader header;
};

// Called after each replayed tick, before its comparison, with the tick's
// recorded inputs and the record the rebuilt core published (what its
// telemetry carried then): the supervision GUI's replay reads a run so.
using ReplayTickObserver = std::function<void(const TickRecord& recorded, const ControllerRecord& published)>;

// false (with `why`) when the file cannot be read, its configuration not
// parsed, or it does not start at tick 0. progress(ticks_done) is called
// every `progress_every` ticks (0: never).
bool replayFile(const std::string& path, ReplayResult& out, std::string& why,
                const std::function<void(std::uint64_t)>& progress = {}, std::uint64_t progress_every = 0,
                const ReplayTickObserver& on_tick = {});

}  // namespace dentibot::firmware::blackbox
