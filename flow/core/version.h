// version.h — the flowstep version, recorded in every clip file it writes (clip_io.h's metadata).
#pragma once

namespace flow {

constexpr const char* kFlowstepVersion = "0.9.0";

// 0.9.0 removed what no shipped model used (git keeps it): the pose shift, the trainer's --own-history
// and format-1 model files. A file that names one is refused by an error naming this version.
constexpr const char* kLastVersionWithRemovedFeatures = "0.8.0";

}  // namespace flow
