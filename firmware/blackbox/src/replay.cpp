#include "dentibot/firmware/blackbox/replay.h"

#include <cstring>
#include <memory>
#include <vector>

#include "dentibot/firmware/blackbox/config_text.h"
#include "dentibot/firmware/blackbox/recorder.h"

namespace dentibot::firmware::blackbox {

namespace {

// Answers the core's device calls with one recorded tick's inputs.
class Playback final : public hal::ArmPort,
                       public hal::StringPots,
                       public hal::WrenchSensor,
                       public hal::HandpieceMotor,
                       public hal::OperatorInput,
                       public hal::TelemetrySink {
 public:
  void set(const TickRecord& r) { in_ = &r; }

  bool readJoints(hal::JointSample& s) override {
    s = in_->joints;
    return in_->joints_returned;
  }
  bool commandJointVelocity(const std::array<double, 6>&) override { return in_->arm_call_returned; }
  bool stop() override { return in_->arm_call_returned; }
  bool read(hal::StringLengthSample& s) override {
    s = in_->strings;
    return in_->pots_returned;
  }
  bool read(hal::WrenchSample& s) override {
    s = in_->wrench;
    return in_->wrench_returned;
  }
  bool requestSample() override { return in_->wrench_request_returned; }
  bool command(const hal::HandpieceCommand&) override { return in_->handpiece_command_returned; }
  bool read(hal::HandpieceState& s) override {
    s = in_->handpiece;
    return in_->handpiece_read_returned;
  }
  bool poll(hal::OperatorInputSample& s) override {
    s = in_->operator_input;
    return in_->operator_returned;
  }
  // As the telemetry ring (the core ignores the result) and as the black box (its loss counter).
  bool push(const void*, std::size_t) override { return true; }
  std::uint64_t dropped() const override { return in_->recorder_dropped; }

 private:
  const TickRecord* in_ = nullptr;
};

}  // namespace

std::string firstDifference(const TickRecord& recorded, const TickRecord& replayed) {
  std::vector<std::uint8_t> a(tickRecordSize()), b(tickRecordSize());
  encodeTick(recorded, a.data());
  encodeTick(replayed, b.data());
  if (std::memcmp(a.data(), b.data(), a.size() - 4) == 0) return "";
  for (const TickField& f : tickFieldLayout()) {
    if (std::memcmp(a.data() + f.offset, b.data() + f.offset, f.size) != 0) {
      return f.name + ": recorded " + fieldValue(a.data(), f) + ", replayed " + fieldValue(b.data(), f);
    }
  }
  return "the records differ outside their fields";  // not reachable: every byte is a field's
}

const char* toString(ReplayOutcome o) {
  switch (o) {
    case ReplayOutcome::kMatched: return "matched";
    case ReplayOutcome::kDiffers: return "differs";
    case ReplayOutcome::kIncomplete: return "incomplete";
  }
  return "unknown";
}

bool replayFile(const std::string& path, ReplayResult& out, std::string& why,
                const std::function<void(std::uint64_t)>& progress, std::uint64_t progress_every,
                const ReplayTickObserver& on_tick) {
  BlackBoxReader reader;
  if (!reader.open(path, why)) return false;
  out = ReplayResult{};
  out.header = reader.header();
  // On the heap, where it stays put: the core keeps a pointer to its canal.
  const auto config_holder = std::make_unique<RecordedConfiguration>();
  RecordedConfiguration& config = *config_holder;
  if (!configurationFromText(reader.header().configuration, config, why)) {
    why = path + ": " + why;
    return false;
  }
  TickRecord rec;
  if (!reader.next(rec)) {
    out.read = reader.report();
    why = path + ": no whole tick record";
    return false;
  }
  if (rec.tick != 0) {
    why = path + ": the first record is of tick " + std::to_string(rec.tick) +
          "; a replay starts where the controller started, at tick 0";
    return false;
  }
  const auto playback_holder = std::make_unique<Playback>();
  Playback& playback = *playback_holder;
  playback.set(rec);
  ControllerDevices devices{playback, playback, playback, playback};
  // The devices the core had: it calls each one every tick, so the first
  // tick says which it had.
  if (rec.handpiece_read_called) devices.handpiece = &playback;
  if (rec.operator_called) devices.operator_input = &playback;
  const auto tap = std::make_unique<BlackBoxTap>(devices, rec.recorder_dropped_read ? static_cast<hal::TelemetrySink*>(&playback)
                                                                         : nullptr);
  const auto app = std::make_unique<ControllerApp>(tap->devices(), config.controller);
  RecordingApp<ControllerApp> recording{*app, *tap};
  const auto divider = static_cast<std::uint64_t>(config.executive.outer_divider > 0 ? config.executive.outer_divider : 1);
  out.first_tick = rec.tick;
  std::uint64_t expected = 0;
  for (;;) {
    if (rec.tick != expected) {
      out.outcome = ReplayOutcome::kIncomplete;
      out.stopped_after_tick = expected - 1;
      break;
    }
    playback.set(rec);
    for (const TaskSpec& t : kTaskTable) {
      if (t.outer_loop && rec.tick % divider != 0) continue;
      recording.runTask(t.id, rec.tick, rec.task_now_ns[static_cast<std::size_t>(t.id)]);
    }
    recording.onTimingFaults(rec.timing);
    if (on_tick) on_tick(rec, app->lastRecord());
    const std::string diff = firstDifference(rec, tap->current());
    ++out.ticks;
    out.last_tick = rec.tick;
    if (!diff.empty()) {
      out.outcome = ReplayOutcome::kDiffers;
      out.differing_tick = rec.tick;
      out.first_difference = diff;
      break;
    }
    if (progress && progress_every > 0 && out.ticks % progress_every == 0) progress(out.ticks);
    ++expected;
    if (!reader.next(rec)) {
      // A corrupt record at the very end also leaves the run unproven past it.
      if (reader.report().crc_failures > 0) {
        out.outcome = ReplayOutcome::kIncomplete;
        out.stopped_after_tick = expected - 1;
      }
      break;
    }
  }
  // The rest of the file, read for its integrity report only.
  while (reader.next(rec)) {
  }
  out.read = reader.report();
  return true;
}

}  // namespace dentibot::firmware::blackbox
