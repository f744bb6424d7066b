// bench_generate.cpp — the generator and reconstruction at the shipped sizes and precision, random weights:
//   BM_<V>_generate_stream        one sequence, one frame per iteration (the viewer's case)
//   BM_<V>_generate_batch/B       B sequences per iteration (offline generation)
//   BM_<V>_reconstruct_single     a 30 s clip (600 frames), one at a time
//   BM_<V>_reconstruct_batch/B    B such clips as columns of one batch
//   BM_foot_lock                  live foot locking of one frame (foot_lock.h) on a walk whose stances slide
//   BM_root_follow                root motion of one frame (root_follow.h): the command fed back, the root moved
//   BM_STMG_generate_stream_follow  the stream with root motion on (the viewer's one-character default)
// Counters: frames_per_s (generated or reconstructed frames), s_per_frame, and for the stream the
// memory-bandwidth bound, the weight bytes one frame reads at ~85 GB/s.
#include "flow/model/development_model.h"
#include "flow/model/generator.h"
#include "flow/model/reconstruct.h"
#include "flow/motion/foot_lock.h"
#include "flow/motion/root_follow.h"
#include "flow/motion/synthetic_walk.h"

#include <benchmark/benchmark.h>

namespace {

using flow::Variant;

// Int8 LSTMs and float16 output layers, as the shipped models store them (flow::set_weight_format).
flow::FlowModel shipped_like(Variant v) {
  flow::FlowModel model = flow::make_development_model(v, 1, flow::default_hyperparameters(v));
  flow::set_weight_format(model, flow::WeightFormat::I8);
  return model;
}

const flow::FlowModel& model_of(Variant v) {  // built once per variant
  static const flow::FlowModel models[] = {shipped_like(Variant::MG), shipped_like(Variant::SMG),
                                           shipped_like(Variant::STMG)};
  return models[int(v)];
}

void report(benchmark::State& state, double frames_per_iteration) {
  const double frames = double(state.iterations()) * frames_per_iteration;
  state.counters["frames_per_s"] = benchmark::Counter(frames, benchmark::Counter::kIsRate);
  state.counters["s_per_frame"] = benchmark::Counter(frames, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void generate(benchmark::State& state, Variant v, int batch, bool follow_feet = false) {
  const flow::FlowModel& model = model_of(v);
  flow::GeneratorOptions options;
  options.follow_feet = follow_feet;
  flow::Generator gen = flow::make_generator(model, batch, options);
  const Eigen::MatrixXf controls = flow::controls_from_rates(1.3f, 0.0f, 10.0f, model.fps).replicate(1, batch);
  for (auto _ : state) {
    flow::step(gen, controls);
    benchmark::DoNotOptimize(gen.pose.data());
  }
  report(state, batch);
  if (batch == 1) state.counters["bound_us"] = double(flow::frame_weight_bytes(model)) / 85e9 * 1e6;
}

void reconstruct(benchmark::State& state, Variant v, int batch) {
  const flow::FlowModel& model = model_of(v);
  flow::WalkOptions o;
  o.seconds = 30.0f;
  o.turn_dps = 10.0f;
  const std::vector<flow::Clip> clips(size_t(batch), flow::synthetic_walk(o).clip);
  const int frames = clips[0].frames();
  const std::vector<std::vector<flow::MarkerMask>> missing(
      size_t(batch), flow::missing_on_frames(flow::parse_markers("left-leg"), frames, 0, frames));
  for (auto _ : state) benchmark::DoNotOptimize(flow::reconstruct(model, clips, missing));
  report(state, double(batch) * frames);
}

// What the viewer adds to a driven model's frame when it locks the feet: one frame of a 6 s walk per
// iteration, its heels sliding 0.3 m/s in stance as a generated stance may, the lock reset at each loop.
void BM_foot_lock(benchmark::State& state) {
  flow::WalkOptions o;
  o.slide_mps = 0.3f;
  const flow::Clip walk = flow::synthetic_walk(o).clip;
  flow::FootLock lock = flow::make_foot_lock(walk.fps);
  Eigen::VectorXf pose(flow::kPoseDim);
  int t = 0;
  for (auto _ : state) {
    if (t == walk.frames()) t = 0, flow::reset(lock);
    pose = walk.markers.col(t++);
    flow::lock_feet(lock, pose.data());
    benchmark::DoNotOptimize(pose.data());
  }
  report(state, 1);
}

// Root motion's own cost per frame: a 6 s walk's body-frame poses, the command fed back and the root
// moved with the planted heel, the state reset at each loop.
void BM_root_follow(benchmark::State& state) {
  flow::WalkOptions o;
  o.slide_mps = 0.3f;
  const flow::Clip walk = flow::synthetic_walk(o).clip;
  flow::RootFollow follow = flow::make_root_follow(walk.fps);
  const Eigen::Vector3f command = flow::controls_from_rates(1.3f, 0.0f, 0.0f, walk.fps);
  Eigen::VectorXf body(flow::kPoseDim);
  int t = 0;
  for (auto _ : state) {
    if (t == walk.frames()) t = 0, flow::reset(follow, {});
    body = walk.markers.col(t++);
    for (int m = 0; m < flow::kMarkers; ++m) body[3 * m + 2] -= walk.markers(3 * flow::Hip + 2, t - 1);
    const Eigen::Vector3f fed = flow::command_for_model(follow, command.data());
    const flow::RootState root = flow::followed_root(follow, command.data(), fed.data(), body.data());
    flow::commit(follow, command.data(), root, body.data());
    benchmark::DoNotOptimize(root);
  }
  report(state, 1);
}

void BM_MG_generate_stream(benchmark::State& s) { generate(s, Variant::MG, 1); }
void BM_STMG_generate_stream_follow(benchmark::State& s) { generate(s, Variant::STMG, 1, true); }
void BM_SMG_generate_stream(benchmark::State& s) { generate(s, Variant::SMG, 1); }
void BM_STMG_generate_stream(benchmark::State& s) { generate(s, Variant::STMG, 1); }
void BM_MG_generate_batch(benchmark::State& s) { generate(s, Variant::MG, int(s.range(0))); }
void BM_SMG_generate_batch(benchmark::State& s) { generate(s, Variant::SMG, int(s.range(0))); }
void BM_STMG_generate_batch(benchmark::State& s) { generate(s, Variant::STMG, int(s.range(0))); }
void BM_MG_reconstruct_single(benchmark::State& s) { reconstruct(s, Variant::MG, 1); }
void BM_STMG_reconstruct_single(benchmark::State& s) { reconstruct(s, Variant::STMG, 1); }
void BM_MG_reconstruct_batch(benchmark::State& s) { reconstruct(s, Variant::MG, int(s.range(0))); }
void BM_STMG_reconstruct_batch(benchmark::State& s) { reconstruct(s, Variant::STMG, int(s.range(0))); }

}  // namespace

BENCHMARK(BM_foot_lock);
BENCHMARK(BM_root_follow);
BENCHMARK(BM_STMG_generate_stream_follow);
BENCHMARK(BM_MG_generate_stream);
BENCHMARK(BM_SMG_generate_stream);
BENCHMARK(BM_STMG_generate_stream);
BENCHMARK(BM_MG_generate_batch)->Arg(16)->Arg(64);
BENCHMARK(BM_SMG_generate_batch)->Arg(16)->Arg(64);
BENCHMARK(BM_STMG_generate_batch)->Arg(16)->Arg(64);
BENCHMARK(BM_MG_reconstruct_single)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_STMG_reconstruct_single)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MG_reconstruct_batch)->Arg(16)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_STMG_reconstruct_batch)->Arg(16)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
