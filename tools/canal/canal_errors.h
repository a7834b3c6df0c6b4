// The errors of dentibot-canal: each message names what was wrong.
#pragma once

#include <stdexcept>

namespace dentibot::canal {

// Bad input, a scan without a canal, a fit beyond its bound (exit status 2).
struct CanalError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
// An output that could not be written, or exists (exit status 3).
struct OutputError : CanalError {
  using CanalError::CanalError;
};

}  // namespace dentibot::canal
