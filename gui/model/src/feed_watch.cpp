#include "dentibot/gui/feed_watch.h"

namespace dentibot::gui {

const char* toString(FeedState s) {
  switch (s) {
    case FeedState::kNoFeed: return "no feed";
    case FeedState::kLive: return "live";
    case FeedState::kStale: return "stale";
  }
  return "unknown";
}

void FeedWatch::onRecord(double arrival_s) {
  // A datagram processed late must not make the feed look younger than its
  // newest record.
  if (!have_ || arrival_s > last_s_) last_s_ = arrival_s;
  have_ = true;
  ++records_;
}

FeedState FeedWatch::state(double now_s) const {
  if (!have_) return FeedState::kNoFeed;
  return now_s - last_s_ > stale_after_s_ ? FeedState::kStale : FeedState::kLive;
}

}  // namespace dentibot::gui
