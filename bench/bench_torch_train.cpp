// bench_torch_train.cpp — training throughput of flowstep-train: one optimizer step (forward over a
// batch of windows, backward, gradient clipping, Adam) at the shipped sizes, in training frames per
// second (scored frames, the number the trainer's log prints).
//   BM_train_step/<V>/batch:B/threads:N   V = MG, SMG, STMG
// Windows of T_h = 10 history frames and T = 40 scored frames, random standardized data (the cost does
// not depend on the values), the model's actnorm initialized as in training. Targets (issue 15, on the
// project's 2-core machine): STMG >= 2,000 and MG >= 3,000 frames/s.
#include "trainer/flow.h"
#include "trainer/trainer.h"

#include <benchmark/benchmark.h>

#include <torch/torch.h>

namespace {

using flow::Variant;

struct Setup {
  flow::train::FlowNet net{nullptr};
  torch::Tensor x;
  flow::train::Context ctx;
};

Setup make_setup(Variant variant, int64_t batch) {
  const flow::Hyperparameters hyper = flow::default_hyperparameters(variant);
  flow::train::keep_freed_memory();  // as flowstep-train does
  torch::manual_seed(1);
  Setup s;
  s.net = flow::train::FlowNet(flow::train::FlowConfig{variant, hyper});
  s.net->set_normalization({torch::zeros({flow::kPoseDim}), torch::ones({flow::kPoseDim}),
                            torch::zeros({flow::kControlDim}), 0.02 * torch::ones({flow::kControlDim})});
  const int64_t frames = 40, rows = frames * batch, history = hyper.history;
  s.x = torch::randn({rows, flow::kPoseDim});
  s.ctx = {torch::randn({rows, history, flow::kPoseDim}),
           torch::randn({rows, flow::kControlDim * (history + 1)}),
           frames,
           {},
           {}};
  s.net->request_actnorm_init();
  torch::NoGradGuard no_grad;
  s.net->forward(s.x, s.ctx);
  return s;
}

void BM_train_step(benchmark::State& state, Variant variant) {
  const int64_t batch = state.range(0);
  torch::set_num_threads(int(state.range(1)));
  Setup s = make_setup(variant, batch);
  torch::optim::Adam optimizer(s.net->parameters(), torch::optim::AdamOptions(1e-4));
  for (auto _ : state) {
    const auto nll = -flow::train::log_likelihood(s.net->forward(s.x, s.ctx)).mean();
    optimizer.zero_grad();
    nll.backward();
    torch::nn::utils::clip_grad_norm_(s.net->parameters(), 1.0);
    optimizer.step();
  }
  state.SetItemsProcessed(state.iterations() * s.x.size(0));  // items/s = training frames/s
  state.counters["frames_per_s"] =
      benchmark::Counter(double(state.iterations() * s.x.size(0)), benchmark::Counter::kIsRate);
}

void sizes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"batch", "threads"});
  for (int64_t threads : {1, 2})
    for (int64_t batch : {32, 64}) b->Args({batch, threads});
  b->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);
}

}  // namespace

BENCHMARK_CAPTURE(BM_train_step, MG, Variant::MG)->Apply(sizes);
BENCHMARK_CAPTURE(BM_train_step, SMG, Variant::SMG)->Apply(sizes);
BENCHMARK_CAPTURE(BM_train_step, STMG, Variant::STMG)->Apply(sizes);

BENCHMARK_MAIN();
