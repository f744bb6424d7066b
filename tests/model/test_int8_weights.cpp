// test_int8_weights.cpp — int8 LSTM weights: row quantization, every packed kernel this build has
// against the float32 product (and each other, bit for bit), an int8 model against its batched
// float32 path and its float32 original, and int8 model files (round trip and bad files).
#include "flow/core/error.h"
#include "flow/model/development_model.h"
#include "flow/model/flow_model.h"
#include "flow/model/layers/int8_matrix.h"
#include "flow/model/model_file.h"
#include "flow/motion/synthetic_walk.h"
#include "tests/load_error.h"
#include "tests/narrow_weights.h"
#include "tests/test_data.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>

namespace {

using testnarrow::randn;

// m rounded to row scales per column block, as an LSTM's [W_ih | W_hh].
struct Quantized {
  Eigen::MatrixXf values, scales;
  flow::Int8Matrix packed;
};
Quantized quantize(Eigen::MatrixXf m, const std::vector<int>& starts) {
  Eigen::MatrixXf scales(m.rows(), Eigen::Index(starts.size()));
  for (size_t b = 0; b < starts.size(); ++b) {
    const int end = b + 1 < starts.size() ? starts[b + 1] : int(m.cols());
    flow::quantize_rows(m.middleCols(starts[b], end - starts[b]), scales.col(Eigen::Index(b)));
  }
  flow::Int8Matrix packed = flow::pack_int8(m, starts, scales);
  return {std::move(m), std::move(scales), std::move(packed)};
}

std::vector<flow::Int8Kernel> kernels() {
  std::vector<flow::Int8Kernel> out;
  for (flow::Int8Kernel k : {flow::Int8Kernel::Portable, flow::Int8Kernel::Avx2, flow::Int8Kernel::Avx512Vnni})
    if (flow::available(k)) out.push_back(k);
  return out;
}

}  // namespace

TEST_CASE("row quantization: the largest weight of a row at +-127 levels, every weight within half a level", "[int8]") {
  std::mt19937 rng(2);
  const Eigen::MatrixXf m = randn(9, 40, rng);
  Eigen::MatrixXf q = m;
  Eigen::VectorXf scale(9);
  flow::quantize_rows(q, scale);
  for (int r = 0; r < 9; ++r) {
    CHECK(scale[r] == Approx(m.row(r).cwiseAbs().maxCoeff() / 127.0f));
    for (int j = 0; j < 40; ++j) {
      const float level = q(r, j) / scale[r];
      CHECK(std::abs(level - std::round(level)) < 1e-4f);
      CHECK(std::abs(level) <= 127.0f + 1e-4f);
      CHECK(std::abs(q(r, j) - m(r, j)) <= 0.5f * scale[r] * (1 + 1e-5f));
    }
  }
  Eigen::MatrixXf again = q;  // idempotent on its own grid
  Eigen::VectorXf scale2(9);
  flow::quantize_rows(again, scale2);
  CHECK((again - q).cwiseAbs().maxCoeff() <= 1e-6f * q.cwiseAbs().maxCoeff());
  Eigen::MatrixXf zero = Eigen::MatrixXf::Zero(2, 5);
  flow::quantize_rows(zero, scale.head(2));
  CHECK(scale.head(2) == Eigen::Vector2f(1, 1));
  CHECK(zero.isZero());
}

TEST_CASE("each int8 kernel equals the float32 product of the quantized matrix, and the others bit for bit", "[int8]") {
  std::mt19937 rng(9);
  REQUIRE(!kernels().empty());
  CHECK(flow::available(flow::best_int8_kernel()));
  struct Shape {
    int rows;
    std::vector<int> starts;
    int cols;
  };
  // Odd column blocks (padding pairs), partial last panels, and a block longer than one segment.
  const Shape shapes[] = {{1, {0}, 1},          {63, {0}, 2},  {64, {0, 3}, 7},      {65, {0, 537}, 681},
                          {576, {0, 537}, 681}, {130, {0}, 1}, {70, {0, 2500}, 2600}};
  for (const Shape& s : shapes) {
    INFO(s.rows << " x " << s.cols << ", blocks " << s.starts.size());
    const Eigen::MatrixXf m = randn(s.rows, s.cols, rng);
    const Quantized q = quantize(m, s.starts);
    // x with a wide range of magnitudes: rounding it to 16 bits is relative to each segment's largest.
    Eigen::VectorXf x = randn(s.cols, 1, rng);
    x.head(std::min(s.cols, 5)) *= 20.0f;
    const Eigen::VectorXf expected = (q.values.cast<double>() * x.cast<double>()).cast<float>();
    Eigen::VectorXf first;
    for (flow::Int8Kernel kernel : kernels()) {
      INFO(flow::int8_kernel_name(kernel));
      Eigen::VectorXf y = Eigen::VectorXf::Constant(s.rows + 1, 42.0f);  // one guard value past the end
      flow::multiply(q.packed, x.data(), y.data(), kernel);
      // Rounding x to 16 bits moves each x_j by at most half a level of its segment, a level being at
      // most max|x| / 16513 (int8_matrix.h); beyond that only float32 rounding.
      const Eigen::ArrayXf bound =
          0.5f * (x.cwiseAbs().maxCoeff() / 16513.0f) * q.values.cwiseAbs().rowwise().sum().array() +
          1e-5f * (q.values.cwiseAbs() * x.cwiseAbs()).array() + 1e-6f;
      CHECK(((y.head(s.rows) - expected).cwiseAbs().array() <= bound).all());
      CHECK((y.head(s.rows) - expected).norm() <= 1e-3f * expected.norm());
      CHECK(y[s.rows] == 42.0f);  // a partial last panel writes only its own rows
      if (first.size() == 0) first = y;
      CHECK(y == first);  // exact integer sums: every kernel gives the same bits
    }
    // The packed integers really are int8: the matrix before rounding gives a visibly different product.
    const Eigen::VectorXf unrounded = m * x;
    if (s.cols > 8) CHECK((first - unrounded).norm() > 1e-3f * unrounded.norm());  // (one column rounds exactly)
  }
}

TEST_CASE("an int8 product of a zero vector is zero, and NaN or infinity in x makes NaN", "[int8]") {
  std::mt19937 rng(4);
  const Quantized q = quantize(randn(70, 30, rng), {0, 11});
  for (flow::Int8Kernel kernel : kernels()) {
    INFO(flow::int8_kernel_name(kernel));
    Eigen::VectorXf x = Eigen::VectorXf::Zero(30), y = Eigen::VectorXf::Constant(70, 3.0f);
    flow::multiply(q.packed, x.data(), y.data(), kernel);
    CHECK(y.isZero());
    x[13] = std::numeric_limits<float>::quiet_NaN();
    flow::multiply(q.packed, x.data(), y.data(), kernel);
    CHECK(y.array().isNaN().all());
    x[13] = std::numeric_limits<float>::infinity();
    y.setZero();
    flow::multiply(q.packed, x.data(), y.data(), kernel);
    CHECK(y.array().isNaN().all());
  }
}

TEST_CASE("an int8 model: LSTMs int8, output layers float16, exact both ways, near its float32 original", "[int8]") {
  for (flow::Variant v : {flow::Variant::MG, flow::Variant::SMG, flow::Variant::STMG}) {
    INFO(flow::variant_name(v));
    const flow::FlowModel full = flow::make_random_model(v, flow::default_hyperparameters(v), 12);
    flow::FlowModel int8 = full;
    flow::set_weight_format(int8, flow::WeightFormat::I8);
    CHECK(flow::weight_format(int8) == flow::WeightFormat::I8);
    for (const flow::FlowStep& step : int8.flow_steps) {
      CHECK(step.cond.lstm.packed8.rows == step.cond.lstm.weight.rows());
      CHECK(step.cond.lstm.packed.empty());
      CHECK(step.cond.out.format == flow::WeightFormat::F16);
    }
    // A quarter of float32's bytes for the LSTMs; the output layers and the rest stay wider.
    const double ratio = double(flow::frame_weight_bytes(int8)) / double(flow::frame_weight_bytes(full));
    CHECK(ratio > 0.25);
    CHECK(ratio < 0.30);

    // One column rounds x to 16 bits, a batch multiplies float32 (int8_matrix.h): 1e-4, not 1e-5.
    testnarrow::check_against_original(int8, full, {1e-4f, 5e-2f});

    flow::set_weight_format(int8, flow::WeightFormat::F32);  // back to float32 products, keeping the values
    CHECK(int8.flow_steps[0].cond.lstm.packed8.empty());
    const Eigen::MatrixXf& w = int8.flow_steps[0].cond.lstm.weight;
    CHECK(w != full.flow_steps[0].cond.lstm.weight);
    CHECK((w - full.flow_steps[0].cond.lstm.weight).cwiseAbs().maxCoeff() <
          0.01f * full.flow_steps[0].cond.lstm.weight.cwiseAbs().maxCoeff());
  }
}

TEST_CASE("an int8 model file: I8 matrices with row scales, loaded back exactly", "[int8][model_file]") {
  flow::FlowModel model = flow::make_random_model(flow::Variant::STMG, flow::small_hyperparameters(), 3);
  flow::set_weight_format(model, flow::WeightFormat::I8);
  const std::string path = testdata::temp_dir() + "/int8.safetensors";
  flow::save_model(path, model);
  const flow::SafeTensors file = flow::read_safetensors(path);
  const flow::Tensor& ih = file.tensors.at("steps.1.cond.lstm.weight_ih_l0");
  CHECK(ih.dtype == flow::DType::I8);
  CHECK(file.tensors.at("steps.1.cond.lstm.weight_hh_l0").dtype == flow::DType::I8);
  CHECK(file.tensors.at("steps.1.cond.lstm.weight_ih_l0.scale").shape == std::vector<int64_t>{96});
  CHECK(file.tensors.at("steps.1.cond.out.weight").dtype == flow::DType::F16);
  CHECK(file.tensors.at("steps.1.cond.lstm.bias_ih_l0").dtype == flow::DType::F32);
  const std::vector<float> levels = flow::tensor_to_floats(ih, "ih");
  CHECK(*std::max_element(levels.begin(), levels.end()) == 127.0f);  // some row's largest weight

  flow::FlowModel back = flow::load_model(path);
  CHECK(flow::weight_format(back) == flow::WeightFormat::I8);
  CHECK(back.flow_steps[1].cond.out.format == flow::WeightFormat::F16);
  for (size_t k = 0; k < model.flow_steps.size(); ++k) {
    CHECK(back.flow_steps[k].cond.lstm.weight == model.flow_steps[k].cond.lstm.weight);
    CHECK(back.flow_steps[k].cond.lstm.scales == model.flow_steps[k].cond.lstm.scales);
    CHECK(back.flow_steps[k].cond.lstm.packed8.panels == model.flow_steps[k].cond.lstm.packed8.panels);
  }
  flow::save_model(path, back);  // and saved again, the same file
  CHECK(flow::read_safetensors(path).tensors.at("steps.0.cond.lstm.weight_hh_l0").bytes ==
        file.tensors.at("steps.0.cond.lstm.weight_hh_l0").bytes);
}

TEST_CASE("int8 model files that are not what they claim give clear errors", "[int8][model_file]") {
  flow::FlowModel model = flow::make_random_model(flow::Variant::SMG, flow::small_hyperparameters(), 3);
  flow::set_weight_format(model, flow::WeightFormat::I8);
  const flow::SafeTensors good = flow::model_to_safetensors(model);
  using testdata::load_error;
  CHECK(load_error(good).empty());
  flow::SafeTensors file = good;
  const std::string ih = "steps.0.cond.lstm.weight_ih_l0";

  SECTION("missing row scales") {
    file.tensors.erase(ih + ".scale");
    CHECK_THAT(load_error(file), Catch::Contains("missing tensor '" + ih + ".scale'"));
  }
  SECTION("row scales of the wrong shape or sign") {
    const std::vector<float> five(5, 1.0f);
    file.tensors[ih + ".scale"] = flow::tensor_from_floats({5}, five.data());
    CHECK_THAT(load_error(file), Catch::Contains("'" + ih + ".scale' has shape [5], expected [96]"));
    std::vector<float> scales(96, 0.01f);
    scales[7] = -0.01f;
    file.tensors[ih + ".scale"] = flow::tensor_from_floats({96}, scales.data());
    CHECK_THAT(load_error(file), Catch::Contains("'" + ih + ".scale' must be positive"));
  }
  SECTION("one matrix of the layer int8, the other not") {
    const std::string hh = "steps.0.cond.lstm.weight_hh_l0";
    const std::vector<float> values = flow::tensor_to_floats(file.tensors.at(hh), hh);
    file.tensors[hh] = flow::tensor_from_floats(file.tensors.at(hh).shape, values.data(), flow::DType::F16);
    file.tensors.erase(hh + ".scale");
    CHECK_THAT(load_error(file), Catch::Contains("'" + ih + "' is I8 but its layer's other weight matrix is not"));
  }
  SECTION("int8 where only float weights may be") {
    const std::string out = "steps.1.cond.out.weight";
    const std::vector<int64_t> shape = file.tensors.at(out).shape;
    const std::vector<float> ones(size_t(shape[0] * shape[1]), 1.0f);
    file.tensors[out] = flow::tensor_from_floats(shape, ones.data(), flow::DType::I8);
    CHECK_THAT(load_error(file), Catch::Contains("'" + out + "' is I8, but only LSTM weight matrices may be int8"));
  }
  SECTION("row scales beside a float matrix") {
    flow::FlowModel f16 = model;
    flow::set_weight_format(f16, flow::WeightFormat::F16);
    file = flow::model_to_safetensors(f16);
    file.tensors[ih + ".scale"] = good.tensors.at(ih + ".scale");
    CHECK_THAT(load_error(file), Catch::Contains("unexpected tensor '" + ih + ".scale'"));
  }
}

TEST_CASE("I8 safetensors hold integers in [-128, 127] and nothing else", "[int8][safetensors]") {
  const float levels[4] = {-128, -1, 0, 127};
  const flow::Tensor t = flow::tensor_from_floats({4}, levels, flow::DType::I8);
  CHECK(t.bytes.size() == 4);
  CHECK(flow::tensor_to_floats(t, "t") == std::vector<float>(levels, levels + 4));
  CHECK(std::string(flow::dtype_name(flow::DType::I8)) == "I8");
  const float too_big[1] = {128}, fraction[1] = {0.5f};
  CHECK_THROWS_AS(flow::tensor_from_floats({1}, too_big, flow::DType::I8), flow::Error);
  CHECK_THROWS_AS(flow::tensor_from_floats({1}, fraction, flow::DType::I8), flow::Error);
}
