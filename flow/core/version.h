// version.h — the flowstep version, recorded in every clip file it writes (clip_io.h's metadata).
#pragma once

namespace flow {

constexpr const char* kFlowstepVersion = "0.8.0";

}  // namespace flow
