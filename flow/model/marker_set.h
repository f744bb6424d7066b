// marker_set.h — which of the 21 markers are missing: the mask type and the MARKERS syntax of the CLI.
//
// MARKERS is a comma list whose items are marker names ("LKnee"), indices ("2") or presets, all
// unioned:
//   left-arm  right-arm   LShoulder LElbow LHand LHandIndex (and the R side)
//   left-leg  right-leg   LHipJoint LKnee LHeel LToe (and the R side)
//   arms  legs            both sides
//   none                  no marker
//   random:P[:SEED]       round(P * 21) distinct markers drawn with flow/core/rng.h, P in [0, 1]
//                         (SEED defaults to kDefaultRandomMarkerSeed, so "random:0.3" is reproducible)
#pragma once
#include "flow/motion/skeleton.h"

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace flow {

using MarkerMask = std::array<bool, kMarkers>;  // true = missing

constexpr uint64_t kDefaultRandomMarkerSeed = 1;

// The syntax above in one line: every --missing help text and parse_markers' error quote it.
constexpr const char* kMarkersSyntax =
    "a comma list of marker names (LKnee), indices (0-20) or presets: left-arm, right-arm, left-leg, right-leg, "
    "arms, legs, none, random:P[:SEED]";

// Throws flow::Error naming the offending item.
MarkerMask parse_markers(std::string_view text);

std::string format_markers(const MarkerMask& mask);  // "LKnee,LHeel" (empty for none)
int count_missing(const MarkerMask& mask);

}  // namespace flow
