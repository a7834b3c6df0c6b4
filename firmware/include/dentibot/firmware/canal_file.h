// Reads the preoperative canal model file (the CT pipeline's format,
// control/canal_path.h): the first model line of a regular file of at most
// 1 MiB, every line read whole whatever its length, and the model checked as
// the safety data it is (it sets the working length): a name of at most 15
// characters, a length of 1-40 mm, radii with entrance >= apex > 0 and below
// 5 mm, finite polynomial coefficients whose path stays within 10 mm of the
// axis. Start-up only (the model is read before the loop).
#pragma once

#include <cstddef>

#include "dentibot/control/canal_path.h"

namespace dentibot::firmware {

// False with a message naming the file and the reason.
bool loadCanalFile(const char* path, control::CanalModel& model, char* error, std::size_t capacity);
// The same checks on a parsed model; false with the reason.
bool checkCanalModel(const control::CanalModel& model, char* error, std::size_t capacity);

}  // namespace dentibot::firmware
