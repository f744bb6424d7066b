// marker_set.cpp — parsing MARKERS (see marker_set.h).
#include "flow/model/marker_set.h"

#include "flow/core/error.h"
#include "flow/core/rng.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <initializer_list>
#include <numeric>

namespace flow {
namespace {

constexpr std::initializer_list<int> kLeftArm = {LShoulder, LElbow, LHand, LHandIndex};
constexpr std::initializer_list<int> kRightArm = {RShoulder, RElbow, RHand, RHandIndex};
constexpr std::initializer_list<int> kLeftLeg = {LHipJoint, LKnee, LHeel, LToe};
constexpr std::initializer_list<int> kRightLeg = {RHipJoint, RKnee, RHeel, RToe};

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// The whole of `s` as a number, or false.
bool parse_double(std::string_view s, double& out) {
  const std::string text(s);
  if (text.empty()) return false;
  char* end = nullptr;
  errno = 0;
  out = std::strtod(text.c_str(), &end);
  return errno == 0 && end == text.c_str() + text.size() && std::isfinite(out);
}

Error markers_error(std::string_view item, const std::string& what) {
  return Error("MARKERS: '" + std::string(item) + "': " + what);
}

bool parse_u64(std::string_view s, uint64_t& out) {
  if (s.empty() || s.size() > 19) return false;
  out = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    out = out * 10 + uint64_t(c - '0');
  }
  return true;
}

// random:P[:SEED] — exactly round(P * 21) markers, a partial Fisher-Yates shuffle.
void add_random(std::string_view item, MarkerMask& mask) {
  const std::string_view rest = item.substr(7);  // after "random:"
  const size_t colon = rest.find(':');
  double p = 0;
  uint64_t seed = kDefaultRandomMarkerSeed;
  if (!parse_double(rest.substr(0, colon), p) || p < 0 || p > 1)
    throw markers_error(item, "expected random:P or random:P:SEED with P in [0, 1]");
  if (colon != std::string_view::npos && !parse_u64(rest.substr(colon + 1), seed))
    throw markers_error(item, "SEED must be a non-negative integer");
  const int n = int(std::lround(p * kMarkers));
  Rng rng = make_rng(seed);
  std::array<int, kMarkers> order;
  std::iota(order.begin(), order.end(), 0);
  for (int i = 0; i < n; ++i) {
    const int j = i + int(next_below(rng, uint32_t(kMarkers - i)));
    std::swap(order[i], order[j]);
    mask[order[i]] = true;
  }
}

}  // namespace

MarkerMask parse_markers(std::string_view text) {
  MarkerMask mask{};
  if (trim(text).empty()) throw Error("MARKERS: empty list (use 'none' for no missing markers)");
  while (true) {
    const size_t comma = text.find(',');
    const std::string_view item = trim(text.substr(0, comma));
    const auto add = [&](std::initializer_list<int> markers) {
      for (int m : markers) mask[m] = true;
    };
    uint64_t index = 0;
    if (item.empty())
      throw Error("MARKERS: empty item in '" + std::string(text) + "'");
    else if (item == "none") {
    } else if (item == "left-arm")
      add(kLeftArm);
    else if (item == "right-arm")
      add(kRightArm);
    else if (item == "left-leg")
      add(kLeftLeg);
    else if (item == "right-leg")
      add(kRightLeg);
    else if (item == "arms")
      add(kLeftArm), add(kRightArm);
    else if (item == "legs")
      add(kLeftLeg), add(kRightLeg);
    else if (item.substr(0, 7) == "random:")
      add_random(item, mask);
    else if (auto m = marker_index(item))
      mask[*m] = true;
    else if (parse_u64(item, index)) {
      if (index >= uint64_t(kMarkers)) throw markers_error(item, "marker index out of range [0, 20]");
      mask[index] = true;
    } else {
      throw markers_error(item, std::string("not a marker name, index or preset; MARKERS is ") + kMarkersSyntax);
    }
    if (comma == std::string_view::npos) break;
    text.remove_prefix(comma + 1);
  }
  return mask;
}

std::string format_markers(const MarkerMask& mask) {
  std::string out;
  for (int j = 0; j < kMarkers; ++j)
    if (mask[j]) out += (out.empty() ? "" : ",") + std::string(kMarkerNames[j]);
  return out;
}

int count_missing(const MarkerMask& mask) {
  int n = 0;
  for (bool missing : mask) n += missing;
  return n;
}

}  // namespace flow
