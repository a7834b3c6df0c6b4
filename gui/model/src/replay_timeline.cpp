#include "dentibot/gui/replay_timeline.h"

#include <algorithm>
#include <memory>

#include "dentibot/firmware/blackbox/config_text.h"

namespace dentibot::gui {

namespace bb = firmware::blackbox;

double ReplayTimeline::timeOf(std::size_t i) const {
  if (records.empty()) return 0.0;
  return static_cast<double>(records[i].t_ns - records.front().t_ns) * 1e-9;
}

std::size_t ReplayTimeline::indexAt(double t_s) const {
  if (records.empty()) return 0;
  const std::int64_t t_ns = records.front().t_ns + static_cast<std::int64_t>(t_s * 1e9 + (t_s >= 0 ? 0.5 : -0.5));
  const auto after = std::upper_bound(records.begin(), records.end(), t_ns,
                                      [](std::int64_t t, const Record& r) { return t < r.t_ns; });
  return after == records.begin() ? 0 : static_cast<std::size_t>(after - records.begin()) - 1;
}

bool loadReplayTimeline(const std::string& path, ReplayTimeline& out, std::string& why,
                        const std::function<void(std::uint64_t)>& progress) {
  out = ReplayTimeline{};
  bb::BlackBoxReader reader;
  if (!reader.open(path, why)) return false;
  // The configuration is read here too, for the scene's geometry and the
  // record's constants (the replay reads it for the core).
  const auto config = std::make_unique<bb::RecordedConfiguration>();
  if (!bb::configurationFromText(reader.header().configuration, *config, why)) {
    why = path + ": " + why;
    return false;
  }
  out.geometry = sceneGeometryFrom(config->controller, path);
  out.period_s = static_cast<double>(reader.header().period_ns) * 1e-9;
  const firmware::telemetry::RunConstants constants = firmware::telemetry::runConstantsFor(config->controller);
  std::uint64_t sequence = 0;
  const bool ok = bb::replayFile(
      path, out.replay, why, progress, progress ? 1000 : 0,
      [&](const bb::TickRecord&, const firmware::ControllerRecord& published) {
        Record r = firmware::telemetry::fromController(published, constants);
        r.sequence = sequence++;
        out.records.push_back(r);
      });
  if (!ok) return false;
  switch (out.replay.outcome) {
    case bb::ReplayOutcome::kMatched: break;
    case bb::ReplayOutcome::kDiffers:
      // The differing tick's record is not what was sent: drop it.
      if (!out.records.empty()) out.records.pop_back();
      out.warning = "the replay departs from the recording at tick " + std::to_string(out.replay.differing_tick) +
                    " (" + out.replay.first_difference + "); shown up to the tick before";
      break;
    case bb::ReplayOutcome::kIncomplete:
      out.warning = "the file is readable only up to tick " + std::to_string(out.replay.stopped_after_tick) +
                    " (a gap or a corrupt record); shown up to there";
      break;
  }
  if (out.records.empty()) {
    why = path + ": no tick could be replayed";
    return false;
  }
  return true;
}

}  // namespace dentibot::gui
