// test_half_weights.cpp — float16 weights: the conversions, every packed matrix-vector kernel this
// build has against Eigen, and a float16 model's one-column path against its batched float32 path.
#include "flow/core/half.h"
#include "flow/model/flow_model.h"
#include "flow/model/layers/half_matrix.h"
#include "flow/model/model_file.h"
#include "tests/narrow_weights.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

namespace {

using testnarrow::randn;

}  // namespace

TEST_CASE("float16 rounding is to nearest even and idempotent", "[half]") {
  CHECK(flow::round_to_half(1.0f) == 1.0f);
  CHECK(flow::round_to_half(1.0f + 1.0f / 2048) == 1.0f);                // half an ulp: ties to even
  CHECK(flow::round_to_half(1.0f + 3.0f / 2048) == 1.0f + 2.0f / 1024);  // 1.5 ulps: up, to even
  CHECK(flow::round_to_half(1.0f + 3.0f / 4096) == 1.0f + 1.0f / 1024);  // 0.75 ulp: to nearest
  CHECK(flow::round_to_half(65504.0f) == 65504.0f);                      // the largest half
  CHECK(std::isinf(flow::round_to_half(70000.0f)));
  CHECK(flow::round_to_half(std::ldexp(1.0f, -24)) == std::ldexp(1.0f, -24));  // the smallest subnormal
  std::mt19937 rng(4);
  std::normal_distribution<float> normal(0.0f, 0.1f);
  for (int i = 0; i < 10000; ++i) {
    const float v = normal(rng), h = flow::round_to_half(v);
    CHECK(flow::round_to_half(h) == h);
    CHECK(std::abs(h - v) <= std::abs(v) * (1.0f / 2048) + 1e-8f);  // half an ulp of 11 bits
  }
}

TEST_CASE("each packed float16 kernel equals the float32 product of the rounded matrix", "[half]") {
  std::mt19937 rng(9);
  int kernels = 0;
  for (flow::HalfKernel kernel : {flow::HalfKernel::Portable, flow::HalfKernel::Avx2, flow::HalfKernel::Avx512}) {
    if (!flow::available(kernel)) continue;
    ++kernels;
    INFO(flow::kernel_name(kernel));
    for (auto [rows, cols] : {std::pair{1, 1}, {63, 2}, {64, 7}, {65, 681}, {576, 537}, {130, 1}}) {
      INFO(rows << " x " << cols);
      const Eigen::MatrixXf m = randn(rows, cols, rng);
      const Eigen::MatrixXf rounded = m.unaryExpr(&flow::round_to_half);
      const flow::HalfMatrix packed = flow::pack_half(m);
      CHECK(packed.rows == rows);
      CHECK(packed.cols == cols);
      const Eigen::VectorXf x = randn(cols, 1, rng);
      Eigen::VectorXf y = Eigen::VectorXf::Constant(rows + 1, 42.0f);  // one guard value past the end
      flow::multiply(packed, x.data(), y.data(), kernel);
      const Eigen::VectorXf expected = (rounded.cast<double>() * x.cast<double>()).cast<float>();
      CHECK((y.head(rows) - expected).norm() <= 1e-6f * expected.norm() + 1e-6f);
      CHECK(y[rows] == 42.0f);  // a partial last panel writes only its own rows
      // The float32 matrix itself differs by the rounding: the packed copy really is float16.
      if (rows * cols > 100) CHECK((m * x - expected).norm() > 1e-5f * expected.norm());
    }
  }
  CHECK(kernels >= 1);
  CHECK(flow::available(flow::best_half_kernel()));
}

TEST_CASE("a float16 model: one column reads the packed copies and agrees with a batch", "[half]") {
  for (flow::Variant v : {flow::Variant::MG, flow::Variant::SMG, flow::Variant::STMG}) {
    INFO(flow::variant_name(v));
    const flow::FlowModel full = flow::make_random_model(v, flow::default_hyperparameters(v), 12);
    flow::FlowModel half = full;
    flow::set_weight_format(half, flow::WeightFormat::F16);
    CHECK(flow::weight_format(half) == flow::WeightFormat::F16);
    CHECK(flow::weight_format(full) == flow::WeightFormat::F32);
    // Packed copies exist where this build has an F16C kernel; the portable one only serves as reference.
    const bool packs = flow::best_half_kernel() != flow::HalfKernel::Portable;
    for (const flow::FlowStep& step : half.flow_steps) {
      CHECK(step.cond.lstm.packed.rows == (packs ? step.cond.lstm.weight.rows() : 0));
      CHECK(step.cond.out.packed.cols == (packs ? step.cond.out.weight.cols() : 0));
      CHECK(step.cond.lstm.weight == step.cond.lstm.weight.unaryExpr(&flow::round_to_half));
    }
    // The LSTM and output matrices are ~96 % of a frame's bytes; float16 halves them.
    const double ratio = double(flow::frame_weight_bytes(half)) / double(flow::frame_weight_bytes(full));
    CHECK(ratio > (packs ? 0.5 : 0.99));
    CHECK(ratio < (packs ? 0.53 : 1.01));

    testnarrow::check_against_original(half, full, {1e-5f, 1e-2f});

    flow::set_weight_format(half, flow::WeightFormat::F32);  // back to float32 products, keeping the rounded values
    CHECK(half.flow_steps[0].cond.lstm.packed.empty());
    CHECK(flow::frame_weight_bytes(half) == flow::frame_weight_bytes(full));
  }
}
