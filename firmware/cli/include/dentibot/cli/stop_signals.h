// The live programs' Ctrl-C: SIGINT and SIGTERM call `handler` (which sets a
// flag the loop checks), so the tool ends its loop and prints its summary.
#pragma once

#include <signal.h>

namespace dentibot::cli {

inline void onStopSignals(void (*handler)(int)) {
  struct sigaction sa {};
  sa.sa_handler = handler;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

}  // namespace dentibot::cli
