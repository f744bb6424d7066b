// test_layers.cpp — each layer against a direct, loop-by-loop reading of docs/model.md.
#include "flow/core/error.h"
#include "flow/model/layers/actnorm.h"
#include "flow/model/layers/coupling.h"
#include "flow/model/layers/gconv.h"
#include "flow/model/layers/invconv.h"
#include "flow/model/layers/linear.h"
#include "flow/model/layers/lstm.h"
#include "flow/model/layers/sgcn.h"
#include "flow/model/layers/stgcn.h"
#include "flow/motion/graph.h"

#include <catch2/catch.hpp>

#include <Eigen/LU>

#include <cmath>
#include <random>
#include <utility>

namespace {

std::mt19937 rng(1234);

Eigen::MatrixXf randn(Eigen::Index rows, Eigen::Index cols, float scale = 1.0f) {
  std::normal_distribution<float> normal(0.0f, scale);
  Eigen::MatrixXf m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = normal(rng);
  return m;
}

void fill(flow::Parameters& params, float scale) {
  for (const flow::ParameterView& p : params) {
    const Eigen::MatrixXf values = randn(p.size(), 1, scale);
    flow::for_each_element(p, [&](int64_t i, int64_t offset) { p.data[offset] = values(i); });
  }
}

float rel_error(const Eigen::MatrixXf& a, const Eigen::MatrixXf& b) { return (a - b).norm() / b.norm(); }

float sigmoid(float x) { return 1.0f / (1.0f + std::exp(-x)); }

// The reference graph convolution, straight from the formula: Y = sum_p W_p X (A_p ⊙ M_p) + b.
Eigen::MatrixXf dense_gconv(const flow::GConv& g, const flow::Partition& a, const Eigen::MatrixXf& x) {
  const int N = g.nodes;
  Eigen::MatrixXf y(g.outputs, x.cols());
  for (Eigen::Index f = 0; f < x.cols() / N; ++f) {
    Eigen::MatrixXf out = g.bias.replicate(1, N);
    for (int p = 0; p < g.parts; ++p) {
      Eigen::MatrixXf am(N, N);
      for (int v = 0; v < N; ++v)
        for (int w = 0; w < N; ++w) am(v, w) = a[p](v, w) * g.importance[(p * N + v) * N + w];
      out += g.weight.middleCols(p * g.inputs, g.inputs) * x.middleCols(f * N, N) * am;
    }
    y.middleCols(f * N, N) = out;
  }
  return y;
}

// The ST-GCN on windows it has never seen: a fresh cache, every window new.
Eigen::MatrixXf stgcn_on_new_windows(const flow::Stgcn& net, const Eigen::Ref<const Eigen::MatrixXf>& x) {
  const int windows = int(x.cols()) / (net.blocks[0].gcn.nodes * net.frames);
  flow::StgcnScratch scratch = flow::make_stgcn_scratch(net, windows);
  flow::StgcnCache cache = flow::make_stgcn_cache(net, windows);
  return flow::forward(net, x, scratch, cache, {});
}

}  // namespace

TEST_CASE("parameter views lay C-order tensors into the layers' buffers", "[layers]") {
  flow::Lstm lstm = flow::make_lstm(2, 3);
  flow::Parameters params;
  flow::list_parameters(lstm, "lstm", params);
  REQUIRE(params.size() == 4);
  CHECK(params[0].name == "lstm.weight_ih_l0");
  CHECK(params[0].shape == std::vector<int64_t>{12, 2});
  CHECK(params[1].shape == std::vector<int64_t>{12, 3});
  // C-order element (r, c) of weight_hh is element 3 * r + c; it must land in weight(r, E + c).
  flow::for_each_element(params[1], [&](int64_t i, int64_t offset) { params[1].data[offset] = float(i); });
  CHECK(lstm.weight(5, 2 + 1) == 5 * 3 + 1);
  CHECK(lstm.weight(11, 2 + 2) == 11 * 3 + 2);
  CHECK(lstm.weight.leftCols(2).isZero());

  flow::GConv g = flow::make_gconv(2, 4, 3, 21);
  params.clear();
  flow::list_parameters(g, "g", params);
  CHECK(params[0].shape == std::vector<int64_t>{3, 4, 2});
  flow::for_each_element(params[0], [&](int64_t i, int64_t offset) { params[0].data[offset] = float(i); });
  CHECK(g.weight(3, 1 * 2 + 1) == (1 * 4 + 3) * 2 + 1);  // weight[p=1, o=3, i=1]
}

TEST_CASE("ActNorm inverts exactly and its log-determinant is the sum of logs", "[layers]") {
  flow::ActNorm a = flow::make_actnorm(63);
  a.bias = randn(63, 1, 0.3f);
  a.logs = randn(63, 1, 0.3f);
  flow::prepare(a);
  const Eigen::MatrixXf x = randn(63, 4);
  Eigen::MatrixXf y = x;
  flow::forward(a, y);
  CHECK(rel_error(y.col(2), ((x.col(2) + a.bias).array() * a.logs.array().exp()).matrix()) < 1e-6f);
  flow::inverse(a, y);
  CHECK(rel_error(y, x) < 1e-6f);
  CHECK(a.logdet == Approx(a.logs.sum()));
}

TEST_CASE("InvConv builds W = P L (U + diag(sign exp(log_s))) and inverts it", "[layers]") {
  for (int C : {3, 63}) {
    flow::InvConv inv = flow::make_invconv(C);
    std::vector<int> perm(C);
    for (int c = 0; c < C; ++c) perm[c] = (c * 2 + 1) % C;  // a permutation for odd C
    inv.P.setZero();
    for (int c = 0; c < C; ++c) inv.P(perm[c], c) = 1;
    inv.L = randn(C, C, 0.3f / std::sqrt(float(C)));  // full matrices: only the strict parts count
    inv.U = randn(C, C, 0.3f / std::sqrt(float(C)));
    inv.log_s = randn(C, 1, 0.2f);
    for (int c = 0; c < C; ++c) inv.sign_s[c] = c % 3 == 0 ? -1.0f : 1.0f;
    flow::prepare(inv);

    Eigen::MatrixXd L = inv.L.cast<double>();
    Eigen::MatrixXd U = inv.U.cast<double>();
    for (int r = 0; r < C; ++r)
      for (int c = 0; c < C; ++c) {
        if (r <= c) L(r, c) = r == c ? 1.0 : 0.0;
        if (r >= c) U(r, c) = r == c ? inv.sign_s[c] * std::exp(double(inv.log_s[c])) : 0.0;
      }
    const Eigen::MatrixXd W = inv.P.cast<double>() * L * U;
    CHECK((inv.W.cast<double>() - W).cwiseAbs().maxCoeff() < 1e-6);
    CHECK((inv.W_inverse.cast<double>() * W - Eigen::MatrixXd::Identity(C, C)).cwiseAbs().maxCoeff() < 1e-5);
    CHECK(inv.logdet_per_node == Approx(std::log(std::abs(W.determinant()))).margin(1e-4));

    const Eigen::MatrixXf x = randn(C, 21 * 2);
    Eigen::MatrixXf y(C, x.cols()), back(C, x.cols());
    flow::forward(inv, x, y);
    flow::inverse(inv, y, back);
    CHECK(rel_error(back, x) < 1e-5f);
  }
  flow::InvConv bad = flow::make_invconv(3);
  bad.P(0, 1) = 1;
  CHECK_THROWS_AS(flow::prepare(bad), flow::Error);
}

TEST_CASE("affine coupling transforms the second part of every node and inverts it", "[layers]") {
  for (int nodes : {1, 21}) {
    const int C = nodes == 1 ? 63 : 3;
    for (int step : {0, 1}) {
      const flow::Coupling c = flow::make_coupling(nodes, C, step);
      CHECK(c.c1 == (step == 0 ? C / 2 : C - C / 2));
      const int B = 3;
      const Eigen::MatrixXf x = randn(nodes * C, B), h = randn(2 * nodes * c.c2, B);
      Eigen::MatrixXf y = x;
      Eigen::VectorXf logdet = Eigen::VectorXf::Zero(B);
      flow::forward(c, h, y, logdet);
      for (int j = 0; j < B; ++j) {
        double expected_logdet = 0;
        for (int n = 0; n < nodes; ++n)
          for (int ch = 0; ch < C; ++ch) {
            const int i = n * C + ch;
            if (ch < c.c1) {
              CHECK(y(i, j) == x(i, j));
              continue;
            }
            const int k = n * c.c2 + (ch - c.c1);
            const float s = sigmoid(h(k, j) + 2.0f) + 1e-6f;
            CHECK(y(i, j) == Approx((x(i, j) + h(nodes * c.c2 + k, j)) * s).epsilon(1e-5));
            expected_logdet += std::log(s);
          }
        CHECK(logdet[j] == Approx(expected_logdet).epsilon(1e-5));
      }
      Eigen::MatrixXf pass(nodes * c.c1, B);
      flow::pass_through_part(c, y, pass);
      for (int n = 0; n < nodes; ++n) CHECK(pass.middleRows(n * c.c1, c.c1) == x.middleRows(n * C, c.c1));
      Eigen::VectorXf inverse_logdet = Eigen::VectorXf::Zero(B);
      flow::inverse(c, h, y, inverse_logdet);
      CHECK(rel_error(y, x) < 1e-5f);
      CHECK(rel_error(inverse_logdet, logdet) < 1e-6f);
    }
  }
}

TEST_CASE("LSTM follows torch.nn.LSTM and carries its state", "[layers]") {
  const int E = 4, H = 3, B = 2;
  flow::Lstm lstm = flow::make_lstm(E, H);
  flow::Parameters params;
  flow::list_parameters(lstm, "lstm", params);
  fill(params, 0.5f);
  flow::prepare(lstm);
  flow::LstmState state = flow::make_lstm_state(lstm, B);
  Eigen::MatrixXf input(E + H, B), gates(4 * H, B);
  Eigen::MatrixXf h = Eigen::MatrixXf::Zero(H, B), c = Eigen::MatrixXf::Zero(H, B);
  for (int frame = 0; frame < 3; ++frame) {
    const Eigen::MatrixXf e = randn(E, B);
    input.topRows(E) = e;
    flow::forward(lstm, input, gates, state);
    for (int j = 0; j < B; ++j) {  // the reference: the equations of torch.nn.LSTM, one unit at a time
      const Eigen::VectorXf pre =
          lstm.weight.leftCols(E) * e.col(j) + lstm.bias_ih + lstm.weight.rightCols(H) * h.col(j) + lstm.bias_hh;
      for (int u = 0; u < H; ++u) {
        const float i = sigmoid(pre[u]), f = sigmoid(pre[H + u]), g = std::tanh(pre[2 * H + u]),
                    o = sigmoid(pre[3 * H + u]);
        c(u, j) = f * c(u, j) + i * g;
        h(u, j) = o * std::tanh(c(u, j));
      }
    }
    CHECK((state.h - h).cwiseAbs().maxCoeff() < 1e-5f);
    CHECK((state.c - c).cwiseAbs().maxCoeff() < 1e-5f);
  }
  CHECK(state.h.norm() > 0.01f);
  flow::reset(state);
  CHECK(state.h.isZero());
  CHECK(state.c.isZero());
}

TEST_CASE("Linear is W x + b", "[layers]") {
  flow::Linear l = flow::make_linear(5, 2);
  l.weight = randn(2, 5);
  l.bias = randn(2, 1);
  const Eigen::MatrixXf x = randn(5, 3);
  Eigen::MatrixXf y(2, 3);
  flow::forward(l, x, y);
  CHECK(rel_error(y, (l.weight * x).colwise() + l.bias) < 1e-6f);
}

TEST_CASE("graph convolution matches the dense ST-GCN formula with edge importance", "[layers]") {
  const flow::Partition a = flow::spatial_partition();
  REQUIRE(a.size() == 3);
  flow::GConv g = flow::make_gconv(3, 5, 3, 21);
  flow::Parameters params;
  flow::list_parameters(g, "g", params);
  fill(params, 0.5f);
  g.importance.array() += 1.0f;
  flow::prepare(g, a);
  CHECK(g.edges.size() == 21 + 2 * 20);  // self, centripetal, centrifugal: A_p's sparsity

  const Eigen::MatrixXf x = randn(3, 21 * 4);  // four frames
  Eigen::MatrixXf y(5, x.cols());
  flow::forward(g, x, y);
  CHECK(rel_error(y, dense_gconv(g, a, x)) < 1e-5f);

  flow::Sgcn net = flow::make_sgcn(2, 4, 2, 3, 21);
  params.clear();
  flow::list_parameters(net, "sgcn", params);
  CHECK(params[0].name == "sgcn.0.weight");
  CHECK(params.back().name == "sgcn.1.importance");
  fill(params, 0.5f);
  flow::prepare(net, a);
  flow::SgcnScratch scratch = flow::make_sgcn_scratch(net, 3);
  const Eigen::MatrixXf x2 = randn(2, 21 * 3);
  const Eigen::MatrixXf out = flow::forward(net, x2, scratch);
  const Eigen::MatrixXf first = dense_gconv(net.layers[0], a, x2).cwiseMax(0.0f);
  CHECK(rel_error(out, dense_gconv(net.layers[1], a, first).cwiseMax(0.0f)) < 1e-5f);
}

TEST_CASE("ST-GCN matches a loop-by-loop reading of the contract", "[layers]") {
  const flow::Partition a = flow::spatial_partition();
  const int T = 4, F = 5, N = 21, B = 2;
  const int kernel = GENERATE(3, 1);  // STMG's temporal kernel, and SMG's (frame by frame)
  INFO("temporal kernel " << kernel);
  flow::Stgcn net = flow::make_stgcn(3, F, 2, T, 3, N, kernel);
  REQUIRE(net.blocks[0].has_residual_weights);
  REQUIRE(!net.blocks[1].has_residual_weights);
  flow::Parameters params;
  flow::list_parameters(net, "stgcn", params);
  fill(params, 0.4f);
  for (auto& block : net.blocks) block.gcn.importance.array() += 1.0f;
  flow::prepare(net, a);
  const Eigen::MatrixXf history = randn(63 * T, B);  // frame-major, node-major
  const Eigen::Map<const Eigen::MatrixXf> x(history.data(), 3, N * T * B);
  const Eigen::MatrixXf out = stgcn_on_new_windows(net, x);
  REQUIRE(out.rows() == F);
  REQUIRE(out.cols() == N * B);

  // The reference reads the weights back through the file's C-order names.
  const auto weight3 = [&](const std::string& name, int o, int i, int d) {
    for (const flow::ParameterView& p : params)
      if (p.name == name) return p.data[o * p.strides[0] + i * p.strides[1] + d * p.strides[2]];
    FAIL("no " << name);
    return 0.0f;
  };
  for (int b = 0; b < B; ++b) {
    Eigen::MatrixXf X = x.middleCols(b * N * T, N * T);  // column n + N tau
    for (int l = 0; l < 2; ++l) {
      const flow::StgcnBlock& block = net.blocks[l];
      const Eigen::MatrixXf u = dense_gconv(block.gcn, a, X).cwiseMax(0.0f);
      Eigen::MatrixXf v(F, N * T);
      const std::string name = "stgcn." + std::to_string(l) + ".tcn.weight";
      for (int n = 0; n < N; ++n)
        for (int tau = 0; tau < T; ++tau)
          for (int o = 0; o < F; ++o) {
            float sum = block.tcn_bias[o];
            for (int d = 0; d < kernel; ++d) {
              const int src = tau + d - kernel / 2;
              if (src < 0 || src >= T) continue;
              for (int i = 0; i < F; ++i) sum += weight3(name, o, i, d) * u(i, n + N * src);
            }
            v(o, n + N * tau) = sum;
          }
      const Eigen::MatrixXf r =
          block.has_residual_weights ? Eigen::MatrixXf((block.residual.weight * X).colwise() + block.residual.bias) : X;
      X = (v + r).cwiseMax(0.0f);
    }
    for (int n = 0; n < N; ++n)
      for (int o = 0; o < F; ++o) {
        float sum = net.readout_bias[o];
        for (int tau = 0; tau < T; ++tau)
          for (int i = 0; i < F; ++i) sum += weight3("stgcn.readout.weight", o, i, tau) * X(i, n + N * tau);
        CHECK(out(o, n + N * b) == Approx(sum).epsilon(1e-4).margin(1e-5));
      }
  }
}

TEST_CASE("ST-GCN over sliding windows: the cache gives exactly a new window's result", "[layers]") {
  const flow::Partition a = flow::spatial_partition();
  // T_h = 70 is beyond the frame masks: every slid window is then computed in full. F = 5 takes the
  // kernels of run-time size; T = 1 and 2 have the padding on every frame.
  // Kernel 1 (SMG's history encoder) sends nothing to its neighbours: a slide recomputes one frame.
  struct Case {
    int layers, T, F, kernel;
  };
  for (auto [layers, T, F, kernel] : {Case{1, 10, 8, 3},
                                      {2, 10, 8, 3},
                                      {3, 10, 8, 3},
                                      {2, 70, 8, 3},
                                      {2, 4, 5, 3},
                                      {2, 1, 16, 3},
                                      {2, 2, 8, 3},
                                      {2, 10, 16, 1},
                                      {3, 4, 5, 1},
                                      {2, 1, 8, 1}}) {
    INFO("blocks " << layers << ", T " << T << ", F " << F << ", kernel " << kernel);
    const int N = 21, B = 3;
    flow::Stgcn net = flow::make_stgcn(3, F, layers, T, 3, N, kernel);
    flow::Parameters params;
    flow::list_parameters(net, "stgcn", params);
    fill(params, 0.4f);
    flow::prepare(net, a);
    flow::StgcnScratch scratch = flow::make_stgcn_scratch(net, B);
    flow::StgcnCache cache = flow::make_stgcn_cache(net, B);

    // Column 0 slides along a stream of frames, column 1 gets unrelated windows, column 2 repeats one.
    const Eigen::MatrixXf stream = randn(63, T + 40);
    Eigen::MatrixXf history(63 * T, B);
    const Eigen::MatrixXf fixed = randn(63 * T, 1);
    std::vector<flow::WindowChange> change(B, flow::WindowChange::New);
    for (int t = 0; t < 40; ++t) {
      for (int tau = 0; tau < T; ++tau) history.col(0).segment(63 * tau, 63) = stream.col(t + tau);
      history.col(1) = randn(63 * T, 1);
      history.col(2) = fixed;
      const Eigen::Map<const Eigen::MatrixXf> x(history.data(), 3, N * T * B);
      const Eigen::MatrixXf cached = flow::forward(net, x, scratch, cache, change);
      const Eigen::MatrixXf stateless = stgcn_on_new_windows(net, x);
      REQUIRE(cached.cols() == stateless.cols());
      CHECK((cached - stateless).cwiseAbs().maxCoeff() == 0.0f);  // the same arithmetic, frame by frame
      change = {flow::WindowChange::Slid, flow::WindowChange::New, flow::WindowChange::Same};
    }
    if (T > 64 || T == 1) continue;  // (at T = 1 a slide recomputes the whole window anyway)
    // A window wrongly marked slid gives a different answer: the cache really is read.
    history.col(0) = randn(63 * T, 1);
    const Eigen::Map<const Eigen::MatrixXf> x(history.data(), 3, N * T * B);
    const Eigen::MatrixXf wrong = flow::forward(net, x, scratch, cache, change);
    const Eigen::MatrixXf right = stgcn_on_new_windows(net, x);
    CHECK((wrong.col(0) - right.col(0)).cwiseAbs().maxCoeff() > 1e-3f);
  }
}
