#include "flow/layers/stgcn.h"

#include <algorithm>
#include <cassert>
#include <cstring>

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

// out[:, frame tau of window b] = ReLU(temporal conv of u + residual of `in`): the kernel-3
// convolution of every node, zero-padded at the window's ends:
//   out[tau] = bias + W_0 u[tau-1] + W_1 u[tau] + W_2 u[tau+1].
template <int F>
void temporal_frame(const StgcnBlock& block, const Eigen::Ref<const Eigen::MatrixXf>& in, const BufferView& u,
                    Eigen::Index N, Eigen::Index T, Eigen::Index b, Eigen::Index tau, BufferView& out) {
  using Features = Eigen::Matrix<float, F, 1>;
  const int features = int(u.rows()), inputs = int(in.rows());
  SmallVector<F> sum(features);
  for (Eigen::Index n = 0; n < N; ++n) {
    const Eigen::Index j = n + N * (tau + T * b);
    sum = block.tcn_bias;
    for (int d = 0; d < 3; ++d) {
      const Eigen::Index source = tau + d - 1;
      if (source < 0 || source >= T) continue;
      multiply_add<F>(block.tcn_weight.col(d * features).data(), features, u.col(j + (d - 1) * N).data(), features,
                      sum);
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
// convolution over all T frames of window b, read in place instead of stacking the frames.
template <int F>
void readout_window(const Stgcn& net, const BufferView& last, Eigen::Index N, Eigen::Index b, BufferView& result) {
  const int features = net.outputs(), T = net.frames;
  SmallVector<F> sum(features);
  for (Eigen::Index n = 0; n < N; ++n) {
    sum = net.readout_bias;
    for (int tau = 0; tau < T; ++tau)
      multiply_add<F>(net.readout_weight.col(tau * features).data(), features, last.col(n + N * (tau + T * b)).data(),
                      features, sum);
    column<F>(result, n + N * b) = sum;
  }
}

// Bit tau: frame tau of a window is (re)computed. Windows longer than 64 frames are always computed
// in full.
using FrameMask = uint64_t;
constexpr int kMaxMaskFrames = 64;
constexpr int kMaxBlocks = 16;  // flow_model.cpp's bound on stgcn_layers

FrameMask all_frames(int T) { return T >= kMaxMaskFrames ? ~FrameMask{0} : (FrameMask{1} << T) - 1; }  // T <= 64

// The frames each stage recomputes after a one-frame slide. Block l's graph convolution is per frame,
// so it reruns where its input changed; its temporal convolution also reads the neighbours, and the
// padding moved off frame T-2 (it has a right neighbour now) and onto frame 0.
struct SlideMasks {
  FrameMask gcn[kMaxBlocks], out[kMaxBlocks];
};

SlideMasks slide_masks(int blocks, int T) {
  SlideMasks m{};
  const FrameMask all = all_frames(T), last = FrameMask{1} << (T - 1);
  const FrameMask padding = 1 | (T >= 2 ? FrameMask{1} << (T - 2) : 0);
  FrameMask input = last;  // block 0 reads the history: only its new frame differs
  for (int l = 0; l < blocks; ++l) {
    m.gcn[l] = input;
    m.out[l] = ((input | input << 1 | input >> 1) | padding | input) & all;
    input = m.out[l];
  }
  return m;
}

// Drops frame 0 of window b: frame tau + 1 moves to tau.
void shift_window(Buffer& buffer, Eigen::Index F, Eigen::Index N, Eigen::Index T, Eigen::Index b) {
  float* window = buffer.data() + F * N * T * b;
  std::memmove(window, window + F * N, sizeof(float) * size_t(F * N * (T - 1)));
}

template <int F>
BufferView forward_cached(const Stgcn& net, const Eigen::Ref<const Eigen::MatrixXf>& x, StgcnScratch& scratch,
                          StgcnCache& cache, const WindowChange* change) {
  const Eigen::Index channels = net.outputs(), T = net.frames, columns = x.cols();
  const Eigen::Index N = net.blocks[0].gcn.nodes, windows = columns / (N * T);
  const int blocks = int(net.blocks.size());
  const bool incremental = T <= kMaxMaskFrames && blocks <= kMaxBlocks;
  const SlideMasks masks = incremental ? slide_masks(blocks, int(T)) : SlideMasks{};
  BufferView result = view(scratch.gcn, channels, N * windows);
  for (Eigen::Index b = 0; b < windows; ++b) {
    const WindowChange how = change ? change[b] : WindowChange::New;
    const bool reuse = incremental && how == WindowChange::Slid, same = how == WindowChange::Same;
    for (int l = 0; l < blocks; ++l) {
      const StgcnBlock& block = net.blocks[size_t(l)];
      const Eigen::Ref<const Eigen::MatrixXf> in =
          l == 0 ? x : Eigen::Ref<const Eigen::MatrixXf>(view(cache.out[size_t(l - 1)], channels, columns));
      BufferView u = view(cache.gcn[size_t(l)], channels, columns);
      BufferView out = view(cache.out[size_t(l)], channels, columns);
      FrameMask gcn = 0, temporal = 0;  // for a window that is the same as last time
      if (reuse) {
        shift_window(cache.gcn[size_t(l)], channels, N, T, b);
        shift_window(cache.out[size_t(l)], channels, N, T, b);
        gcn = masks.gcn[l];
        temporal = masks.out[l];
      }
      const bool full = !reuse && !same;  // a new window, or one too long for the masks
      const auto rerun = [full](FrameMask mask, Eigen::Index tau) {
        return full || (tau < kMaxMaskFrames && (mask >> tau & 1));
      };
      for (Eigen::Index tau = 0; tau < T;) {  // runs of frames: one graph-convolution call each
        if (!rerun(gcn, tau)) {
          ++tau;
          continue;
        }
        Eigen::Index end = tau;
        while (end < T && rerun(gcn, end)) ++end;
        const Eigen::Index first = N * (tau + T * b), count = N * (end - tau);
        forward(block.gcn, in.middleCols(first, count), u.middleCols(first, count), Activation::Relu);
        tau = end;
      }
      for (Eigen::Index tau = 0; tau < T; ++tau)
        if (rerun(temporal, tau)) temporal_frame<F>(block, in, u, N, T, b, tau, out);
    }
    readout_window<F>(net, view(cache.out[size_t(blocks - 1)], channels, columns), N, b, result);
  }
  return result;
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
    for (Eigen::Index b = 0; b < windows; ++b)
      for (Eigen::Index tau = 0; tau < T; ++tau) temporal_frame<F>(block, in, u, N, T, b, tau, out);
  }
  const BufferView last = view(*buffers[(net.blocks.size() - 1) % 2], channels, columns);
  BufferView result = view(scratch.gcn, channels, N * windows);  // the gcn buffer is free again
  for (Eigen::Index b = 0; b < windows; ++b) readout_window<F>(net, last, N, b, result);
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

StgcnCache make_stgcn_cache(const Stgcn& net, int batch) {
  StgcnCache cache;
  if (net.blocks.empty()) return cache;
  const Eigen::Index size = net.outputs() * net.blocks[0].gcn.nodes * net.frames * batch;
  cache.gcn.assign(net.blocks.size(), Buffer::Zero(size));
  cache.out.assign(net.blocks.size(), Buffer::Zero(size));
  return cache;
}

BufferView forward(const Stgcn& net, const Eigen::Ref<const Eigen::MatrixXf>& x, StgcnScratch& scratch,
                   StgcnCache& cache, const std::vector<WindowChange>& change) {
  assert(!cache.out.empty() && x.cols() * net.outputs() <= cache.out[0].size());
  const WindowChange* flags = change.empty() ? nullptr : change.data();
  switch (net.outputs()) {
    case 8: return forward_cached<8>(net, x, scratch, cache, flags);
    case 16: return forward_cached<16>(net, x, scratch, cache, flags);
    default: return forward_cached<Eigen::Dynamic>(net, x, scratch, cache, flags);
  }
}

}  // namespace flow
