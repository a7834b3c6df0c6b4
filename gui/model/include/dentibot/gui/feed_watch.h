// Whether what the GUI shows is live (SPEC 10, docs/gui.md): a feed whose
// newest record is older than `stale_after_s` is STALE and shown so at once
// (the picture is greyed and the banner names the age), never a frozen
// picture that looks live. The GUI asks every 20 ms, so a feed that stops
// is flagged at most stale_after_s + 20 ms after its last record.
#pragma once

#include <cstdint>

namespace dentibot::gui {

enum class FeedState : std::uint8_t {
  kNoFeed = 0,  // nothing received yet
  kLive,        // the newest record is younger than the bound
  kStale,       // records came, and stopped (or are late)
};
const char* toString(FeedState s);

class FeedWatch {
 public:
  static constexpr double kDefaultStaleAfter_s = 0.1;  // ten of the controller's 100 Hz records
  static constexpr double kCheckPeriod_s = 0.02;       // how often the GUI asks

  explicit FeedWatch(double stale_after_s = kDefaultStaleAfter_s) : stale_after_s_(stale_after_s) {}

  // A record was accepted at arrival_s (any monotonic seconds).
  void onRecord(double arrival_s);
  FeedState state(double now_s) const;
  // Seconds since the newest record; negative before the first.
  double age(double now_s) const { return have_ ? now_s - last_s_ : -1.0; }
  double staleAfter() const { return stale_after_s_; }
  std::uint64_t records() const { return records_; }

 private:
  double stale_after_s_;
  bool have_ = false;
  double last_s_ = 0.0;
  std::uint64_t records_ = 0;
};

}  // namespace dentibot::gui
