// test_foot_lock.cpp — live foot locking (flow/motion/foot_lock.h): a sliding stance is held from the
// past alone, bones keep their lengths, only the legs move, nothing pops, still feet are left alone,
// generated walks come out skating about as little as the data, and locked in the loop the model's
// own samples slide less.
#include "flow/core/error.h"
#include "flow/exchange/clip_io.h"
#include "flow/model/generator.h"
#include "flow/model/model_file.h"
#include "flow/motion/foot_contact.h"
#include "flow/motion/foot_lock.h"
#include "flow/motion/synthetic_walk.h"
#include "tests/generated_walk.h"
#include "tests/motion/foot_measures.h"
#include "tests/test_data.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <utility>

namespace {

using namespace footmeasures;

// The clip run through one lock, frame by frame, as the viewer runs it.
flow::Clip locked(const flow::Clip& raw, const flow::FootLockOptions& options = {}, int* locked_frames = nullptr) {
  flow::FootLock lock = flow::make_foot_lock(raw.fps, options);
  flow::Clip out = raw;
  for (int t = 0; t < out.frames(); ++t) flow::lock_feet(lock, out.markers.col(t).data());
  if (locked_frames) *locked_frames = lock.locked_frames;
  return out;
}

// Bounds (targets, not measurements). A heel's lock is within the radius of the raw heel; the offset
// handed over at lift-off keeps its velocity and grows by at most v / (e y) (y = 2 ln 2 / half-life)
// for a foot lifting at v <= release_mps: 2.6 cm at 1 m/s; a toe may lie another toe_radius_m (3 cm)
// off where the heel carries it. 6 cm over the radius.
constexpr float kShiftSlack = 0.06f;
// The data's own heel skating on the 46 test-split Bandai walks, median / mean m/s (foot_cleanup's test).
constexpr double kDataMedianMps = 0.048, kDataMeanMps = 0.133;

}  // namespace

TEST_CASE("foot lock: a sliding stance is held from the past alone, bones keep their lengths, only the legs move",
          "[foot_lock]") {
  flow::WalkOptions o;
  o.seconds = 6.0f;
  o.slide_mps = 0.12f;  // each planted foot slides ~8 cm forward through its stance: within the radius
  const flow::Clip raw = flow::synthetic_walk(o).clip;
  int frames_locked = 0;
  const flow::Clip out = locked(raw, {}, &frames_locked);
  const flow::SkateStats before = heel_skating({raw}), after = heel_skating({out});
  INFO("heel skating mean: raw " << before.mean_mps << ", locked " << after.mean_mps << " m/s; added acceleration "
                                 << added_acceleration(raw, out) << " m/s^2 (raw legs " << leg_acceleration(raw)
                                 << "); max shift " << max_shift(raw, out) << " m; " << frames_locked << " of "
                                 << raw.frames() << " frames locked");
  CHECK(before.mean_mps > 0.1);
  CHECK(frames_locked > raw.frames() / 2);
  CHECK(after.mean_mps < 0.35 * before.mean_mps);
  CHECK(bone_change(raw, out) < 1e-3f);
  for (int m = 0; m < flow::kMarkers; ++m) {
    const bool leg = std::find(std::begin(kLegMarkers), std::end(kLegMarkers), m) != std::end(kLegMarkers);
    if (!leg) CHECK(out.markers.middleRows(3 * m, 3) == raw.markers.middleRows(3 * m, 3));
  }
  // Online there is no easing in before touch-down: the foot stops on its lock at the speed it slid
  // (here 0.12 m/s), so the lock adds less than the legs' own peak.
  CHECK(added_acceleration(raw, out) < 0.5f * leg_acceleration(raw));
  CHECK(max_shift(raw, out) <= flow::FootLockOptions{}.unlock_radius_m + kShiftSlack);
}

TEST_CASE("foot lock: planted feet that do not slide are left where they are", "[foot_lock]") {
  const flow::Clip raw = flow::synthetic_walk({}).clip;
  const flow::Clip out = locked(raw);
  // Online, a lift-off is seen one frame late: on that frame the foot is still shown at its lock
  // (the synthetic foot lifts 3.3 cm in it), then eased onto the raw one over a few frames. A foot
  // that has been still for two frames is shown within a few mm of where it is.
  float still_shift = 0;
  int still_frames = 0;
  for (int t = 2; t < raw.frames(); ++t)
    for (const auto& [heel, toe] : {std::pair{flow::LHeel, flow::LToe}, std::pair{flow::RHeel, flow::RToe}}) {
      bool still = true;
      for (int m : {heel, toe})
        still = still && flow::marker_at(raw.markers, t, m) == flow::marker_at(raw.markers, t - 2, m);
      if (!still) continue;
      ++still_frames;
      for (int m : {heel, toe})
        still_shift =
            std::max(still_shift, (flow::marker_at(out.markers, t, m) - flow::marker_at(raw.markers, t, m)).norm());
    }
  INFO("max shift " << max_shift(raw, out) << " m; on the " << still_frames << " still feet " << still_shift << " m");
  CHECK(still_frames > raw.frames() / 2);
  CHECK(still_shift < 0.005f);
  CHECK(max_shift(raw, out) < 0.05f);
  CHECK(bone_change(raw, out) < 1e-3f);
}

TEST_CASE("foot lock: the leash bounds how far a foot is moved; a fast foot is never held", "[foot_lock]") {
  flow::WalkOptions o;
  o.slide_mps = 0.3f;  // ~20 cm per stance: beyond a 5 cm leash
  const flow::Clip raw = flow::synthetic_walk(o).clip;
  flow::FootLockOptions small;
  small.unlock_radius_m = 0.05f;
  const flow::Clip wide = locked(raw), narrow = locked(raw, small);
  INFO("max shift: radius 0.1 m " << max_shift(raw, wide) << " m, 0.05 m " << max_shift(raw, narrow)
                                  << " m; heel skating mean raw " << heel_skating({raw}).mean_mps << ", 0.1 m "
                                  << heel_skating({wide}).mean_mps << ", 0.05 m " << heel_skating({narrow}).mean_mps
                                  << " m/s");
  CHECK(max_shift(raw, narrow) <= small.unlock_radius_m + kShiftSlack);
  CHECK(max_shift(raw, narrow) < max_shift(raw, wide));
  CHECK(heel_skating({wide}).mean_mps <= heel_skating({narrow}).mean_mps);
  CHECK(heel_skating({narrow}).mean_mps < heel_skating({raw}).mean_mps);
  CHECK(bone_change(raw, narrow) < 1e-3f);

  // A foot dragged along the floor faster than the lock speed is swinging, not planted.
  flow::Clip drag = raw;
  for (int t = 0; t < drag.frames(); ++t)
    for (int m : {flow::LHeel, flow::LToe})
      drag.markers(3 * m + 2, t) = raw.markers(3 * m + 2, 0) + 1.5f * float(t) / raw.fps;
  flow::FootLock lock = flow::make_foot_lock(drag.fps);
  for (int t = 0; t < drag.frames(); ++t) {
    flow::lock_feet(lock, drag.markers.col(t).data());
    CHECK_FALSE(flow::is_locked(lock, flow::LHeel));
  }
}

TEST_CASE("foot lock: reset starts over exactly; bad options are refused", "[foot_lock]") {
  flow::WalkOptions o;
  o.slide_mps = 0.2f;
  const flow::Clip raw = flow::synthetic_walk(o).clip;
  flow::FootLock lock = flow::make_foot_lock(raw.fps);
  flow::Clip first = raw, second = raw;
  bool ever_locked = false;
  for (int t = 0; t < raw.frames(); ++t) {
    flow::lock_feet(lock, first.markers.col(t).data());
    ever_locked = ever_locked || flow::is_locked(lock, flow::LHeel) || flow::is_locked(lock, flow::RToe);
  }
  CHECK(ever_locked);
  flow::reset(lock);
  for (int t = 0; t < raw.frames(); ++t) flow::lock_feet(lock, second.markers.col(t).data());
  CHECK(first.markers == second.markers);
  CHECK_FALSE(flow::is_locked(lock, flow::Head));

  const auto with = [](auto set) {
    flow::FootLockOptions options;
    set(options);
    return options;
  };
  CHECK_THROWS_AS(flow::make_foot_lock(0.0f), flow::Error);
  CHECK_THROWS_AS(flow::make_foot_lock(NAN), flow::Error);
  CHECK_THROWS_AS(flow::make_foot_lock(20, with([](auto& x) { x.unlock_radius_m = -1; })), flow::Error);
  CHECK_THROWS_AS(flow::make_foot_lock(20, with([](auto& x) { x.halflife_s = 0; })), flow::Error);
  CHECK_THROWS_AS(flow::make_foot_lock(20, with([](auto& x) { x.release_mps = 0.5f; })), flow::Error);
  CHECK_THROWS_AS(flow::make_foot_lock(20, with([](auto& x) { x.height_m = NAN; })), flow::Error);
}

TEST_CASE("foot lock: test-split mocap walks are barely touched and skate no more", "[foot_lock][data]") {
  REQUIRE_SHARED_DATA();
  Corrections k;
  for (const char* name :
       {"dataset-2_walk-turn-right_normal_032", "dataset-2_walk_active_031", "dataset-2_walk-turn-right_masculine_029",
        "dataset-2_walk_normal_024", "dataset-2_walk_youthful_026"}) {
    const flow::Clip raw = flow::load_clip(testdata::bandai_clip(name));
    k.add(raw, locked(raw));
    // Held to three quarters of the legs' own peak (foot cleanup, which eases in before touch-down
    // and sees lift-off coming, to half): online, a foot stops on its lock at the speed it landed
    // and is let go a frame after it lifted.
    CHECK(k.added < 0.75f * k.leg);
  }
  const flow::SkateStats r = heel_skating(k.raw), c = heel_skating(k.out);
  INFO(k.summary("raw", "locked"));
  CHECK(k.worst_shift <= flow::FootLockOptions{}.unlock_radius_m + kShiftSlack);
  CHECK(k.worst_bone <= 1e-3f);
  CHECK(c.mean_mps <= r.mean_mps);
  CHECK(c.median_mps <= r.median_mps);
}

TEST_CASE("foot lock: generated walks come out skating about as little as the data", "[foot_lock][model]") {
  if (testgen::shipped_model("stmg").empty()) {
    WARN("skipped: no shipped models in assets/models");
    return;
  }
  Corrections k;
  for (const char* name : {"mg", "stmg"})
    for (uint64_t seed : {1, 2}) {
      const flow::Clip raw = testgen::generated_walk(testgen::shipped_model(name), seed);
      k.add(raw, locked(raw));
    }
  const flow::SkateStats c = heel_skating(k.out);
  INFO(k.summary("generated", "locked"));
  CHECK(k.worst_bone <= 1e-3f);
  CHECK(k.worst_added < k.worst_leg);
  CHECK(k.worst_shift <= flow::FootLockOptions{}.unlock_radius_m + kShiftSlack);
  CHECK(c.median_mps <= 1.5 * kDataMedianMps);
  CHECK(c.mean_mps <= 1.5 * kDataMeanMps);
}

// In the loop, as the viewer runs it: the locked pose joins the history, so the model conditions
// on planted feet, and its own samples (before their lock) slide less than with a raw history.
TEST_CASE("foot lock: locked feet in the history make the model's own samples slide less", "[foot_lock][model]") {
  if (testgen::shipped_model("stmg-robust").empty() || testgen::shipped_model("mg").empty()) {
    WARN("skipped: no shipped models in assets/models");
    return;
  }
  for (const char* name : {"stmg-robust", "mg"}) {
    const flow::FlowModel model = flow::load_model(testgen::shipped_model(name));
    std::vector<flow::Clip> free_samples, locked_samples;
    for (uint64_t seed : {1, 2, 3}) {
      flow::GeneratorOptions options;
      options.temperature = 0.8f;
      flow::Generator free = flow::make_generator(model, 1, options), held = flow::make_generator(model, 1, options);
      flow::start_from_model_seed(free, 0, seed);
      flow::start_from_model_seed(held, 0, seed);
      flow::FootLock lock = flow::make_foot_lock(model.fps);
      flow::Clip a, b;
      a.fps = b.fps = model.fps;
      a.markers.resize(flow::kPoseDim, 200), b.markers.resize(flow::kPoseDim, 200);
      for (int t = 0; t < 200; ++t) {
        const float turn = t < 100 ? 0.0f : float(20 * M_PI / 180) / model.fps;
        const Eigen::Vector3f control(1.3f / model.fps, 0.0f, turn);
        flow::step(free, control);
        a.markers.col(t) = free.world.col(0);
        flow::sample_frame(held, control);
        const flow::RootState root = flow::next_root(held, 0);
        flow::place_pose(held.pose.col(0).data(), root, b.markers.col(t).data());  // the sample, before its lock
        flow::lock_sampled_feet(held, 0, lock, root);
        flow::commit_frame(held);
      }
      free_samples.push_back(a), locked_samples.push_back(b);
    }
    const flow::SkateStats free_skate = heel_skating(free_samples), held_skate = heel_skating(locked_samples);
    INFO(name << ": the samples' heel skating, median / mean m/s: raw history " << free_skate.median_mps << " / "
              << free_skate.mean_mps << ", locked history " << held_skate.median_mps << " / " << held_skate.mean_mps);
    CHECK(held_skate.median_mps < free_skate.median_mps);
  }
}
