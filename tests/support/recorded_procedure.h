// A closed-loop procedure on the acrylic canal A1, recorded into a black
// box: the input of the replay and GUI tests.
#pragma once

#include <string>

#include "dentibot/firmware/sim_run.h"
#include "dentibot/sim/canal_model.h"

namespace dentibot::test {

// `seconds` of the procedure (S1, from 1 mm above the entrance, k_f 0)
// recorded into `path`; bb holds the recording's results.
inline firmware::SimRunResult recordProcedure(const std::string& path, double seconds, firmware::SimBlackBox& bb,
                                              const char* producer) {
  firmware::SimRunConfig cfg;
  cfg.procedure = true;
  cfg.canal = sim::findCanalModel("A1");
  cfg.insertion_depth = -1e-3;
  cfg.k_f = 0;
  cfg.duration = seconds;
  bb.path = path;
  bb.producer = producer;
  cfg.black_box = &bb;
  return firmware::runSimulation(cfg);
}

}  // namespace dentibot::test
