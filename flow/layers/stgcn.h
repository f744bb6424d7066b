// stgcn.h — the spatio-temporal graph network of STMG over the history window (docs/model.md,
// "STGCN"): L_p blocks of graph convolution + ReLU, temporal convolution (kernel 3, zero padding 1,
// per node), residual and ReLU; then a readout convolution over all T_h frames, giving F_p x 21.
//
// Layout: a batch of B windows of T frames is C x (N * T * B), column n + N * (tau + T * b): exactly
// the memory of the flattened history (frame-major, node-major), so the input needs no reshuffle.
// Each stage (graph convolution; temporal convolution + residual + ReLU; readout) is one pass over
// the columns with compile-time channel counts, writing every output column once: no GEMM set-up,
// no im2col or stacked copies, and the same code at B = 1 and batched.
#pragma once
#include "flow/layers/gconv.h"
#include "flow/layers/linear.h"
#include "flow/layers/scratch.h"

#include <cstdint>
#include <vector>

namespace flow {

struct StgcnBlock {
  GConv gcn;
  Eigen::MatrixXf tcn_weight;  // F x 3F: [W_0 W_1 W_2], W_d multiplies frame tau + d - 1
  Eigen::VectorXf tcn_bias;    // F
  bool has_residual_weights = false;  // a projection when C_in != F, else the identity
  Linear residual;
};

struct Stgcn {
  int frames = 0;  // T_h
  std::vector<StgcnBlock> blocks;
  Eigen::MatrixXf readout_weight;  // F x (T * F): column block tau multiplies frame tau
  Eigen::VectorXf readout_bias;    // F
  int outputs() const { return int(readout_bias.size()); }
};

struct StgcnScratch {
  Buffer gcn, ping, pong;  // the graph convolution's output, the blocks' outputs alternately
};

Stgcn make_stgcn(int inputs, int channels, int blocks, int frames, int parts, int nodes);
void prepare(Stgcn& net, const Partition& partition);
void list_parameters(Stgcn& net, const std::string& prefix, Parameters& out);
StgcnScratch make_stgcn_scratch(const Stgcn& net, int max_batch);

// x: C_in x (N * T * B) -> returns a view of F x (N * B) inside the scratch (node-major per column).
BufferView forward(const Stgcn& net, const Eigen::Ref<const Eigen::MatrixXf>& x, StgcnScratch& scratch);

// Sliding windows. Generation moves each window on by one frame per call, and a frame's graph
// convolution and its temporal convolution away from the window's ends do not change when it does.
// The cache keeps every block's results of the last call, per window; for a window marked `slid`
// (the last call's window of that column shifted by one frame, one new frame at the end) only the
// frames whose inputs changed are recomputed: the new frame, and the ends where the zero padding
// moved (at T_h = 10: graph convolutions 1 + 3 of 20 frames, temporal 3 + 5 of 20). Other windows
// are computed in full; a window marked `same` (exactly the last call's) reuses every block and
// reruns only the readout. Either way the result is exactly the stateless forward's.
struct StgcnCache {
  std::vector<Buffer> gcn, out;  // per block: F x (N * T * B), the layout of the scratch
};
StgcnCache make_stgcn_cache(const Stgcn& net, int batch);
enum class WindowChange : uint8_t { New, Slid, Same };
BufferView forward(const Stgcn& net, const Eigen::Ref<const Eigen::MatrixXf>& x, StgcnScratch& scratch,
                   StgcnCache& cache, const std::vector<WindowChange>& change);

}  // namespace flow
