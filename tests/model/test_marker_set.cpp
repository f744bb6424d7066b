// test_marker_set.cpp — the MARKERS syntax: names, indices, presets, random sets and errors.
#include "flow/core/error.h"
#include "flow/model/marker_set.h"

#include <catch2/catch.hpp>

using flow::parse_markers;

TEST_CASE("marker sets: names, indices and presets union", "[marker_set]") {
  CHECK(flow::format_markers(parse_markers("LKnee")) == "LKnee");
  CHECK(flow::format_markers(parse_markers("2, 0")) == "Hip,LKnee");
  CHECK(flow::format_markers(parse_markers("left-arm")) == "LShoulder,LElbow,LHand,LHandIndex");
  CHECK(flow::format_markers(parse_markers("right-leg")) == "RHipJoint,RKnee,RHeel,RToe");
  CHECK(flow::count_missing(parse_markers("legs")) == 8);
  CHECK(flow::count_missing(parse_markers("arms")) == 8);
  CHECK(parse_markers("arms") == parse_markers("left-arm,right-arm"));
  CHECK(flow::count_missing(parse_markers("none")) == 0);
  CHECK(flow::format_markers(parse_markers("Head,left-leg,12")) == "LHipJoint,LKnee,LHeel,LToe,Head");
  const flow::MarkerMask mask = parse_markers("Hip,RHandIndex");
  CHECK(parse_markers(flow::format_markers(mask)) == mask);
}

TEST_CASE("marker sets: random:P:SEED draws round(21 P) markers reproducibly", "[marker_set]") {
  CHECK(flow::count_missing(parse_markers("random:0.3:7")) == 6);
  CHECK(flow::count_missing(parse_markers("random:1")) == 21);
  CHECK(flow::count_missing(parse_markers("random:0")) == 0);
  CHECK(parse_markers("random:0.5:42") == parse_markers("random:0.5:42"));
  CHECK(parse_markers("random:0.5") == parse_markers("random:0.5:" + std::to_string(flow::kDefaultRandomMarkerSeed)));
  int differing = 0;  // different seeds give different sets (not just a shifted count)
  for (int seed = 0; seed < 8; ++seed)
    differing += parse_markers("random:0.5:" + std::to_string(seed)) != parse_markers("random:0.5:99");
  CHECK(differing >= 7);
}

TEST_CASE("marker sets: bad lists are errors naming the item", "[marker_set]") {
  const auto message = [](const char* text) {
    try {
      parse_markers(text);
    } catch (const flow::Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(message("LKnee,Elbow"), Catch::Contains("'Elbow'"));
  CHECK_THAT(message("21"), Catch::Contains("out of range"));
  CHECK_THAT(message("LKnee,,Head"), Catch::Contains("empty item"));
  CHECK_THAT(message(""), Catch::Contains("empty list"));
  CHECK_THAT(message("random:1.5"), Catch::Contains("P in [0, 1]"));
  CHECK_THAT(message("random:x"), Catch::Contains("random:x"));
  CHECK_THAT(message("random:0.5:-1"), Catch::Contains("SEED"));
  CHECK_THAT(message("-1"), Catch::Contains("'-1'"));
}
