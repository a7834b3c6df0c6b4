// The simulator's canal models in the CT pipeline's format
// (control/canal_path.h): A1-A5 (acrylic training blocks: narrower, more
// curved, 10.7-12.3 mm), B1-B5 (resin from human CT: wider, 8-15 mm) and
// L1 (the 1-D platform's straight hole); docs/canal-models.md.
#pragma once

#include "dentibot/control/canal_path.h"

namespace dentibot::sim {

using control::CanalModel;
using control::parseCanalModel;

const CanalModel* findCanalModel(const char* name);
int canalModelCount();
const CanalModel& canalModelAt(int index);

}  // namespace dentibot::sim
