// sgcn.h — the spatial graph network of SMG/STMG: L_g graph convolutions (c1 -> F_g -> ... -> F_g),
// each followed by ReLU, over one frame's node features (docs/model.md, "SGCN").
#pragma once
#include "flow/model/layers/gconv.h"
#include "flow/model/layers/scratch.h"

#include <vector>

namespace flow {

struct Sgcn {
  std::vector<GConv> layers;
  int outputs() const { return layers.empty() ? 0 : layers.back().outputs; }
};

struct SgcnScratch {
  Buffer ping, pong;  // layer outputs, alternately
};

Sgcn make_sgcn(int inputs, int channels, int layers, int parts, int nodes);
void prepare(Sgcn& net, const Partition& partition);
void list_parameters(Sgcn& net, const std::string& prefix, Parameters& out);
SgcnScratch make_sgcn_scratch(const Sgcn& net, int max_frames);

// x: C_in x (N * frames) -> returns a view of F_g x (N * frames) inside the scratch.
BufferView forward(const Sgcn& net, const Eigen::Ref<const Eigen::MatrixXf>& x, SgcnScratch& scratch);

}  // namespace flow
