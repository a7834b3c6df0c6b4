// The controller's configuration as text, for the black box's header: every
// field of ControllerConfig (the canal model included) and the executive's
// rates, one `key = value` line each, doubles with 17 significant digits so
// that reading the text back gives the same bits. `dentibot replay` builds
// the controller from it; `dentibot-blackbox info` shows it.
//
// Start-up and tools only (std::string); the field list is written once
// (config_text.cpp) and walked for writing and for reading.
#pragma once

#include <string>
#include <string_view>

#include "dentibot/control/canal_path.h"
#include "dentibot/firmware/controller_app.h"
#include "dentibot/firmware/executive.h"

namespace dentibot::firmware::blackbox {

struct RecordedConfiguration {
  ControllerConfig controller;  // controller.canal points at `canal` when has_canal
  ExecutiveConfig executive;
  bool has_canal = false;
  control::CanalModel canal;
};

std::string configurationToText(const ControllerConfig& controller, const ExecutiveConfig& executive);

// Reads the text back. Every key must be present exactly once and every
// value parse in full; false with `why` naming the line or the key.
// `out.controller.canal` is left pointing at `out.canal` (when there is
// one): `out` must not be moved afterwards.
bool configurationFromText(std::string_view text, RecordedConfiguration& out, std::string& why);

}  // namespace dentibot::firmware::blackbox
