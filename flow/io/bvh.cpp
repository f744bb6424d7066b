// bvh.cpp — BVH parsing (a hand-rolled cursor with std::from_chars, fast enough for 138 MB in
// seconds) and forward kinematics.
//   Cursor · HIERARCHY · MOTION · poses and FK
#include "flow/io/bvh.h"

#include "flow/core/error.h"
#include "flow/io/atomic_write.h"
#include "flow/io/limits.h"

#include <cctype>
#include <charconv>
#include <cmath>

namespace flow {
namespace {

constexpr int kMaxJoints = 10000;

// ---------------------------------------------------------------- Cursor
struct Cursor {
  std::string_view text;
  const std::string& path;
  size_t pos = 0;
  int line = 1;

  Error error(const std::string& what) const { return file_error(path, line, what); }
  bool at_end() const { return pos >= text.size(); }

  void skip_space() {
    while (pos < text.size()) {
      const char c = text[pos];
      if (c == '\n')
        ++line;
      else if (c != ' ' && c != '\t' && c != '\r' && c != '\f' && c != '\v')
        return;
      ++pos;
    }
  }
  // Skips spaces but stops at a newline (for one-frame-per-line motion data).
  void skip_blank() {
    while (pos < text.size() && (text[pos] == ' ' || text[pos] == '\t' || text[pos] == '\r')) ++pos;
  }
  std::string_view token() {
    skip_space();
    const size_t start = pos;
    while (pos < text.size() && !std::isspace(static_cast<unsigned char>(text[pos]))) ++pos;
    return text.substr(start, pos - start);
  }
  void expect(std::string_view word) {
    const std::string_view got = token();
    if (got != word)
      throw error("expected '" + std::string(word) + "', got " + (got.empty() ? "end of file" : quote_input(got)));
  }
  // The rest of the line, trimmed (joint names may contain spaces).
  std::string_view rest_of_line() {
    skip_blank();
    const size_t start = pos;
    while (pos < text.size() && text[pos] != '\n') ++pos;
    size_t end = pos;
    while (end > start && std::isspace(static_cast<unsigned char>(text[end - 1]))) --end;
    return text.substr(start, end - start);
  }
  double number() {
    const std::string_view t = token();
    return to_double(t);
  }
  double to_double(std::string_view t) const {
    if (t.empty()) throw error("expected a number, got end of file");
    const char* first = t.data();
    if (*first == '+') ++first;  // from_chars rejects a leading '+', BVH writers sometimes emit it
    double v = 0;
    const auto [end, ec] = std::from_chars(first, t.data() + t.size(), v);
    if (ec != std::errc() || end != t.data() + t.size() || !std::isfinite(v))
      throw error("expected a number, got " + quote_input(t));
    // Finite is not enough: an OFFSET of 1e308 overflows the first sum of forward kinematics.
    if (std::abs(v) > limits::kMaxBvhValue)
      throw error("value " + quote_input(t) + " is out of range (at most " + number_text(limits::kMaxBvhValue) +
                  " in magnitude)");
    return v;
  }
  int64_t integer() {
    const std::string_view t = token();
    int64_t v = 0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (t.empty() || ec != std::errc() || end != t.data() + t.size())
      throw error("expected an integer, got " + (t.empty() ? "end of file" : quote_input(t)));
    return v;
  }
};

std::optional<BvhChannel> channel_from_name(std::string_view name) {
  constexpr std::string_view kNames[] = {"Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation"};
  for (int i = 0; i < 6; ++i)
    if (name == kNames[i]) return static_cast<BvhChannel>(i);
  return std::nullopt;
}

// ---------------------------------------------------------------- HIERARCHY
void parse_hierarchy(Cursor& in, Bvh& bvh) {
  in.expect("HIERARCHY");
  std::vector<int> open;  // joints whose '{' is not yet closed
  std::vector<bool> has_offset;
  auto current = [&](std::string_view keyword) -> BvhJoint& {
    if (open.empty()) throw in.error(std::string(keyword) + " outside of a joint");
    return bvh.joints[open.back()];
  };
  for (;;) {
    const std::string_view t = in.token();
    if (t.empty()) throw in.error("unexpected end of file in HIERARCHY (missing '}'?)");
    if (t == "ROOT" || t == "JOINT" || t == "End") {
      if (t == "ROOT" && !open.empty()) throw in.error("ROOT inside another joint (missing '}'?)");
      if (t != "ROOT" && open.empty()) throw in.error(std::string(t) + " outside of a joint");
      if (!open.empty() && bvh.joints[open.back()].end_site) throw in.error("End Site with children");
      if (bvh.joints.size() >= static_cast<size_t>(kMaxJoints)) throw in.error("too many joints");
      BvhJoint joint;
      joint.parent = open.empty() ? -1 : open.back();
      if (t == "End") {
        in.expect("Site");
        joint.end_site = true;
        joint.name = bvh.joints[joint.parent].name + "_End";
      } else {
        joint.name = std::string(in.rest_of_line());
        if (joint.name.empty()) throw in.error(std::string(t) + " without a name");
      }
      in.expect("{");
      joint.first_channel = bvh.channels;
      open.push_back(static_cast<int>(bvh.joints.size()));
      bvh.joints.push_back(std::move(joint));
      has_offset.push_back(false);
    } else if (t == "OFFSET") {
      BvhJoint& joint = current(t);
      for (int k = 0; k < 3; ++k) joint.offset[k] = in.number();
      has_offset[open.back()] = true;
    } else if (t == "CHANNELS") {
      BvhJoint& joint = current(t);
      if (joint.end_site) throw in.error("CHANNELS in an End Site");
      if (!joint.channels.empty()) throw in.error("second CHANNELS line for joint " + quote_input(joint.name));
      const int64_t n = in.integer();
      if (n < 0 || n > 6) throw in.error("CHANNELS count must be 0 to 6, got " + std::to_string(n));
      for (int64_t k = 0; k < n; ++k) {
        const std::string_view name = in.token();
        const auto channel = channel_from_name(name);
        if (!channel) throw in.error("expected " + std::to_string(n) + " channel names, got " + quote_input(name));
        joint.channels.push_back(*channel);
      }
      joint.first_channel = bvh.channels;
      bvh.channels += static_cast<int>(n);
    } else if (t == "}") {
      if (open.empty()) throw in.error("unmatched '}'");
      if (!has_offset[open.back()])
        throw in.error("joint " + quote_input(bvh.joints[open.back()].name) + " has no OFFSET");
      open.pop_back();
    } else if (t == "MOTION") {
      if (!open.empty())
        throw in.error("MOTION before joint " + quote_input(bvh.joints[open.back()].name) + " is closed (missing '}')");
      if (bvh.joints.empty()) throw in.error("no ROOT joint in HIERARCHY");
      return;
    } else {
      throw in.error("unexpected " + quote_input(t) + " in HIERARCHY");
    }
  }
}

// ---------------------------------------------------------------- MOTION
void parse_motion(Cursor& in, Bvh& bvh) {
  in.expect("Frames:");
  const int64_t frames = in.integer();
  if (frames < 0 || frames > limits::kMaxClipFrames)
    throw in.error("frame count " + std::to_string(frames) + " is out of range (at most " +
                   std::to_string(limits::kMaxClipFrames) + ", 10 h at 240 fps)");
  in.expect("Frame");
  in.expect("Time:");
  bvh.frame_time = in.number();
  constexpr double kShortest = 1.0 / limits::kMaxFps, kLongest = 1.0 / limits::kMinFps;
  if (!(bvh.frame_time >= kShortest && bvh.frame_time <= kLongest))
    throw in.error("frame time must be between " + number_text(kShortest) + " and " + number_text(kLongest) + " s (" +
                   number_text(limits::kMaxFps) + " to " + number_text(limits::kMinFps) + " fps), got " +
                   number_text(bvh.frame_time));
  if (bvh.channels == 0 && frames > 0) throw in.error("motion data but no CHANNELS in HIERARCHY");
  // Every value needs at least a digit and a separator: refuse before allocating.
  const int64_t values = frames * bvh.channels;
  const int64_t remaining = static_cast<int64_t>(in.text.size() - in.pos);
  if (values > remaining / 2 + 1)
    throw in.error("declares " + std::to_string(frames) + " frames of " + std::to_string(bvh.channels) +
                   " channels, but only " + std::to_string(remaining) + " bytes follow (truncated?)");
  bvh.frames = static_cast<int>(frames);
  bvh.motion.resize(static_cast<size_t>(values));

  in.skip_blank();
  if (!in.at_end() && in.text[in.pos] == '\n') {
    ++in.pos;
    ++in.line;
  }
  double* out = bvh.motion.data();
  for (int f = 0; f < bvh.frames; ++f) {
    in.skip_space();  // tolerates blank lines between frames
    if (in.at_end())
      throw in.error("truncated: expected " + std::to_string(frames) + " frames, found " + std::to_string(f));
    int got = 0;
    for (;;) {
      in.skip_blank();
      if (in.at_end() || in.text[in.pos] == '\n') break;
      const size_t start = in.pos;
      while (in.pos < in.text.size() && !std::isspace(static_cast<unsigned char>(in.text[in.pos]))) ++in.pos;
      if (got == bvh.channels) throw in.error("expected " + std::to_string(bvh.channels) + " channel values, got more");
      out[got++] = in.to_double(in.text.substr(start, in.pos - start));
    }
    if (got != bvh.channels)
      throw in.error("expected " + std::to_string(bvh.channels) + " channel values, got " + std::to_string(got));
    out += bvh.channels;
  }
  in.skip_space();
  if (!in.at_end()) throw in.error("unexpected data after the " + std::to_string(frames) + " declared frames");
}

}  // namespace

Bvh parse_bvh(std::string_view text, const std::string& path) {
  Cursor in{text, path};
  Bvh bvh;
  bvh.path = path;
  if (text.find_first_not_of(" \t\r\n") == std::string_view::npos) throw file_error(path, 0, "empty file");
  if (text.substr(0, 3) == "\xEF\xBB\xBF") in.pos = 3;  // a UTF-8 byte order mark, accepted as in CSV
  parse_hierarchy(in, bvh);
  parse_motion(in, bvh);
  return bvh;
}

Bvh read_bvh(const std::string& path) {
  const std::string text = read_file(path, limits::kMaxBvhFileBytes);
  return parse_bvh(text, path);
}

std::optional<int> find_joint(const Bvh& bvh, std::string_view name) {
  for (size_t j = 0; j < bvh.joints.size(); ++j)
    if (bvh.joints[j].name == name) return static_cast<int>(j);
  return std::nullopt;
}

// ---------------------------------------------------------------- poses and FK
void local_pose(const Bvh& bvh, int frame, LocalPose& out) {
  const size_t n = bvh.joints.size();
  out.rotation.resize(n);
  out.translation.resize(n);
  const double* values = bvh.frame(frame);
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  for (size_t j = 0; j < n; ++j) {
    const BvhJoint& joint = bvh.joints[j];
    Eigen::Vector3d t = joint.offset;
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    for (size_t c = 0; c < joint.channels.size(); ++c) {
      const double v = values[joint.first_channel + c];
      const int kind = static_cast<int>(joint.channels[c]);
      if (kind < 3)
        t[kind] = v;
      else
        q = q * Eigen::Quaterniond(Eigen::AngleAxisd(v * kDeg, Eigen::Vector3d::Unit(kind - 3)));
    }
    out.rotation[j] = q;
    out.translation[j] = t;
  }
}

void forward_kinematics(const Bvh& bvh, const LocalPose& pose, Eigen::Ref<Eigen::VectorXd> world) {
  const size_t n = bvh.joints.size();
  std::vector<Eigen::Quaterniond> global(n);
  for (size_t j = 0; j < n; ++j) {
    const int p = bvh.joints[j].parent;
    if (p < 0) {
      global[j] = pose.rotation[j];
      world.segment<3>(3 * j) = pose.translation[j];
    } else {
      global[j] = global[p] * pose.rotation[j];
      world.segment<3>(3 * j) = world.segment<3>(3 * p) + global[p] * pose.translation[j];
    }
  }
}

Eigen::MatrixXd world_positions(const Bvh& bvh) {
  Eigen::MatrixXd world(3 * bvh.joints.size(), bvh.frames);
  LocalPose pose;
  for (int f = 0; f < bvh.frames; ++f) {
    local_pose(bvh, f, pose);
    forward_kinematics(bvh, pose, world.col(f));
  }
  return world;
}

}  // namespace flow
