// test_foot_cleanup.cpp — foot-contact cleanup (flow/motion/foot_cleanup.h): planted feet stay
// planted, bones keep their lengths, no marker moves much more than the unlock radius and the
// correction never pops; on test-split mocap walks and generated walks the cleaned feet skate no
// more than 1.2x the mocap data's own.
#include "flow/core/error.h"
#include "flow/exchange/clip_io.h"
#include "flow/motion/foot_cleanup.h"
#include "flow/motion/foot_contact.h"
#include "flow/motion/synthetic_walk.h"
#include "tests/generated_walk.h"
#include "tests/motion/foot_measures.h"
#include "tests/test_data.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

namespace {

using namespace footmeasures;

// The bounds the cleanup is held to (targets, not measurements).
// Shift: no target is farther than the radius from its raw marker, but the correction handed to the
// springs at a stance's ends keeps its velocity, so it still grows a little: by at most v / (e y)
// for an end at speed v (y = 2 ln 2 / half-life), 1.8 cm at the 0.7 m/s a planted marker may move;
// the toe, placed at the foot's length from the heel, also turns with the foot as the heel rises
// (~2 cm more). 4 cm.
constexpr float kShiftSlack = 0.04f;
// Acceleration: a cleanup that only re-times a foot's own stops adds less than the motion itself
// has; more reads as a pop. Held to half the raw legs' own peak acceleration (a smoothstep blend,
// tried first, added more than the legs' own peak).
constexpr float kAddedShare = 0.5f;
// Skating target: the mocap data's own heel skating, median / mean over contact frames, on the 46
// test-split Bandai walks (0.048 / 0.133 m/s); cleaned motion may skate at most 1.2x that.
constexpr double kDataMedianMps = 0.048, kDataMeanMps = 0.133, kSkateShare = 1.2;

}  // namespace

TEST_CASE("foot cleanup: a sliding stance is cleaned, bones keep their lengths, only the legs move", "[foot_cleanup]") {
  flow::WalkOptions o;
  o.seconds = 6.0f;
  const flow::Walk walk = flow::synthetic_walk(o);
  o.slide_mps = 0.12f;  // each planted foot slides ~8 cm forward through its stance: within the radius
  const flow::Clip raw = flow::synthetic_walk(o).clip;
  flow::FootCleanupReport report;
  const flow::Clip clean = flow::clean_feet(raw, {}, &report);
  const flow::SkateStats before = heel_skating({raw}), after = heel_skating({clean}), truth = heel_skating({walk.clip});
  INFO("heel skating mean: raw " << before.mean_mps << ", cleaned " << after.mean_mps << ", unslid " << truth.mean_mps
                                 << " m/s; " << report.heel_contacts << " heel contacts; added acceleration "
                                 << added_acceleration(raw, clean) << " m/s^2 (raw legs " << leg_acceleration(raw)
                                 << "); max shift " << max_shift(raw, clean) << " m");
  CHECK(report.heel_contacts >= 8);
  CHECK(before.mean_mps > 0.1);
  CHECK(report.followed == 0);  // one still target holds each stance
  CHECK(after.mean_mps < 0.25 * before.mean_mps);
  CHECK(bone_change(raw, clean) < 1e-3f);
  for (int m = 0; m < flow::kMarkers; ++m) {
    const bool leg = std::find(std::begin(kLegMarkers), std::end(kLegMarkers), m) != std::end(kLegMarkers);
    if (!leg) CHECK(clean.markers.middleRows(3 * m, 3) == raw.markers.middleRows(3 * m, 3));
  }
  CHECK(added_acceleration(raw, clean) < kAddedShare * leg_acceleration(raw));
  CHECK(max_shift(raw, clean) <= flow::FootCleanupOptions{}.unlock_radius_m + kShiftSlack);
  CHECK(std::abs(report.max_shift_m - max_shift(raw, clean)) < 1e-5f);
}

TEST_CASE("foot cleanup: the unlock radius bounds how far a foot is moved", "[foot_cleanup]") {
  flow::WalkOptions o;
  o.slide_mps = 0.3f;  // ~20 cm per stance: one target at its middle holds it within 0.1 m, not 0.05 m
  const flow::Clip raw = flow::synthetic_walk(o).clip;
  flow::FootCleanupOptions small;
  small.unlock_radius_m = 0.05f;
  flow::FootCleanupReport wide, narrow;
  const flow::Clip cleaned_wide = flow::clean_feet(raw, {}, &wide), released = flow::clean_feet(raw, small, &narrow);
  INFO("max shift: radius 0.1 m " << max_shift(raw, cleaned_wide) << " m (" << wide.followed << " of "
                                  << wide.heel_contacts << " + " << wide.toe_contacts
                                  << " stances followed), radius 0.05 m " << max_shift(raw, released) << " m ("
                                  << narrow.followed << " followed); heel skating mean raw "
                                  << heel_skating({raw}).mean_mps << ", radius 0.1 m "
                                  << heel_skating({cleaned_wide}).mean_mps << ", 0.05 m "
                                  << heel_skating({released}).mean_mps << " m/s");
  CHECK(narrow.followed > 0);
  CHECK(max_shift(raw, cleaned_wide) <= flow::FootCleanupOptions{}.unlock_radius_m + kShiftSlack);
  CHECK(max_shift(raw, released) <= small.unlock_radius_m + kShiftSlack);
  CHECK(max_shift(raw, released) < max_shift(raw, cleaned_wide));
  CHECK(added_acceleration(raw, released) < kAddedShare * leg_acceleration(raw));
  CHECK(bone_change(raw, released) < 1e-3f);
  // A followed target moves only by the slide's excess over the radius (~20 - 2 x 5 cm of ~20): it
  // skates, about half as much as the raw foot.
  CHECK(heel_skating({released}).mean_mps <= 0.75 * heel_skating({raw}).mean_mps);
  CHECK(heel_skating({cleaned_wide}).mean_mps <= heel_skating({released}).mean_mps);
}

TEST_CASE("foot cleanup: bad options are refused", "[foot_cleanup]") {
  const flow::Clip raw = flow::synthetic_walk({}).clip;
  const auto with = [](auto set) {
    flow::FootCleanupOptions o;
    set(o);
    return o;
  };
  CHECK_THROWS_AS(flow::clean_feet(raw, with([](auto& o) { o.unlock_radius_m = -1.0f; })), flow::Error);
  CHECK_THROWS_AS(flow::clean_feet(raw, with([](auto& o) { o.unlock_radius_m = NAN; })), flow::Error);
  CHECK_THROWS_AS(flow::clean_feet(raw, with([](auto& o) { o.halflife_s = 0.0f; })), flow::Error);
  CHECK_THROWS_AS(flow::clean_feet(raw, with([](auto& o) { o.settle_mps = 0.0f; })), flow::Error);
}

TEST_CASE("foot cleanup: test-split mocap walks are not dragged, pop-free and skate no more", "[foot_cleanup][data]") {
  REQUIRE_SHARED_DATA();
  // Test-split walks (TEST_SPLIT_proposed.txt), among them the two the old cleanup dragged a foot
  // furthest on (turn-right_normal_032: 25.5 cm, walk_active_031: 22.3 cm).
  const flow::FootCleanupOptions options;
  Corrections k;
  for (const char* name :
       {"dataset-2_walk-turn-right_normal_032", "dataset-2_walk_active_031", "dataset-2_walk-turn-right_masculine_029",
        "dataset-2_walk_normal_024", "dataset-2_walk_youthful_026"}) {
    const flow::Clip raw = flow::load_clip(testdata::bandai_clip(name));
    k.add(raw, flow::clean_feet(raw, options));
    CHECK(k.added < kAddedShare * k.leg);  // per clip: each clip's additions against its own legs
  }
  const flow::SkateStats r = heel_skating(k.raw), c = heel_skating(k.out);
  INFO(k.summary("raw", "cleaned"));
  CHECK(k.worst_shift <= options.unlock_radius_m + kShiftSlack);
  CHECK(k.worst_bone <= 1e-3f);
  CHECK(c.mean_mps <= kSkateShare * r.mean_mps);
  CHECK(c.median_mps <= kSkateShare * r.median_mps);
}

TEST_CASE("foot cleanup: generated walks skate no more than the data, within the radius, without pops",
          "[foot_cleanup][model]") {
  const std::string model = testgen::shipped_model("stmg");
  if (model.empty()) {
    WARN("skipped: no shipped models in assets/models");
    return;
  }
  const flow::FootCleanupOptions options;
  Corrections k;
  for (const char* name : {"mg", "stmg"})
    for (uint64_t seed : {1, 2}) {
      const flow::Clip raw = testgen::generated_walk(testgen::shipped_model(name), seed);
      k.add(raw, flow::clean_feet(raw, options));
    }
  const flow::SkateStats c = heel_skating(k.out);
  INFO(k.summary("generated", "cleaned"));
  CHECK(k.worst_bone <= 1e-3f);
  // Held to the raw legs' own peak, not half of it as on mocap: generated stances jitter (a planted
  // toe at 0.8 m/s one frame, 0.2 the next), and holding such a foot still adds that jitter,
  // negated, to the correction (~half the legs' peak), though the cleaned legs accelerate less.
  CHECK(k.worst_added < k.worst_leg);
  CHECK(k.worst_shift <= options.unlock_radius_m + kShiftSlack);
  // Generated heels slide farther per stance than mocap heels: one target at each stance's middle holds
  // it within the radius, and the few that slide farther follow only by the excess.
  CHECK(c.median_mps <= kSkateShare * kDataMedianMps);
  CHECK(c.mean_mps <= kSkateShare * kDataMeanMps);
}
