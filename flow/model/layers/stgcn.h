// stgcn.h — the graph network over the history window (docs/model.md, "History encoder"): L_p blocks
// of graph convolution + ReLU, temporal convolution (kernel 3, zero padding 1, per node; kernel 1 for
// SMG: no mixing across frames), residual and ReLU; then a readout convolution over all T_h frames,
// giving F_p x 21.
//
// Sliding windows. Generation moves each window on by one frame per call, so the network keeps
// what a frame contributes wherever it sits: the temporal kernel's products with its graph
// convolution u, [W_0 u; W_1 u + bias + residual; W_2 u] (what it sends to the next frame, keeps,
// and sends to the previous). A block's output at frame tau is then ReLU of three stored vectors
// added, the missing neighbour at either end being the zero padding. The cache holds these per
// frame in a ring of T_h slots per window, so a slide moves nothing: it computes the products of
// the frames whose input changed (block 0: the new frame; block 1 at T_h = 10: 3 of 10, the
// padding having moved in block 0's output) and re-adds the sums around them; only the readout,
// whose weights depend on the frame's position, runs over the whole window. A new window runs
// every frame through the same code, so both give the same bits.
//
// Layout: a batch of B windows of T frames is C x (N * T * B), column n + N * (slot + T * b), as
// the flattened history (frame-major, node-major) is with slot = frame: the input needs no reshuffle.
#pragma once
#include "flow/model/layers/gconv.h"
#include "flow/model/layers/linear.h"
#include "flow/model/layers/scratch.h"

#include <cstdint>
#include <vector>

namespace flow {

struct StgcnBlock {
  GConv gcn;
  Eigen::MatrixXf tcn_weight;         // kernel 3: 3F x F, [W_0; W_1; W_2], W_d multiplies frame tau + d - 1;
                                      // kernel 1: F x F, multiplies frame tau
  Eigen::VectorXf tcn_bias;           // F
  bool has_residual_weights = false;  // a projection when C_in != F, else the identity
  Linear residual;
};

struct Stgcn {
  int frames = 0;  // T_h
  int kernel = 3;  // the temporal convolution's: 3 (STMG) or 1 (SMG)
  std::vector<StgcnBlock> blocks;
  Eigen::MatrixXf readout_weight;  // F x (T * F): column block tau multiplies frame tau
  Eigen::VectorXf readout_bias;    // F
  int outputs() const { return int(readout_bias.size()); }
};

Stgcn make_stgcn(int inputs, int channels, int blocks, int frames, int parts, int nodes, int kernel = 3);
void prepare(Stgcn& net, const Partition& partition);
void list_parameters(Stgcn& net, const std::string& prefix, Parameters& out);

struct StgcnScratch {
  Buffer u;        // one frame's graph convolution: F x N
  Buffer stacked;  // one node's T frames for the readout: T F
  Buffer result;   // the readout: F x (N * B)
};
StgcnScratch make_stgcn_scratch(const Stgcn& net, int max_batch);

struct StgcnCache {
  struct Block {                       // each F x (N * T * B), window b's slot s at columns N (s + T b)
    Buffer to_next, own, to_previous;  // the products W_0 u; W_1 u + bias + residual; W_2 u (kernel 1: own)
    Buffer out;                        // the block's output
  };
  std::vector<Block> blocks;
  std::vector<int> head;  // per window: the slot holding its frame 0
};
StgcnCache make_stgcn_cache(const Stgcn& net, int batch);

// How each window relates to the one its column had in the last call: New (computed in full), Slid
// (the last window shifted by one frame, one new frame at the end) or Same (only the readout reruns).
enum class WindowChange : uint8_t { New, Slid, Same };

// x: C_in x (N * T * B), contiguous -> returns a view of F x (N * B) inside the scratch (node-major
// per column). `change` has one entry per window; empty means every window is new.
BufferView forward(const Stgcn& net, const Eigen::Ref<const Eigen::MatrixXf>& x, StgcnScratch& scratch,
                   StgcnCache& cache, const std::vector<WindowChange>& change);

}  // namespace flow
