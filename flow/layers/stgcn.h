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

}  // namespace flow
