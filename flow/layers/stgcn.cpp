#include "flow/layers/stgcn.h"

#include <algorithm>

namespace flow {

Stgcn make_stgcn(int inputs, int channels, int blocks, int frames, int parts, int nodes) {
  Stgcn net;
  net.frames = frames;
  for (int l = 0; l < blocks; ++l) {
    StgcnBlock block;
    const int block_inputs = l == 0 ? inputs : channels;
    block.gcn = make_gconv(block_inputs, channels, parts, nodes);
    block.tcn_weight = Eigen::MatrixXf::Zero(channels, 3 * channels);
    block.tcn_bias = Eigen::VectorXf::Zero(channels);
    block.has_residual_weights = block_inputs != channels;
    if (block.has_residual_weights) block.residual = make_linear(block_inputs, channels);
    net.blocks.push_back(std::move(block));
  }
  net.readout_weight = Eigen::MatrixXf::Zero(channels, frames * channels);
  net.readout_bias = Eigen::VectorXf::Zero(channels);
  return net;
}

void prepare(Stgcn& net, const Partition& partition) {
  for (StgcnBlock& block : net.blocks) prepare(block.gcn, partition);
}

void list_parameters(Stgcn& net, const std::string& prefix, Parameters& out) {
  const int64_t F = net.outputs(), T = net.frames;
  for (size_t l = 0; l < net.blocks.size(); ++l) {
    StgcnBlock& block = net.blocks[l];
    const std::string name = prefix + "." + std::to_string(l);
    list_parameters(block.gcn, name + ".gcn", out);
    // C-order (o, i, d) lives at o + F * (d * F + i).
    out.push_back({name + ".tcn.weight", {F, F, 3}, {1, F, F * F}, block.tcn_weight.data()});
    out.push_back(contiguous_view(name + ".tcn.bias", {F}, block.tcn_bias.data()));
    if (block.has_residual_weights) list_parameters(block.residual, name + ".res", out);
  }
  out.push_back({prefix + ".readout.weight", {F, F, T}, {1, F, F * F}, net.readout_weight.data()});
  out.push_back(contiguous_view(prefix + ".readout.bias", {F}, net.readout_bias.data()));
}

StgcnScratch make_stgcn_scratch(const Stgcn& net, int max_batch) {
  if (net.blocks.empty()) return {};
  const Eigen::Index N = net.blocks[0].gcn.nodes, F = net.outputs(), T = net.frames;
  const Eigen::Index columns = N * T * max_batch;
  return {Buffer::Zero(F * columns), Buffer::Zero(F * columns), Buffer::Zero(F * columns)};
}

namespace {

// out = ReLU(temporal conv of u + residual of `in`), column by column. The kernel-3 convolution of
// every node, zero-padded at each window's ends: out[tau] = bias + W_0 u[tau-1] + W_1 u[tau] + W_2 u[tau+1].
template <int F>
void temporal_block(const StgcnBlock& block, const Eigen::Ref<const Eigen::MatrixXf>& in, const BufferView& u,
                    Eigen::Index N, Eigen::Index T, BufferView& out) {
  using Features = Eigen::Matrix<float, F, 1>;
  const int features = int(u.rows()), inputs = int(in.rows());
  const Eigen::Index windows = u.cols() / (N * T);
  SmallVector<F> sum(features);
  for (Eigen::Index b = 0; b < windows; ++b)
    for (Eigen::Index tau = 0; tau < T; ++tau)
      for (Eigen::Index n = 0; n < N; ++n) {
        const Eigen::Index j = n + N * (tau + T * b);
        sum = block.tcn_bias;
        for (int d = 0; d < 3; ++d) {
          const Eigen::Index source = tau + d - 1;
          if (source < 0 || source >= T) continue;
          multiply_add<F>(block.tcn_weight.col(d * features).data(), features, u.col(j + (d - 1) * N).data(),
                          features, sum);
        }
        if (block.has_residual_weights) {
          sum += block.residual.bias;
          multiply_add<F>(block.residual.weight.data(), features, in.col(j).data(), inputs, sum);
        } else {
          sum += Features::Map(in.col(j).data(), features);
        }
        column<F>(out, j) = sum.cwiseMax(0.0f);
      }
}

// result[:, n + N b] = bias + sum over tau of R_tau last[:, n + N (tau + T b)]: the readout
// convolution over all T frames, read in place instead of stacking the frames.
template <int F>
void readout(const Stgcn& net, const BufferView& last, Eigen::Index N, BufferView& result) {
  const int features = net.outputs(), T = net.frames;
  SmallVector<F> sum(features);
  for (Eigen::Index j = 0; j < result.cols(); ++j) {
    const Eigen::Index b = j / N, n = j % N;
    sum = net.readout_bias;
    for (int tau = 0; tau < T; ++tau)
      multiply_add<F>(net.readout_weight.col(tau * features).data(), features, last.col(n + N * (tau + T * b)).data(),
                      features, sum);
    column<F>(result, j) = sum;
  }
}

template <int F>
BufferView forward_fixed(const Stgcn& net, const Eigen::Ref<const Eigen::MatrixXf>& x, StgcnScratch& scratch) {
  const Eigen::Index channels = net.outputs(), T = net.frames, columns = x.cols();
  const Eigen::Index N = net.blocks[0].gcn.nodes, windows = columns / (N * T);
  Buffer* buffers[2] = {&scratch.ping, &scratch.pong};  // block l writes buffers[l % 2]
  for (size_t l = 0; l < net.blocks.size(); ++l) {
    const StgcnBlock& block = net.blocks[l];
    const Eigen::Ref<const Eigen::MatrixXf> in =
        l == 0 ? x : Eigen::Ref<const Eigen::MatrixXf>(view(*buffers[(l - 1) % 2], channels, columns));
    BufferView u = view(scratch.gcn, channels, columns);
    BufferView out = view(*buffers[l % 2], channels, columns);
    forward(block.gcn, in, u, Activation::Relu);
    temporal_block<F>(block, in, u, N, T, out);
  }
  const BufferView last = view(*buffers[(net.blocks.size() - 1) % 2], channels, columns);
  BufferView result = view(scratch.gcn, channels, N * windows);  // the gcn buffer is free again
  readout<F>(net, last, N, result);
  return result;
}

}  // namespace

BufferView forward(const Stgcn& net, const Eigen::Ref<const Eigen::MatrixXf>& x, StgcnScratch& scratch) {
  switch (net.outputs()) {  // shipped: F_p = 8
    case 8: return forward_fixed<8>(net, x, scratch);
    case 16: return forward_fixed<16>(net, x, scratch);
    default: return forward_fixed<Eigen::Dynamic>(net, x, scratch);
  }
}

}  // namespace flow
