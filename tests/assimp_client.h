// assimp_client.h — a real BVH client in the tests: assimp (`assimp dump`, Debian's assimp-utils)
// must read a BVH flowstep wrote with the bones, frame count and frame rate flowstep meant.
// Skipped with a visible warning where assimp-utils is not installed (scripts/install-deps.sh has it).
#pragma once
#include "flow/io/bvh.h"
#include "tests/test_data.h"

#include <catch2/catch.hpp>

#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

namespace testassimp {

inline bool have_assimp() { return std::system("command -v assimp > /dev/null 2>&1") == 0; }

// The first integer or float captured by `pattern` in `text`, or -1.
inline double capture(const std::string& text, const std::string& pattern) {
  std::smatch match;
  return std::regex_search(text, match, std::regex(pattern)) ? std::stod(match[1].str()) : -1.0;
}

// assimp reads `path`: one animated node per joint with channels, `frames` keys each, at 1/frame_time
// ticks per second; as many nodes in the hierarchy as the file's joints and end sites.
inline void check_bvh(const std::string& path) {
  if (!have_assimp()) {
    WARN("skipped the assimp check: assimp (assimp-utils) is not installed");
    return;
  }
  const flow::Bvh bvh = flow::read_bvh(path);
  const std::string dump = path + ".assxml";
  const std::string command = "assimp dump '" + path + "' '" + dump + "' -s > /dev/null 2>&1";
  INFO(command);
  REQUIRE(std::system(command.c_str()) == 0);
  std::ifstream in(dump);
  std::stringstream text;
  text << in.rdbuf();
  const std::string xml = text.str();
  std::remove(dump.c_str());

  int animated = 0;
  for (const flow::BvhJoint& joint : bvh.joints) animated += !joint.end_site;
  int nodes = 0;
  for (size_t at = xml.find("<Node name="); at != std::string::npos; at = xml.find("<Node name=", at + 1)) ++nodes;
  CHECK(nodes == static_cast<int>(bvh.joints.size()));
  CHECK(capture(xml, "<NodeAnimList num=\"([0-9]+)\"") == animated);
  CHECK(capture(xml, "<RotationKeyList num=\"([0-9]+)\"") == bvh.frames);
  CHECK(capture(xml, "tick_cnt=\"([-+0-9.e]+)\"") == Approx(bvh.fps()).epsilon(1e-5));
  CHECK(capture(xml, "<Animation name=\"[^\"]*\" duration=\"([-+0-9.e]+)\"") == Approx(bvh.frames - 1));
  // Every animated joint is named as flowstep wrote it.
  for (const flow::BvhJoint& joint : bvh.joints)
    if (!joint.end_site) CHECK(xml.find("<NodeAnim node=\"" + joint.name + "\">") != std::string::npos);
}

}  // namespace testassimp
