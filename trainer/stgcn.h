// stgcn.h — the history's graph network (docs/model.md, "History encoder"): L_p blocks of spatial
// gconv + ReLU, temporal convolution (kernel 3, zero padding 1, per node; SMG: kernel 1), residual, ReLU;
// then a readout convolution with kernel T_h that collapses time. Every frame of a window (M rows) is
// processed in one call.
// Names: "stgcn.{l}.gcn.*", "stgcn.{l}.tcn.*", "stgcn.{l}.res.*" (only when C_in != F_p),
// "stgcn.readout.*".
#pragma once
#include "trainer/gconv.h"

namespace flow::train {

struct StgcnBlockImpl : torch::nn::Module {
  StgcnBlockImpl(int64_t in_channels, int64_t channels, int64_t kernel);
  // x (M, T_h, N, C_in) -> (M, T_h, N, F_p).
  torch::Tensor forward(const torch::Tensor& x);

  int64_t in_channels, channels, kernel;
  GConv gcn{nullptr};
  torch::nn::Conv1d tcn{nullptr};
  torch::nn::Linear res{nullptr};  // null when C_in == F_p (identity residual)
};
TORCH_MODULE(StgcnBlock);

struct StgcnImpl : torch::nn::Module {
  StgcnImpl(int64_t history, int64_t channels, int64_t layers, int64_t kernel);
  // history (M, T_h, 63), frame-major, marker-major -> p (M, N*F_p) node-major.
  torch::Tensor forward(const torch::Tensor& history);

  int64_t history, channels;
  std::vector<StgcnBlock> blocks;
  torch::nn::Conv1d readout{nullptr};
};
TORCH_MODULE(Stgcn);

}  // namespace flow::train
