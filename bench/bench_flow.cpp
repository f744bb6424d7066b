// bench_flow.cpp — the flow engine's speed at the shipped sizes, one thread.
//   BM_<variant>_generate   one generated frame: inverse of z, B = 1, LSTM included (the real-time path)
//   BM_<variant>_matvec_floor   only the LSTM and output matrix-vector products of a frame
//   BM_<variant>_forward_batch/B   scoring B frames at once (offline work), time per batch
//   BM_int8_stream/matrices:n   n int8 LSTM matrices of STMG's shape in turn: GB/s against their size
// Both slide the history by a frame per call, as generation and scoring do.
// Each prints the weight bytes one frame reads, the memory-bandwidth bound at ~85 GB/s (bound_us)
// and the time this machine takes to read as many bytes (host_read_us).
#include "flow/model/flow_model.h"
#include "flow/model/layers/int8_matrix.h"
#include "flow/model/model_file.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <random>
#include <vector>

namespace {

constexpr double kBandwidthBytesPerSecond = 85e9;

// The history window slides over a stream of frames, one frame per call, as in generation (STMG
// reuses most of its ST-GCN work across a slide: flow/model/layers/stgcn.h), wrapping every kStream frames.
constexpr int kStream = 256;

struct Fixture {
  flow::FlowModel model;
  Eigen::MatrixXf stream;  // kPoseDim * (T_h + kStream) x B: frames, oldest first
  Eigen::MatrixXf history, controls, z;
  int position = 0;
  void slide() {  // the next window of every column
    position = (position + 1) % kStream;
    history = stream.middleRows(flow::kPoseDim * position, history.rows());
  }
};

Fixture make_fixture(flow::Variant variant, int batch, flow::WeightFormat weights, int predictor = 0) {
  flow::Hyperparameters hyper = flow::default_hyperparameters(variant);
  hyper.predictor = predictor;
  Fixture f{flow::make_random_model(variant, hyper, 1), {}, {}, {}, {}};
  flow::set_weight_format(f.model, weights);
  std::mt19937 rng(1);
  std::normal_distribution<float> normal;
  const auto randn = [&](int rows) {
    Eigen::MatrixXf m(rows, batch);
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = normal(rng);
    return m;
  };
  f.stream = randn(flow::kPoseDim * (f.model.history() + kStream));
  f.history = f.stream.topRows(f.model.history_rows());
  f.controls = randn(f.model.control_rows());
  f.z = randn(flow::kPoseDim);
  return f;
}

// The bound on this machine: the fastest of 50 plain reads of `bytes` (a sum over a buffer of that
// size, read again and again, so it is as cached as the weights of consecutive frames are).
double host_read_us(double bytes) {
  std::vector<float> buffer(size_t(bytes / sizeof(float)), 1.0f);
  double best = 1e30, sum = 0;
  for (int i = 0; i < 50; ++i) {
    const auto start = std::chrono::steady_clock::now();
    sum += Eigen::Map<const Eigen::VectorXf>(buffer.data(), Eigen::Index(buffer.size())).sum();
    best = std::min(best, std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count());
  }
  benchmark::DoNotOptimize(sum);
  return best;
}

void report(benchmark::State& state, const flow::FlowModel& model) {
  const double bytes = double(flow::frame_weight_bytes(model));
  state.counters["weight_MB"] = bytes / 1e6;
  state.counters["params_M"] = double(flow::parameter_count(model)) / 1e6;
  state.counters["bound_us"] = bytes / kBandwidthBytesPerSecond * 1e6;
  state.counters["host_read_us"] = host_read_us(bytes);
}

void generate(benchmark::State& state, flow::Variant variant, flow::WeightFormat weights, int predictor = 0) {
  Eigen::setNbThreads(1);
  Fixture f = make_fixture(variant, 1, weights, predictor);
  flow::FlowState flow_state = flow::make_flow_state(f.model, 1);
  flow::FlowWorkspace work = flow::make_flow_workspace(f.model, 1);
  Eigen::MatrixXf x(flow::kPoseDim, 1);
  Eigen::VectorXf log_likelihood(1);
  for (auto _ : state) {
    f.slide();
    flow::inverse(f.model, f.z, f.history, f.controls, flow_state, work, x, log_likelihood);
    benchmark::DoNotOptimize(x.data());
    benchmark::ClobberMemory();
  }
  report(state, f.model);
  state.counters["frames_per_s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}

void forward_batch(benchmark::State& state, flow::Variant variant) {
  Eigen::setNbThreads(1);
  const int batch = int(state.range(0));
  // Batches multiply the float32 matrices, whatever the format.
  Fixture f = make_fixture(variant, batch, flow::WeightFormat::F32);
  flow::FlowState flow_state = flow::make_flow_state(f.model, batch);
  flow::FlowWorkspace work = flow::make_flow_workspace(f.model, batch);
  Eigen::MatrixXf z(flow::kPoseDim, batch);
  Eigen::VectorXf log_likelihood(batch);
  for (auto _ : state) {
    f.slide();
    flow::forward(f.model, f.z, f.history, f.controls, flow_state, work, z, log_likelihood);
    benchmark::DoNotOptimize(z.data());
    benchmark::ClobberMemory();
  }
  report(state, f.model);
  state.counters["frames_per_s"] = benchmark::Counter(double(state.iterations()) * batch, benchmark::Counter::kIsRate);
}

// The floor on the same machine and load: just the matrix-vector products over the LSTM and output
// weights (nearly all the bytes), with no flow around them.
void matvec_floor(benchmark::State& state, flow::Variant variant, flow::WeightFormat weights) {
  Eigen::setNbThreads(1);
  const Fixture f = make_fixture(variant, 1, weights);
  std::vector<Eigen::VectorXf> inputs, gates, outputs;
  for (const flow::FlowStep& step : f.model.flow_steps) {
    inputs.push_back(Eigen::VectorXf::Ones(step.cond.lstm.weight.cols()));
    gates.push_back(Eigen::VectorXf::Zero(step.cond.lstm.weight.rows()));
    outputs.push_back(Eigen::VectorXf::Zero(step.cond.out.weight.rows()));
  }
  for (auto _ : state) {
    for (size_t k = 0; k < f.model.flow_steps.size(); ++k) {
      const flow::Conditioner& cond = f.model.flow_steps[k].cond;
      // The layers' own products, which their forward calls (lstm.h, linear.h).
      flow::multiply(cond.lstm, inputs[k], gates[k]);
      flow::multiply(cond.out, gates[k].head(f.model.hyper.hidden), outputs[k]);
    }
    benchmark::DoNotOptimize(outputs.back().data());
    benchmark::ClobberMemory();
  }
  report(state, f.model);
}

// How fast this machine streams int8 weights through the one-column product, against their total
// size: `matrices` LSTM matrices of STMG's shape (576 x 681, 392 KB each), multiplied in turn again
// and again as a frame does. The 85 GB/s of the bound is reached only while they fit the L2.
void int8_stream(benchmark::State& state) {
  const int count = int(state.range(0)), rows = 576, ih = 537, cols = ih + 144;
  std::mt19937 rng(2);
  std::normal_distribution<float> normal;
  std::vector<flow::Int8Matrix> matrices;
  for (int k = 0; k < count; ++k) {
    Eigen::MatrixXf m(rows, cols);
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = normal(rng);
    Eigen::MatrixXf scales(rows, 2);
    flow::quantize_rows(m.leftCols(ih), scales.col(0));
    flow::quantize_rows(m.rightCols(cols - ih), scales.col(1));
    matrices.push_back(flow::pack_int8(m, {0, ih}, scales));
  }
  const Eigen::VectorXf x = Eigen::VectorXf::Random(cols);
  Eigen::VectorXf y(rows);
  for (auto _ : state) {
    for (const flow::Int8Matrix& m : matrices) flow::multiply(m, x.data(), y.data());
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
  const double bytes = double(count) * rows * cols;
  state.counters["weight_MB"] = bytes / 1e6;
  state.counters["GB_read"] = benchmark::Counter(bytes * double(state.iterations()) / 1e9, benchmark::Counter::kIsRate);
}

}  // namespace

// The shipped models store their LSTMs as int8 and output matrices as float16 (generate,
// matvec_floor); the _f16 and _f32 rows are the same sizes with float16 or float32 weights.
int main(int argc, char** argv) {
  using flow::Variant;
  using flow::WeightFormat;
  for (Variant v : {Variant::MG, Variant::SMG, Variant::STMG}) {
    const std::string name = std::string("BM_") + flow::variant_name(v);
    for (WeightFormat weights : {WeightFormat::I8, WeightFormat::F16, WeightFormat::F32}) {
      const std::string suffix =
          weights == WeightFormat::I8 ? "" : std::string("_") + flow::weight_format_name(weights);
      benchmark::RegisterBenchmark((name + "_generate" + suffix).c_str(), generate, v, weights, 0)
          ->Unit(benchmark::kMicrosecond);
      benchmark::RegisterBenchmark((name + "_matvec_floor" + suffix).c_str(), matvec_floor, v, weights)
          ->Unit(benchmark::kMicrosecond);
    }
    // The pose predictor of width 256 (beyond the paper) on the shipped formats.
    benchmark::RegisterBenchmark((name + "_generate_predictor").c_str(), generate, v, WeightFormat::I8, 256)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark((name + "_forward_batch").c_str(), forward_batch, v)
        ->Arg(64)
        ->Unit(benchmark::kMicrosecond);
  }
  benchmark::RegisterBenchmark("BM_int8_stream", int8_stream)
      ->ArgName("matrices")
      ->Arg(2)
      ->Arg(4)
      ->Arg(8)
      ->Arg(16)
      ->Unit(benchmark::kMicrosecond);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
