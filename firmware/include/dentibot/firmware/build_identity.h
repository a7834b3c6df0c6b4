// What built this program: the source revision (git describe, "-dirty"
// with local changes), the compiler, the build type and the target
// processor. Written at every build (cmake/build_identity.cmake); the
// black box's header records it.
#pragma once

namespace dentibot::firmware {

const char* buildIdentity();

}  // namespace dentibot::firmware
