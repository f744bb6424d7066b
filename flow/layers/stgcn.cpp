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
  Eigen::Index mixed = 0;
  for (const StgcnBlock& block : net.blocks) mixed = std::max<Eigen::Index>(mixed, block.gcn.parts * block.gcn.inputs);
  const Eigen::Index columns = N * T * max_batch;
  return {Buffer::Zero(mixed * columns), Buffer::Zero(F * columns), Buffer::Zero(F * columns),
          Buffer::Zero(F * columns), Buffer::Zero(T * F * N * max_batch)};
}

namespace {

// The kernel-3 temporal convolution of every node, zero-padded at each window's ends:
// out[tau] = bias + W_0 u[tau-1] + W_1 u[tau] + W_2 u[tau+1], as three products over shifted frames.
void temporal_conv(const StgcnBlock& block, const BufferView& u, Eigen::Index N, Eigen::Index T, BufferView& out) {
  const Eigen::Index F = u.rows(), windows = u.cols() / (N * T), inner = (T - 1) * N;
  out.noalias() = block.tcn_weight.middleCols(F, F) * u;
  out.colwise() += block.tcn_bias;
  if (T < 2) return;
  for (Eigen::Index b = 0; b < windows; ++b) {
    const Eigen::Index first = b * T * N;
    out.middleCols(first + N, inner).noalias() += block.tcn_weight.leftCols(F) * u.middleCols(first, inner);
    out.middleCols(first, inner).noalias() += block.tcn_weight.rightCols(F) * u.middleCols(first + N, inner);
  }
}

}  // namespace

BufferView forward(const Stgcn& net, const Eigen::Ref<const Eigen::MatrixXf>& x, StgcnScratch& scratch) {
  const Eigen::Index F = net.outputs(), T = net.frames, columns = x.cols();
  const Eigen::Index N = net.blocks[0].gcn.nodes, windows = columns / (N * T);
  Buffer* buffers[2] = {&scratch.ping, &scratch.pong};  // block l writes buffers[l % 2]
  for (size_t l = 0; l < net.blocks.size(); ++l) {
    const StgcnBlock& block = net.blocks[l];
    const Eigen::Index inputs = block.gcn.inputs;
    const Eigen::Ref<const Eigen::MatrixXf> in =
        l == 0 ? x : Eigen::Ref<const Eigen::MatrixXf>(view(*buffers[(l - 1) % 2], F, columns));
    BufferView u = view(scratch.gcn, F, columns);
    BufferView out = view(*buffers[l % 2], F, columns);
    forward(block.gcn, in, view(scratch.mixed, block.gcn.parts * inputs, columns), u);
    u = u.cwiseMax(0.0f);
    temporal_conv(block, u, N, T, out);
    if (block.has_residual_weights) {
      out.noalias() += block.residual.weight * in;
      out.colwise() += block.residual.bias;
    } else {
      out += in;
    }
    out = out.cwiseMax(0.0f);
  }

  // Readout: stacked rows [tau F, (tau+1) F) of node n = the last block's features at frame tau.
  const BufferView last = view(*buffers[(net.blocks.size() - 1) % 2], F, columns);
  BufferView stacked = view(scratch.stacked, T * F, N * windows);
  for (Eigen::Index b = 0; b < windows; ++b)
    for (Eigen::Index tau = 0; tau < T; ++tau)
      stacked.block(tau * F, b * N, F, N) = last.middleCols((tau + T * b) * N, N);
  BufferView result = view(scratch.gcn, F, N * windows);  // the gcn buffer is free again
  result.noalias() = net.readout_weight * stacked;
  result.colwise() += net.readout_bias;
  return result;
}

}  // namespace flow
