// bench_torch_vs_engine.cpp — per-frame generation, libtorch eager against the Eigen engine, with the
// same weights in one run (issue 4, "Parity"). One frame = the inverse of the flow for one sequence
// (B = 1) with the LSTM state carried from the previous frame; z, history and controls are given.
//   BM_torch_<V>_generate    FlowNet::inverse under torch::InferenceMode, torch::set_num_threads(1)
//   BM_engine_<V>_generate   flow::inverse, single thread
// Models: assets/models/{mg,smg,stmg}.safetensors when present, else a random model of the default
// sizes (flow::make_random_model); either way one file feeds both sides (trainer/import.h).
// Before timing, both sides generate the same frames and the largest difference is printed, so the
// ratio compares one computation. At the end a table gives µs per frame (CPU time, the fastest
// repetition: the machine may be shared) and the engine's speed-up; the target is at least 3×.
#include "flow/core/error.h"
#include "flow/model/flow_model.h"
#include "flow/model/model_file.h"
#include "trainer/import.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <map>

namespace {

using flow::Variant;
using ConstMap = Eigen::Map<const Eigen::MatrixXf>;
constexpr Variant kVariants[] = {Variant::MG, Variant::SMG, Variant::STMG};

// One model on both sides, and one frame's inputs (standardized), shared by both.
struct Subject {
  std::string source;
  flow::FlowModel engine;
  flow::train::FlowNet net{nullptr};
  torch::Tensor z, history, controls;  // (1, 63), (1, T_h, 63), (1, 3·(T_h+1)): C order = engine columns
};

std::string model_path(Variant v) {
  std::string name = flow::variant_name(v);
  for (char& c : name) c = char(std::tolower(static_cast<unsigned char>(c)));
  return std::string(FLOWSTEP_SOURCE_DIR) + "/assets/models/" + name + ".safetensors";
}

Subject make_subject(Variant v) {
  Subject s;
  const std::string path = model_path(v);
  flow::SafeTensors file;
  if (std::filesystem::exists(path)) {
    file = flow::read_safetensors(path);
    s.source = path;
  } else {
    file = flow::model_to_safetensors(flow::make_random_model(v, flow::default_hyperparameters(v), 7));
    s.source = "random model, default sizes (no " + path + ")";
  }
  s.engine = flow::model_from_safetensors(file, s.source);
  s.net = flow::train::import_model(file, s.source).net;
  s.net->eval();
  torch::manual_seed(1);
  s.z = 0.8 * torch::randn({1, flow::kPoseDim});
  s.history = torch::randn({1, s.engine.history(), flow::kPoseDim});
  s.controls = torch::randn({1, s.engine.control_rows()});
  return s;
}

Subject& subject(Variant v) {  // built once per variant
  static std::map<Variant, Subject> subjects;
  auto it = subjects.find(v);
  if (it == subjects.end()) it = subjects.emplace(v, make_subject(v)).first;
  return it->second;
}

ConstMap columns(const torch::Tensor& t) { return ConstMap(t.data_ptr<float>(), t.numel(), 1); }

// Both sides from fresh LSTM states for `frames` frames; the largest |x_torch - x_engine|.
double parity(Subject& s, int frames) {
  torch::InferenceMode inference;
  flow::train::LstmStates states;
  flow::FlowState engine_state = flow::make_flow_state(s.engine, 1);
  flow::FlowWorkspace work = flow::make_flow_workspace(s.engine, 1);
  const flow::train::Context ctx{s.history, s.controls, 1, {}, {}};
  Eigen::MatrixXf x(flow::kPoseDim, 1);
  Eigen::VectorXf ll(1);
  double worst = 0;
  for (int t = 0; t < frames; ++t) {
    const torch::Tensor torch_x = s.net->inverse(s.z, ctx, &states).contiguous();
    flow::inverse(s.engine, columns(s.z), columns(s.history), columns(s.controls), engine_state, work, x, ll);
    worst = std::max(worst, double((x - columns(torch_x)).cwiseAbs().maxCoeff()));
  }
  return worst;
}

void count_frames(benchmark::State& state) {
  state.counters["frames_per_s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}

void torch_generate(benchmark::State& state, Variant v) {
  Subject& s = subject(v);
  torch::InferenceMode inference;
  flow::train::LstmStates states;
  const flow::train::Context ctx{s.history, s.controls, 1, {}, {}};
  for (auto _ : state) {
    torch::Tensor x = s.net->inverse(s.z, ctx, &states);
    benchmark::DoNotOptimize(x.data_ptr<float>());
  }
  count_frames(state);
}

void engine_generate(benchmark::State& state, Variant v) {
  Subject& s = subject(v);
  flow::FlowState lstm = flow::make_flow_state(s.engine, 1);
  flow::FlowWorkspace work = flow::make_flow_workspace(s.engine, 1);
  Eigen::MatrixXf x(flow::kPoseDim, 1);
  Eigen::VectorXf ll(1);
  const ConstMap z = columns(s.z), history = columns(s.history), controls = columns(s.controls);
  for (auto _ : state) {
    flow::inverse(s.engine, z, history, controls, lstm, work, x, ll);
    benchmark::DoNotOptimize(x.data());
    benchmark::ClobberMemory();
  }
  count_frames(state);
}

void BM_torch_MG_generate(benchmark::State& s) { torch_generate(s, Variant::MG); }
void BM_engine_MG_generate(benchmark::State& s) { engine_generate(s, Variant::MG); }
void BM_torch_SMG_generate(benchmark::State& s) { torch_generate(s, Variant::SMG); }
void BM_engine_SMG_generate(benchmark::State& s) { engine_generate(s, Variant::SMG); }
void BM_torch_STMG_generate(benchmark::State& s) { torch_generate(s, Variant::STMG); }
void BM_engine_STMG_generate(benchmark::State& s) { engine_generate(s, Variant::STMG); }

// The console output as usual, and each benchmark's fastest CPU time per frame kept for the table.
struct RatioReporter : benchmark::ConsoleReporter {
  std::map<std::string, double> cpu_s_per_frame;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.run_type != Run::RT_Iteration || run.iterations <= 0) continue;
      const double s = run.cpu_accumulated_time / double(run.iterations);
      auto [it, fresh] = cpu_s_per_frame.emplace(run.run_name.function_name, s);
      if (!fresh) it->second = std::min(it->second, s);
    }
    ConsoleReporter::ReportRuns(runs);
  }
};

void print_summary(const RatioReporter& reporter) {
  std::printf("\nper-frame generation, B = 1, one thread (CPU µs per frame)\n");
  std::printf("%-6s %12s %12s %10s  %s\n", "model", "torch", "engine", "speed-up", "target >= 3x");
  for (Variant v : kVariants) {
    const std::string name = flow::variant_name(v);
    const auto t = reporter.cpu_s_per_frame.find("BM_torch_" + name + "_generate");
    const auto e = reporter.cpu_s_per_frame.find("BM_engine_" + name + "_generate");
    if (t == reporter.cpu_s_per_frame.end() || e == reporter.cpu_s_per_frame.end()) continue;
    const double ratio = t->second / e->second;
    std::printf("%-6s %12.1f %12.1f %9.2fx  %s\n", name.c_str(), t->second * 1e6, e->second * 1e6, ratio,
                ratio >= 3.0 ? "met" : "NOT met");
  }
}

}  // namespace

BENCHMARK(BM_torch_MG_generate);
BENCHMARK(BM_engine_MG_generate);
BENCHMARK(BM_torch_SMG_generate);
BENCHMARK(BM_engine_SMG_generate);
BENCHMARK(BM_torch_STMG_generate);
BENCHMARK(BM_engine_STMG_generate);

int main(int argc, char** argv) {
  torch::set_num_threads(1);
  Eigen::setNbThreads(1);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  try {
    for (Variant v : kVariants) {
      Subject& s = subject(v);
      // The engine's file format as loaded, and widened to float32: the same numbers as torch's.
      const double as_loaded = parity(s, 20);
      const flow::WeightFormat format = flow::weight_format(s.engine);
      flow::set_weight_format(s.engine, flow::WeightFormat::F32);
      const double widened = parity(s, 20);
      flow::set_weight_format(s.engine, format);
      std::printf("%-4s %s: %lld parameters; torch vs engine over 20 frames: max |dx| = %.2g (%s), %.2g (float32)\n",
                  flow::variant_name(v), s.source.c_str(), static_cast<long long>(flow::parameter_count(s.engine)),
                  as_loaded, flow::weight_format_name(format), widened);
    }
  } catch (const flow::Error& e) {
    std::fprintf(stderr, "bench_torch_vs_engine: %s\n", e.what());
    return 1;
  }
  std::fflush(stdout);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  print_summary(reporter);
  benchmark::Shutdown();
  return 0;
}
