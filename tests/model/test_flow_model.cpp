// test_flow_model.cpp — the flow as a whole, for every variant: exact inverse, the log-determinant
// against a finite-difference Jacobian, carried LSTM state, batching, and no allocation per frame.
#include "flow/model/flow_model.h"
#include "flow/model/model_file.h"

#include <catch2/catch.hpp>

#include <Eigen/LU>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>

// Counts heap allocations while `counting` is set, to prove the per-frame path allocates nothing.
// Eigen allocates with malloc, not operator new, so the count interposes malloc itself (glibc);
// under AddressSanitizer malloc is the sanitizer's, which runs before any of ours, so the count
// comes from its allocation hook instead (scripts/sanitize.sh).
#if defined(__SANITIZE_ADDRESS__)
#define FLOWSTEP_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FLOWSTEP_ASAN 1
#endif
#endif
namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};
void count_allocation() {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace
#ifdef FLOWSTEP_ASAN
// Declared here: GCC 12 ships no <sanitizer/allocator_interface.h>; libasan exports the function.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                         void (*free_hook)(const volatile void*));
namespace {
const int hooked =
    __sanitizer_install_malloc_and_free_hooks([](const volatile void*, size_t) { count_allocation(); }, nullptr);
}  // namespace
#else
extern "C" void* __libc_malloc(std::size_t size);
extern "C" void* malloc(std::size_t size) {
  count_allocation();
  return __libc_malloc(size);
}
#endif

namespace {

using flow::Variant;

struct Case {
  Variant variant;
  flow::Hyperparameters hyper;
  std::string label;
  flow::WeightFormat weights = flow::WeightFormat::F32;  // narrower: one column reads the packed copies
};

// Every variant at its shipped size (T_h = 10) in float32, float16 and int8, and at a small size
// (T_h = 2, odd widths).
std::vector<Case> cases() {
  std::vector<Case> out;
  for (Variant v : {Variant::MG, Variant::SMG, Variant::STMG}) {
    out.push_back({v, flow::default_hyperparameters(v), std::string(flow::variant_name(v)) + " default"});
    out.push_back({v, flow::default_hyperparameters(v), std::string(flow::variant_name(v)) + " default, f16",
                   flow::WeightFormat::F16});
    out.push_back({v, flow::default_hyperparameters(v), std::string(flow::variant_name(v)) + " default, int8",
                   flow::WeightFormat::I8});
    flow::Hyperparameters small;
    small.flow_steps = 3;
    small.hidden = 11;
    small.history = 2;
    small.sgcn_layers = 1;
    small.sgcn_channels = 5;
    small.stgcn_layers = 2;
    small.stgcn_channels = 4;
    out.push_back({v, small, std::string(flow::variant_name(v)) + " small"});
    small.predictor = 7;
    out.push_back({v, small, std::string(flow::variant_name(v)) + " small, pose predictor"});
    small.predictor = 0;
    if (v == Variant::MG) continue;  // the other encoders: SMG on the raw history, STMG one ST-GCN per step
    small.encoder = v == Variant::SMG ? flow::HistoryEncoder::Raw : flow::HistoryEncoder::PerStep;
    out.push_back({v, small, std::string(flow::variant_name(v)) + " small, " + flow::encoder_name(small.encoder)});
  }
  return out;
}

flow::FlowModel random_model(const Case& c, uint64_t seed) {
  flow::FlowModel model = flow::make_random_model(c.variant, c.hyper, seed);
  flow::set_weight_format(model, c.weights);
  return model;
}

Eigen::MatrixXf randn(Eigen::Index rows, Eigen::Index cols, std::mt19937& rng, float scale = 1.0f) {
  std::normal_distribution<float> normal(0.0f, scale);
  Eigen::MatrixXf m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = normal(rng);
  return m;
}

struct Context {
  Eigen::MatrixXf history, controls;
};

Context random_context(const flow::FlowModel& model, int batch, std::mt19937& rng) {
  return {randn(model.history_rows(), batch, rng), randn(model.control_rows(), batch, rng)};
}

struct Result {
  Eigen::MatrixXf out;
  Eigen::VectorXf log_likelihood;
};

Result run(const flow::FlowModel& model, bool forward, const Eigen::MatrixXf& in, const Context& c,
           flow::FlowState& state) {
  flow::FlowWorkspace work = flow::make_flow_workspace(model, int(in.cols()));
  Result r{Eigen::MatrixXf(in.rows(), in.cols()), Eigen::VectorXf(in.cols())};
  if (forward)
    flow::forward(model, in, c.history, c.controls, state, work, r.out, r.log_likelihood);
  else
    flow::inverse(model, in, c.history, c.controls, state, work, r.out, r.log_likelihood);
  return r;
}

float rel_error(const Eigen::MatrixXf& a, const Eigen::MatrixXf& b) { return (a - b).norm() / b.norm(); }

// The state after a few frames, so the tests see a non-trivial carried LSTM state.
flow::FlowState warm_state(const flow::FlowModel& model, int batch, std::mt19937& rng) {
  flow::FlowState state = flow::make_flow_state(model, batch);
  for (int frame = 0; frame < 3; ++frame)
    run(model, true, randn(63, batch, rng), random_context(model, batch, rng), state);
  return state;
}

}  // namespace

TEST_CASE("a zero-weight flow scales the coupled half by sigmoid(2) and nothing else", "[flow]") {
  for (Variant v : {Variant::MG, Variant::SMG, Variant::STMG}) {
    flow::Hyperparameters hyper = flow::default_hyperparameters(v);
    hyper.flow_steps = 1;
    const flow::FlowModel model = flow::make_flow_model(v, hyper);
    std::mt19937 rng(7);
    const Eigen::MatrixXf x = randn(63, 2, rng);
    flow::FlowState state = flow::make_flow_state(model, 2);
    const Result r = run(model, true, x, random_context(model, 2, rng), state);
    const float s = 1.0f / (1.0f + std::exp(-2.0f)) + 1e-6f;
    const int C = model.channels, c1 = C / 2;
    for (int i = 0; i < 63; ++i) {
      const bool coupled = i % C >= c1;  // MG: channels 31..62; graph: channels 1, 2 of every node
      CHECK(r.out(i, 1) == Approx(coupled ? x(i, 1) * s : x(i, 1)).epsilon(1e-6));
    }
    const float logdet = float(63 - 21 * (model.nodes == 21) - 31 * (model.nodes == 1)) * std::log(s);
    const float gauss = -0.5f * r.out.col(1).squaredNorm() - 0.5f * 63 * std::log(2 * float(M_PI));
    CHECK(r.log_likelihood[1] == Approx(logdet + gauss).epsilon(1e-5));
  }
}

TEST_CASE("inverse(forward(x)) = x and forward(inverse(z)) = z for every variant", "[flow]") {
  for (const Case& c : cases()) {
    INFO(c.label);
    const flow::FlowModel model = random_model(c, 11);
    std::mt19937 rng(3);
    const int B = 4;
    const flow::FlowState start = warm_state(model, B, rng);
    const Context context = random_context(model, B, rng);
    const Eigen::MatrixXf x = randn(63, B, rng);

    flow::FlowState s1 = start, s2 = start;
    const Result fwd = run(model, true, x, context, s1);
    const Result inv = run(model, false, fwd.out, context, s2);
    CHECK(rel_error(inv.out, x) < 1e-5f);
    CHECK(rel_error(fwd.out, x) > 0.1f);  // the random flow is far from the identity
    CHECK((inv.log_likelihood - fwd.log_likelihood).cwiseAbs().maxCoeff() < 1e-3f);
    for (size_t k = 0; k < s1.lstm.size(); ++k) {  // both directions advance the LSTMs identically
      CHECK(rel_error(s2.lstm[k].h, s1.lstm[k].h) < 1e-5f);
      CHECK(rel_error(s2.lstm[k].c, s1.lstm[k].c) < 1e-5f);
    }

    const Eigen::MatrixXf z = randn(63, B, rng);
    flow::FlowState s3 = start, s4 = start;
    const Result gen = run(model, false, z, context, s3);
    const Result back = run(model, true, gen.out, context, s4);
    CHECK(rel_error(back.out, z) < 1e-5f);
    CHECK(std::isfinite(gen.log_likelihood.sum()));
  }
}

TEST_CASE("the summed log-determinant equals log|det J| of a finite-difference Jacobian", "[flow]") {
  for (const Case& c : cases()) {
    INFO(c.label);
    // An int8 model's one-column products round x to 16 bits (int8_matrix.h): a staircase 2^-15 fine
    // that differences of h = 0.01 would measure. Its log-determinant is the float32 code, on
    // conditioning that agrees with a batch's (below).
    if (c.weights == flow::WeightFormat::I8) continue;
    const flow::FlowModel model = random_model(c, 5);
    std::mt19937 rng(9);
    const flow::FlowState start = warm_state(model, 1, rng);
    const Context context = random_context(model, 1, rng);
    const Eigen::MatrixXf x = randn(63, 1, rng);
    flow::FlowState s = start;
    const Result r = run(model, true, x, context, s);
    const double logdet = r.log_likelihood[0] + 0.5 * r.out.squaredNorm() + 0.5 * 63 * std::log(2 * M_PI);

    // Central differences with Richardson extrapolation: O(h^4) truncation at a float-friendly h.
    const auto difference = [&](int i, float h) {
      Eigen::MatrixXf plus = x, minus = x;
      plus(i) += h;
      minus(i) -= h;
      flow::FlowState sp = start, sm = start;
      return Eigen::VectorXd(
          (run(model, true, plus, context, sp).out - run(model, true, minus, context, sm).out).cast<double>() /
          (2.0 * double(h)));
    };
    Eigen::MatrixXd J(63, 63);
    const float h = 0.02f;
    for (int i = 0; i < 63; ++i) J.col(i) = (4.0 * difference(i, h / 2) - difference(i, h)) / 3.0;
    const double fd_logdet = std::log(std::abs(J.partialPivLu().determinant()));
    CHECK(std::abs(fd_logdet - logdet) < 1e-3);
  }
}

TEST_CASE("the LSTM state carries across frames and reset starts over", "[flow]") {
  for (const Case& c : cases()) {
    INFO(c.label);
    const flow::FlowModel model = random_model(c, 2);
    std::mt19937 rng(4);
    const Context context = random_context(model, 1, rng);
    const Eigen::MatrixXf z = randn(63, 1, rng);
    flow::FlowState state = flow::make_flow_state(model, 1);
    const Result first = run(model, false, z, context, state);
    const Result second = run(model, false, z, context, state);  // same input, carried state
    CHECK(rel_error(second.out, first.out) > 1e-3f);
    flow::reset(state);
    const Result again = run(model, false, z, context, state);
    CHECK(again.out == first.out);
  }
}

TEST_CASE("a batch of B equals B separate runs, frame after frame", "[flow]") {
  for (const Case& c : cases()) {
    INFO(c.label);
    const flow::FlowModel model = random_model(c, 8);
    std::mt19937 rng(6);
    const int B = 5;
    flow::FlowState batch = flow::make_flow_state(model, B);
    std::vector<flow::FlowState> single(B, flow::make_flow_state(model, 1));
    for (int frame = 0; frame < 3; ++frame) {
      const Context context = random_context(model, B, rng);
      const Eigen::MatrixXf x = randn(63, B, rng);
      const bool forward = frame != 1;
      const Result all = run(model, forward, x, context, batch);
      for (int j = 0; j < B; ++j) {
        const Context one{context.history.col(j), context.controls.col(j)};
        const Result r = run(model, forward, x.col(j), one, single[j]);
        // Int8: one column rounds x to 16 bits, a batch multiplies float32 (int8_matrix.h).
        const float tolerance = c.weights == flow::WeightFormat::I8 ? 1e-4f : 1e-5f;
        CHECK(rel_error(r.out, all.out.col(j)) < tolerance);
        CHECK(r.log_likelihood[0] == Approx(all.log_likelihood[j]).epsilon(tolerance));
      }
    }
  }
}

TEST_CASE("masked markers are ordinary inputs: the flow stays exact and sees the difference", "[flow]") {
  for (Variant v : {Variant::MG, Variant::SMG, Variant::STMG}) {
    const flow::FlowModel model = flow::make_random_model(v, flow::default_hyperparameters(v), 3);
    std::mt19937 rng(12);
    Context context = random_context(model, 1, rng);
    Context masked = context;
    for (int frame = 0; frame < model.history(); ++frame)
      for (int marker : {flow::LElbow, flow::LHand, flow::LHandIndex})  // a raw zero, standardized
        for (int axis = 0; axis < 3; ++axis) {
          const int d = 3 * marker + axis;
          masked.history(63 * frame + d) = -model.norm.pose_mean[d] / model.norm.pose_std[d];
        }
    const Eigen::MatrixXf z = randn(63, 1, rng);
    flow::FlowState a = flow::make_flow_state(model, 1), b = a, c = a;
    const Result plain = run(model, false, z, context, a);
    const Result gen = run(model, false, z, masked, b);
    CHECK(rel_error(gen.out, plain.out) > 1e-4f);
    CHECK(rel_error(run(model, true, gen.out, masked, c).out, z) < 1e-5f);
  }
}

TEST_CASE("after setup, a B = 1 frame allocates nothing; a batch only in matrix products", "[flow]") {
  for (const Case& c : cases()) {
    if (c.label.find("default") == std::string::npos) continue;
    INFO(c.label);
    const flow::FlowModel model = random_model(c, 1);
    std::mt19937 rng(2);
    const Context context = random_context(model, 4, rng);
    const Eigen::MatrixXf x = randn(63, 4, rng);
    flow::FlowState state = flow::make_flow_state(model, 1), state4 = flow::make_flow_state(model, 4);
    flow::FlowWorkspace work = flow::make_flow_workspace(model, 4);
    Eigen::MatrixXf z(63, 4);
    Eigen::VectorXf ll(4);
    allocations = 0;
    counting = true;
    for (int frame = 0; frame < 3; ++frame) {
      flow::forward(model, x.col(0), context.history.col(0), context.controls.col(0), state, work, z.col(0),
                    ll.head(1));
      flow::inverse(model, z.col(0), context.history.col(0), context.controls.col(0), state, work, z.col(1),
                    ll.head(1));
    }
    counting = false;
    CHECK(allocations == 0);
    counting = true;
    const Eigen::VectorXf probe = Eigen::VectorXf::Zero(1000);  // the counter does see Eigen's heap
    counting = false;
    CHECK(allocations == 1);
    CHECK(probe.size() == 1000);
    // Batches run through Eigen's blocked matrix products, whose packing buffers may come from the
    // heap (a few per step); that is amortized over the batch and not on the real-time path.
    allocations = 0;
    counting = true;
    flow::forward(model, x, context.history, context.controls, state4, work, z, ll);
    counting = false;
    CHECK(allocations <= 4 * long(model.flow_steps.size()));
  }
}
