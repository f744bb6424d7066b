// stgcn.cpp — the ST-GCN over sliding history windows (see stgcn.h).
//
// Contents:  building · the per-frame stages (products, temporal sum, readout) · which frames a
//            slide recomputes · forward
#include "flow/model/layers/stgcn.h"

#include <cassert>

namespace flow {

// ---------------------------------------------------------------- building
Stgcn make_stgcn(int inputs, int channels, int blocks, int frames, int parts, int nodes, int kernel) {
  assert(kernel == 1 || kernel == 3);
  Stgcn net;
  net.frames = frames;
  net.kernel = kernel;
  for (int l = 0; l < blocks; ++l) {
    StgcnBlock block;
    const int block_inputs = l == 0 ? inputs : channels;
    block.gcn = make_gconv(block_inputs, channels, parts, nodes);
    block.tcn_weight = Eigen::MatrixXf::Zero(kernel * channels, channels);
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
  const int64_t F = net.outputs(), T = net.frames, K = net.kernel;
  for (size_t l = 0; l < net.blocks.size(); ++l) {
    StgcnBlock& block = net.blocks[l];
    const std::string name = prefix + "." + std::to_string(l);
    list_parameters(block.gcn, name + ".gcn", out);
    // C-order (o, i, d) is row o + F d, column i of the stacked [W_0; W_1; W_2].
    out.push_back({name + ".tcn.weight", {F, F, K}, {1, K * F, F}, block.tcn_weight.data()});
    out.push_back(contiguous_view(name + ".tcn.bias", {F}, block.tcn_bias.data()));
    if (block.has_residual_weights) list_parameters(block.residual, name + ".res", out);
  }
  out.push_back({prefix + ".readout.weight", {F, F, T}, {1, F, F * F}, net.readout_weight.data()});
  out.push_back(contiguous_view(prefix + ".readout.bias", {F}, net.readout_bias.data()));
}

StgcnScratch make_stgcn_scratch(const Stgcn& net, int max_batch) {
  if (net.blocks.empty()) return {};
  const Eigen::Index N = net.blocks[0].gcn.nodes, F = net.outputs();
  return {Buffer::Zero(F * N), Buffer::Zero(F * net.frames), Buffer::Zero(F * N * max_batch)};
}

StgcnCache make_stgcn_cache(const Stgcn& net, int batch) {
  StgcnCache cache;
  if (net.blocks.empty()) return cache;
  const Buffer zero = Buffer::Zero(net.outputs() * net.blocks[0].gcn.nodes * net.frames * batch);
  const Buffer neighbours = net.kernel == 3 ? zero : Buffer();  // kernel 1 sends nothing to its neighbours
  cache.blocks.assign(net.blocks.size(), {neighbours, zero, neighbours, zero});
  cache.head.assign(size_t(batch), 0);
  return cache;
}

// ---------------------------------------------------------------- the per-frame stages
namespace {

// F: the channel count when known at compile time (each vector then lives in registers).
template <int F>
using Vector = Eigen::Matrix<float, F, 1>;
template <int F>
constexpr int kThree = F == Eigen::Dynamic ? Eigen::Dynamic : 3 * F;
template <int F>  // a frame's three products, 3F
using Products = Eigen::Matrix<float, kThree<F>, 1, 0, F == Eigen::Dynamic ? 3 * kMaxSmallRows : 3 * F, 1>;

// One frame of a block: u = ReLU(graph convolution of `in`) (C_in x N), then for every node the
// products [W_0 u; W_1 u + bias + residual; W_2 u] (3F), each into its plane at column `first`
// (kernel 1: W u + bias + residual only).
// (Planes, not one 3F column per node: a temporal sum then reads a third of the bytes, and these
// come from L3 after the LSTM weights of a frame have passed through the L2.)
template <int F>
void frame_products(const StgcnBlock& block, const float* in, Eigen::Index N, Buffer& u, StgcnCache::Block& cache,
                    Eigen::Index first) {
  const int features = int(block.tcn_bias.size()), inputs = block.gcn.inputs;
  const int rows = int(block.tcn_weight.rows());  // kernel * F
  forward(block.gcn, ConstBufferView(in, inputs, N), view(u, features, N), Activation::Relu);
  Products<F> sum(3 * features);
  SmallVector<F> single(features), own(features);  // single: kernel 1's one product
  for (Eigen::Index n = 0; n < N; ++n) {
    if (block.has_residual_weights) {
      own = block.residual.bias;
      multiply_add(block.residual.weight.data(), features, in + n * inputs, inputs, own);
    } else {
      own = Vector<F>::Map(in + n * features, features);
    }
    const Eigen::Index column = features * (first + n);
    // Each accumulator has as many rows as the weight's columns, so that no read passes the last
    // column (AddressSanitizer caught kernel 1 summing 3F rows of F-row columns).
    if (rows == features) {  // kernel 1
      single.setZero();
      multiply_add(block.tcn_weight.data(), rows, u.data() + n * features, features, single);
      Vector<F>::Map(cache.own.data() + column, features) = single + block.tcn_bias + own;
      continue;
    }
    sum.setZero();
    multiply_add(block.tcn_weight.data(), rows, u.data() + n * features, features, sum);
    Vector<F>::Map(cache.to_next.data() + column, features) = Vector<F>::Map(sum.data(), features);
    Vector<F>::Map(cache.own.data() + column, features) =
        Vector<F>::Map(sum.data() + features, features) + block.tcn_bias + own;
    Vector<F>::Map(cache.to_previous.data() + column, features) = Vector<F>::Map(sum.data() + 2 * features, features);
  }
}

// A block's output at one frame: ReLU(own + from the previous frame + from the next), each null
// neighbour being the zero padding at a window's end.
template <int F>
void temporal_sum(const float* previous, const float* own, const float* next, Eigen::Index N, int features,
                  float* out) {
  SmallVector<F> sum(features);
  for (Eigen::Index n = 0; n < N; ++n) {
    const Eigen::Index column = n * features;
    sum = Vector<F>::Map(own + column, features);
    if (previous) sum += Vector<F>::Map(previous + column, features);
    if (next) sum += Vector<F>::Map(next + column, features);
    Vector<F>::Map(out + column, features) = sum.cwiseMax(0.0f);
  }
}

// result[:, n] = bias + sum over tau of R_tau out[:, node n of frame tau], frame tau at `frame[tau]`:
// node n's T frames are gathered first (T F floats), so the product is one run of multiply-adds.
template <int F>
void readout(const Stgcn& net, const float* const* frame, Eigen::Index N, Buffer& stacked, float* result) {
  const int features = net.outputs(), T = net.frames;
  SmallVector<F> sum(features);
  for (Eigen::Index n = 0; n < N; ++n) {
    for (int tau = 0; tau < T; ++tau)
      Vector<F>::Map(stacked.data() + tau * features, features) = Vector<F>::Map(frame[tau] + n * features, features);
    sum = net.readout_bias;
    multiply_add(net.readout_weight.data(), features, stacked.data(), T * features, sum);
    Vector<F>::Map(result + n * features, features) = sum;
  }
}

// ---------------------------------------------------------------- which frames a slide recomputes
// Bit tau: frame tau of the window. Windows of more than 64 frames are computed in full.
using FrameMask = uint64_t;
constexpr int kMaxMaskFrames = 64;
constexpr int kMaxBlocks = 16;   // flow_model.cpp's bound on stgcn_layers
constexpr int kMaxFrames = 256;  // flow_model.cpp's bound on the history

FrameMask all_frames(int T) { return T >= kMaxMaskFrames ? ~FrameMask{0} : (FrameMask{1} << T) - 1; }

// After a one-frame slide, block l's products change where its input did, and its output where
// the products of a frame or a neighbour did, and where the padding moved: off frame T-2 (it has a
// next frame now) and onto frame 0. With kernel 1 a frame's output is its own: only the new frame.
struct SlideMasks {
  FrameMask products[kMaxBlocks], out[kMaxBlocks];
};

SlideMasks slide_masks(int blocks, int T, int kernel) {
  SlideMasks m{};
  const FrameMask all = all_frames(T), padding = 1 | (T >= 2 ? FrameMask{1} << (T - 2) : 0);
  FrameMask input = FrameMask{1} << (T - 1);  // block 0 reads the history: only its new frame differs
  for (int l = 0; l < blocks; ++l) {
    m.products[l] = input;
    m.out[l] = kernel == 1 ? input : (input | input << 1 | input >> 1 | padding) & all;
    input = m.out[l];
  }
  return m;
}

bool has(FrameMask mask, int tau) { return tau < kMaxMaskFrames && (mask >> tau & 1); }

// ---------------------------------------------------------------- forward
template <int F>
BufferView forward_windows(const Stgcn& net, const Eigen::Ref<const Eigen::MatrixXf>& x, StgcnScratch& scratch,
                           StgcnCache& cache, const WindowChange* change) {
  const int features = net.outputs(), T = net.frames, blocks = int(net.blocks.size());
  const Eigen::Index N = net.blocks[0].gcn.nodes, windows = x.cols() / (N * T);
  const bool incremental = T <= kMaxMaskFrames && blocks <= kMaxBlocks;
  const SlideMasks masks = incremental ? slide_masks(blocks, T, net.kernel) : SlideMasks{};
  const bool neighbours = net.kernel == 3;
  BufferView result = view(scratch.result, features, N * windows);
  for (Eigen::Index b = 0; b < windows; ++b) {
    WindowChange how = change ? change[b] : WindowChange::New;
    if (how == WindowChange::Slid && !incremental) how = WindowChange::New;
    int& head = cache.head[size_t(b)];
    head = how == WindowChange::New ? 0 : how == WindowChange::Slid ? (head + 1) % T : head;
    Eigen::Index slot[kMaxFrames];  // frame tau's first column in the cache
    for (int tau = 0; tau < T; ++tau) slot[tau] = N * ((head + tau) % T + T * Eigen::Index(b));

    for (int l = 0; l < blocks && how != WindowChange::Same; ++l) {
      const StgcnBlock& block = net.blocks[size_t(l)];
      StgcnCache::Block& c = cache.blocks[size_t(l)];
      const bool all = how == WindowChange::New;
      for (int tau = 0; tau < T; ++tau) {
        if (!all && !has(masks.products[l], tau)) continue;
        const float* in = l == 0 ? x.data() + x.rows() * N * (tau + T * b)  // the history: frames in order
                                 : cache.blocks[size_t(l - 1)].out.data() + features * slot[tau];
        frame_products<F>(block, in, N, scratch.u, c, slot[tau]);
      }
      for (int tau = 0; tau < T; ++tau) {
        if (!all && !has(masks.out[l], tau)) continue;
        const float* previous = neighbours && tau > 0 ? c.to_next.data() + features * slot[tau - 1] : nullptr;
        const float* next = neighbours && tau + 1 < T ? c.to_previous.data() + features * slot[tau + 1] : nullptr;
        const Eigen::Index column = features * slot[tau];
        temporal_sum<F>(previous, c.own.data() + column, next, N, features, c.out.data() + column);
      }
    }

    const float* frame[kMaxFrames];
    for (int tau = 0; tau < T; ++tau) frame[tau] = cache.blocks.back().out.data() + features * slot[tau];
    readout<F>(net, frame, N, scratch.stacked, result.data() + features * N * b);
  }
  return result;
}

}  // namespace

BufferView forward(const Stgcn& net, const Eigen::Ref<const Eigen::MatrixXf>& x, StgcnScratch& scratch,
                   StgcnCache& cache, const std::vector<WindowChange>& change) {
  assert(!cache.blocks.empty() && x.cols() * net.outputs() <= cache.blocks[0].out.size());
  assert(x.rows() == net.blocks[0].gcn.inputs && x.outerStride() == x.rows());
  assert(change.empty() || change.size() * size_t(net.blocks[0].gcn.nodes * net.frames) == size_t(x.cols()));
  const WindowChange* flags = change.empty() ? nullptr : change.data();
  switch (net.outputs()) {  // shipped: F_p = 8 (per-step STMG), 16
    case 8:
      return forward_windows<8>(net, x, scratch, cache, flags);
    case 16:
      return forward_windows<16>(net, x, scratch, cache, flags);
    default:
      return forward_windows<Eigen::Dynamic>(net, x, scratch, cache, flags);
  }
}

}  // namespace flow
