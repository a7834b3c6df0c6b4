// A black box read for the GUI's replay (docs/gui.md): the controller core
// is rebuilt from the file's configuration and rerun on the recorded inputs
// (firmware/blackbox/replay.h), and each tick's published record becomes
// the telemetry record it was sent as. The replay's own check runs with it:
// where the rebuilt core departs from the recording, the timeline ends
// there and says so, since nothing after that point is what happened.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dentibot/firmware/blackbox/replay.h"
#include "dentibot/gui/scene.h"

namespace dentibot::gui {

struct ReplayTimeline {
  std::vector<Record> records;  // one per replayed tick, in order
  SceneGeometry geometry;       // from the file's configuration
  firmware::blackbox::ReplayResult replay;
  double period_s = 0.0;        // the executive's tick
  std::string warning;          // non-empty: why the timeline ends before the file does

  bool empty() const { return records.empty(); }
  // Seconds of the run (the controller's clock, from its first tick).
  double timeOf(std::size_t i) const;
  double duration() const { return records.empty() ? 0.0 : timeOf(records.size() - 1); }
  // The last record at or before t (the first for t before the start).
  std::size_t indexAt(double t_s) const;
};

// false with `why` when the file cannot be replayed at all (unreadable, not
// a black box, its configuration unreadable, not starting at tick 0).
// progress(ticks) every 1000 ticks.
bool loadReplayTimeline(const std::string& path, ReplayTimeline& out, std::string& why,
                        const std::function<void(std::uint64_t)>& progress = {});

}  // namespace dentibot::gui
