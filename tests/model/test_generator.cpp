// test_generator.cpp — the streaming generator: determinism, missing markers, memory over a long
// run, the divergence guard, batching, world placement and teacher-forced scoring.
#include "flow/core/error.h"
#include "flow/model/development_model.h"
#include "flow/model/generator.h"
#include "flow/motion/augment.h"
#include "flow/motion/synthetic_walk.h"

#include <catch2/catch.hpp>

#ifdef __GLIBC__
#include <malloc.h>
#endif

#include <cmath>

namespace {

using flow::Variant;

Eigen::MatrixXf walk_controls(int batch, int t) {  // the walk's own controls, repeated
  static const flow::Features walk = flow::development_walk();
  return walk.controls.col(t % walk.frames()).replicate(1, batch);
}

Eigen::MatrixXf run(flow::Generator& gen, int frames) {  // column t: the poses of sequence 0
  Eigen::MatrixXf poses(flow::kPoseDim, frames);
  for (int t = 0; t < frames; ++t) {
    flow::step(gen, walk_controls(gen.batch, t));
    poses.col(t) = gen.pose.col(0);
  }
  return poses;
}

}  // namespace

TEST_CASE("generator: deterministic for a seed, different for another", "[generator]") {
  for (Variant v : {Variant::MG, Variant::SMG, Variant::STMG}) {
    const flow::FlowModel model = flow::make_development_model(v, 3, flow::small_hyperparameters());
    flow::Generator a = flow::make_generator(model, 1), b = flow::make_generator(model, 1);
    flow::Generator c = flow::make_generator(model, 1);
    flow::start_from_model_seed(a, 0, 11);
    flow::start_from_model_seed(b, 0, 11);
    flow::start_from_model_seed(c, 0, 12);
    const Eigen::MatrixXf pa = run(a, 40), pb = run(b, 40), pc = run(c, 40);
    CHECK(pa == pb);
    CHECK((pa - pc).cwiseAbs().maxCoeff() > 1e-3f);
    CHECK(pa.allFinite());
    CHECK_FALSE(a.diverged(0));
    CHECK(a.frames[0] == 40);

    flow::restart(a, 0, 11);  // a restart replays the sequence
    CHECK(run(a, 40) == pa);
  }
}

TEST_CASE("generator: temperature 0 samples z = 0 whatever the seed", "[generator]") {
  const flow::FlowModel model = flow::make_development_model(Variant::STMG, 4, flow::small_hyperparameters());
  flow::GeneratorOptions mode;
  mode.temperature = 0.0f;
  flow::Generator a = flow::make_generator(model, 1, mode);
  flow::Generator b = flow::make_generator(model, 1, mode);
  flow::start_from_model_seed(b, 0, 99);
  CHECK(run(a, 10) == run(b, 10));
  CHECK(a.z.isZero(0));
}

TEST_CASE("generator: masked history entries are -mean/std, for seed and generated frames", "[generator]") {
  const flow::FlowModel model = flow::make_development_model(Variant::SMG, 5, flow::small_hyperparameters());
  const flow::MarkerMask missing = flow::parse_markers("right-arm,Head");
  flow::Generator gen = flow::make_generator(model, 2);
  flow::set_missing(gen, 0, missing);
  flow::start_from_model_seed(gen, 0, 1);  // column 1 keeps every marker
  const int history = model.history();
  const auto check_history = [&] {
    for (int t = 0; t < history; ++t)
      for (int i = 0; i < flow::kPoseDim; ++i) {
        const float masked = gen.history(flow::kPoseDim * t + i, 0);
        if (missing[size_t(i / 3)])
          REQUIRE(masked == Approx(-model.norm.pose_mean[i] / model.norm.pose_std[i]).margin(1e-5));
        else
          REQUIRE(masked == gen.history(flow::kPoseDim * t + i, 1));  // same seed poses, same values
      }
  };
  check_history();
  for (int t = 0; t < history + 3; ++t) flow::step(gen, walk_controls(2, t));
  for (int t = 0; t < history; ++t)  // generated entries now fill the window
    for (int i = 0; i < flow::kPoseDim; ++i)
      if (missing[size_t(i / 3)])
        REQUIRE(gen.history(flow::kPoseDim * t + i, 0) ==
                Approx(-model.norm.pose_mean[i] / model.norm.pose_std[i]).margin(1e-5));
  // The newest entry is the generated pose, complete except for the mask.
  const float* newest = gen.history.col(0).data() + flow::kPoseDim * (history - 1);
  for (int i = 0; i < flow::kPoseDim; ++i)
    if (!missing[size_t(i / 3)])
      REQUIRE(newest[i] == Approx((gen.pose(i, 0) - model.norm.pose_mean[i]) / model.norm.pose_std[i]).margin(1e-4));
  CHECK(gen.pose.allFinite());
}

TEST_CASE("generator: 10,000 frames with a limb masked, no NaN and no allocation", "[generator]") {
  const flow::FlowModel model = flow::make_development_model(Variant::STMG, 6, flow::small_hyperparameters());
  flow::Generator gen = flow::make_generator(model, 1);
  flow::set_missing(gen, 0, flow::parse_markers("left-leg"));
  flow::restart(gen, 0, 7);
  const Eigen::MatrixXf controls = walk_controls(1, 3);
  flow::step(gen, controls);  // warm
  const float* buffers[] = {gen.history.data(), gen.controls.data(),        gen.pose.data(),           gen.world.data(),
                            gen.work.x.data(),  gen.work.lstm_input.data(), gen.state.lstm[0].h.data()};
#ifdef __GLIBC__
  const size_t heap_before = mallinfo2().uordblks;
#endif
  bool finite = true;
  for (int t = 0; t < 10000; ++t) {
    flow::step(gen, controls);
    finite = finite && gen.pose.allFinite() && gen.world.allFinite() && std::isfinite(gen.log_likelihood[0]);
  }
#ifdef __GLIBC__
  CHECK(mallinfo2().uordblks == heap_before);
#endif
  const float* after[] = {gen.history.data(), gen.controls.data(),        gen.pose.data(),           gen.world.data(),
                          gen.work.x.data(),  gen.work.lstm_input.data(), gen.state.lstm[0].h.data()};
  for (size_t i = 0; i < std::size(buffers); ++i) CHECK(buffers[i] == after[i]);
  CHECK(finite);
  CHECK_FALSE(gen.diverged(0));
  CHECK(gen.frames[0] == 10001);
}

TEST_CASE("generator: the divergence guard stops a blown-up sequence until restart", "[generator]") {
  flow::FlowModel model = flow::make_development_model(Variant::MG, 8, flow::small_hyperparameters());
  const Eigen::VectorXf logs = model.flow_steps[0].actnorm.logs;
  model.flow_steps[0].actnorm.logs.setConstant(-12.0f);  // the inverse divides by e^-12: poses explode
  flow::prepare(model);
  flow::Generator gen = flow::make_generator(model, 2);
  flow::restart(gen, 0, 1);
  const Eigen::VectorXf last_seed = gen.pose.col(0);
  for (int t = 0; t < 5; ++t) flow::step(gen, walk_controls(2, t));
  CHECK(gen.diverged(0));
  CHECK(gen.diverged(1));
  CHECK(gen.diverged_at[0] == 0);
  CHECK(gen.frames[0] == 0);
  CHECK(Eigen::VectorXf(gen.pose.col(0)) == last_seed);  // the last good frame is kept
  CHECK(std::isnan(gen.log_likelihood[0]));

  model.flow_steps[0].actnorm.logs = logs;  // repaired: restart runs again
  flow::prepare(model);
  flow::restart(gen, 0, 1);
  for (int t = 0; t < 20; ++t) flow::step(gen, walk_controls(2, t));
  CHECK_FALSE(gen.diverged(0));
  CHECK(gen.frames[0] == 20);
  CHECK(gen.diverged(1));  // the other sequence was not restarted
  CHECK(gen.pose.col(0).allFinite());

  gen.options.temperature = std::numeric_limits<float>::infinity();  // NaN and Inf are caught too
  flow::step(gen, walk_controls(2, 0));
  CHECK(gen.diverged_at[0] == 20);
  CHECK(gen.pose.allFinite());
}

TEST_CASE("generator: a batch of B equals B single runs", "[generator]") {
  const flow::FlowModel model = flow::make_development_model(Variant::STMG, 9, flow::small_hyperparameters());
  const flow::MarkerMask masks[] = {flow::MarkerMask{}, flow::parse_markers("arms"), flow::parse_markers("Hip")};
  flow::Generator batch = flow::make_generator(model, 3);
  for (int b = 0; b < 3; ++b) {
    flow::set_missing(batch, b, masks[b]);
    flow::restart(batch, b, 20 + b);
  }
  std::vector<Eigen::MatrixXf> batched(3, Eigen::MatrixXf(flow::kPoseDim, 15));
  for (int t = 0; t < 15; ++t) {
    flow::step(batch, walk_controls(3, t));
    for (int b = 0; b < 3; ++b) batched[b].col(t) = batch.pose.col(b);
  }
  for (int b = 0; b < 3; ++b) {
    flow::Generator single = flow::make_generator(model, 1);
    flow::set_missing(single, 0, masks[b]);
    flow::restart(single, 0, 20 + b);
    const Eigen::MatrixXf alone = run(single, 15);
    CHECK((alone - batched[b]).cwiseAbs().maxCoeff() < 1e-3f);
  }
}

TEST_CASE("generator: world markers follow the integrated controls as to_world does", "[generator]") {
  const flow::FlowModel model = flow::make_development_model(Variant::SMG, 10, flow::small_hyperparameters());
  const flow::Features walk = flow::development_walk();
  const int history = model.history(), frames = 30;
  flow::Generator gen = flow::make_generator(model, 1);
  flow::RootState start{0.4, -2.0, 0.7};
  flow::start(gen, 0, walk.poses.leftCols(history), walk.controls.leftCols(history), start, 3);
  flow::Features all;
  all.fps = model.fps;
  all.start = start;
  all.poses = walk.poses.leftCols(history + frames);
  all.controls = walk.controls.leftCols(history + frames);
  Eigen::MatrixXf world(flow::kPoseDim, frames);
  for (int t = 0; t < frames; ++t) {
    flow::step(gen, walk.controls.col(history + t));
    all.poses.col(history + t) = gen.pose.col(0);
    world.col(t) = gen.world.col(0);
  }
  const flow::Clip expected = flow::to_world(all);
  CHECK((expected.markers.rightCols(frames) - world).cwiseAbs().maxCoeff() < 1e-4f);
}

TEST_CASE("generator: scoring what it generated gives back its log-likelihood", "[generator]") {
  for (Variant v : {Variant::MG, Variant::STMG}) {
    const flow::FlowModel model = flow::make_development_model(v, 12, flow::small_hyperparameters());
    const int history = model.history(), frames = 25;
    flow::Generator gen = flow::make_generator(model, 1);
    flow::Features clip;
    clip.fps = model.fps;
    // The seed's history, then the generated frames (the seed has only history + 10 frames).
    clip.poses.resize(flow::kPoseDim, history + frames);
    clip.controls.resize(flow::kControlDim, history + frames);
    clip.poses.leftCols(history) = model.seed_poses.leftCols(history);
    clip.controls.leftCols(history) = model.seed_controls.leftCols(history);
    Eigen::VectorXf generated(frames);
    for (int t = 0; t < frames; ++t) {
      clip.controls.col(history + t) = walk_controls(1, t);
      flow::step(gen, clip.controls.col(history + t));
      clip.poses.col(history + t) = gen.pose.col(0);
      generated[t] = gen.log_likelihood[0];
    }
    flow::Features shorter = clip;  // and scoring is batched over clips of different lengths
    shorter.poses = clip.poses.leftCols(history + 7);
    shorter.controls = clip.controls.leftCols(history + 7);
    const std::vector<Eigen::VectorXf> scores = flow::score(model, {clip, shorter});
    REQUIRE(scores[0].size() == history + frames);
    CHECK(std::isnan(scores[0][history - 1]));
    for (int t = 0; t < frames; ++t) CHECK(scores[0][history + t] == Approx(generated[t]).epsilon(1e-3).margin(1e-2));
    REQUIRE(scores[1].size() == history + 7);
    for (int t = history; t < history + 7; ++t) CHECK(scores[1][t] == Approx(scores[0][t]).epsilon(1e-4).margin(1e-3));
    CHECK_THROWS_AS(flow::score(model, {flow::Features{}}), flow::Error);
  }
}

TEST_CASE("generator: STMG's sliding-window cache changes nothing but the time", "[generator]") {
  const flow::FlowModel model = flow::make_development_model(Variant::STMG, 4, flow::small_hyperparameters());
  flow::Generator cached = flow::make_generator(model, 2), fresh = flow::make_generator(model, 2);
  for (flow::Generator* g : {&cached, &fresh})
    for (int b = 0; b < 2; ++b) flow::start_from_model_seed(*g, b, 21 + b);
  for (int t = 0; t < 60; ++t) {
    std::fill(fresh.state.windows.seen.begin(), fresh.state.windows.seen.end(), uint8_t{0});  // every window new
    flow::step(cached, walk_controls(2, t));
    flow::step(fresh, walk_controls(2, t));
    if (t > 0) CHECK(cached.state.windows.change[0] == flow::WindowChange::Slid);  // the cache was used
    REQUIRE(cached.pose == fresh.pose);
    REQUIRE(cached.log_likelihood == fresh.log_likelihood);
  }
}

TEST_CASE("generator: feet locked between the halves are what joins the history", "[generator][foot_lock]") {
  const flow::FlowModel model = flow::make_development_model(Variant::STMG, 12, flow::small_hyperparameters());
  flow::FootLockOptions always;  // every low, slow-enough foot counts as planted: the lock holds throughout
  always.height_m = always.release_height_m = 10.0f;
  always.lock_mps = always.release_mps = always.release_rise_mps = 100.0f;
  always.unlock_radius_m = 1.0f;
  flow::FootLock lock = flow::make_foot_lock(model.fps, always);
  flow::Generator locked = flow::make_generator(model, 1), raw = flow::make_generator(model, 1);
  const float walking[] = {0.3f / model.fps, 0.0f,
                           0.0f};  // 0.3 m/s forward: 15 cm in 10 frames, within the leg's reach
  const Eigen::Map<const Eigen::Vector3f> control(walking);
  Eigen::Vector3f first_heel;
  float raw_heel_travel = 0;
  for (int t = 0; t < 10; ++t) {
    flow::sample_frame(locked, control);
    flow::sample_frame(raw, control);
    const Eigen::VectorXf sampled = locked.pose.col(0);
    flow::lock_sampled_feet(locked, 0, lock, flow::next_root(locked, 0));
    // Only the legs below the hip joints move.
    for (int m = 0; m < flow::kMarkers; ++m)
      if (m != flow::LKnee && m != flow::RKnee && m != flow::LHeel && m != flow::RHeel && m != flow::LToe &&
          m != flow::RToe)
        REQUIRE(locked.pose.col(0).segment<3>(3 * m) == sampled.segment<3>(3 * m));
    flow::commit_frame(locked);
    flow::commit_frame(raw);
    // The newest history slot is the locked pose, standardized.
    const Eigen::VectorXf newest = locked.history.col(0).tail(flow::kPoseDim);
    const Eigen::VectorXf expected = (locked.pose.col(0) - model.norm.pose_mean).cwiseQuotient(model.norm.pose_std);
    REQUIRE((newest - expected).cwiseAbs().maxCoeff() < 1e-4f);
    const Eigen::Vector3f heel = locked.world.col(0).segment<3>(3 * flow::LHeel);
    if (t == 1) first_heel = heel;  // the first frame has no past speed: the lock touches down on the second
    // Held within the IK's reach of a near-straight mean-pose leg.
    if (t >= 1) CHECK(std::hypot(heel.x() - first_heel.x(), heel.z() - first_heel.z()) < 2e-3f);
    raw_heel_travel =
        std::hypot(raw.world(3 * flow::LHeel, 0) - first_heel.x(), raw.world(3 * flow::LHeel + 2, 0) - first_heel.z());
  }
  CHECK(raw_heel_travel > 0.05f);  // unlocked, the heel went with the body
  CHECK(lock.locked_frames == 9);
  CHECK((locked.pose - raw.pose).cwiseAbs().maxCoeff() > 1e-3f);  // the locked history changed what came next

  // A diverged sequence is left alone.
  flow::FlowModel exploding = model;
  for (flow::FlowStep& step : exploding.flow_steps) step.actnorm.logs.setConstant(-12.0f);
  flow::prepare(exploding);
  flow::Generator blown = flow::make_generator(exploding, 1);
  flow::step(blown, control);
  REQUIRE(blown.diverged(0));
  flow::FootLock untouched = flow::make_foot_lock(model.fps, always);
  flow::sample_frame(blown, control);
  const Eigen::MatrixXf before = blown.pose;
  flow::lock_sampled_feet(blown, 0, untouched, flow::next_root(blown, 0));
  CHECK(blown.pose == before);
  CHECK(untouched.frames == 0);
}

TEST_CASE("generator: step with foot locks is the three halves, column by column", "[generator][foot_lock]") {
  const flow::FlowModel model = flow::make_development_model(Variant::MG, 13, flow::small_hyperparameters());
  flow::Generator batched = flow::make_generator(model, 2), by_hand = flow::make_generator(model, 2);
  std::vector<flow::FootLock> locks(2, flow::make_foot_lock(model.fps)), hand_locks = locks;
  for (int b = 0; b < 2; ++b) {
    flow::start_from_model_seed(batched, b, 31 + b);
    flow::start_from_model_seed(by_hand, b, 31 + b);
  }
  for (int t = 0; t < 40; ++t) {
    flow::step(batched, walk_controls(2, t), locks);
    flow::sample_frame(by_hand, walk_controls(2, t));
    for (int b = 0; b < 2; ++b) flow::lock_sampled_feet(by_hand, b, hand_locks[size_t(b)], flow::next_root(by_hand, b));
    flow::commit_frame(by_hand);
    REQUIRE(batched.world == by_hand.world);
  }
  CHECK(locks[0].frames == 40);
  CHECK(locks[1].frames == 40);

  std::vector<flow::FootLock> none;  // no locks: the raw step
  flow::Generator raw = flow::make_generator(model, 2), plain = flow::make_generator(model, 2);
  for (int t = 0; t < 5; ++t) {
    flow::step(raw, walk_controls(2, t), none);
    flow::step(plain, walk_controls(2, t));
  }
  CHECK(raw.world == plain.world);

  std::vector<flow::FootLock> one(1, flow::make_foot_lock(model.fps));
  CHECK_THROWS_WITH(flow::step(raw, walk_controls(2, 0), one), Catch::Contains("1 foot locks for 2 sequences"));
}
