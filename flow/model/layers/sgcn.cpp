#include "flow/model/layers/sgcn.h"

#include <algorithm>

namespace flow {

Sgcn make_sgcn(int inputs, int channels, int layers, int parts, int nodes) {
  Sgcn net;
  for (int l = 0; l < layers; ++l) net.layers.push_back(make_gconv(l == 0 ? inputs : channels, channels, parts, nodes));
  return net;
}

void prepare(Sgcn& net, const Partition& partition) {
  for (GConv& layer : net.layers) prepare(layer, partition);
}

void list_parameters(Sgcn& net, const std::string& prefix, Parameters& out) {
  for (size_t l = 0; l < net.layers.size(); ++l) list_parameters(net.layers[l], prefix + "." + std::to_string(l), out);
}

SgcnScratch make_sgcn_scratch(const Sgcn& net, int max_frames) {
  Eigen::Index features = 0;
  for (const GConv& layer : net.layers) features = std::max<Eigen::Index>(features, layer.outputs);
  const Eigen::Index columns = Eigen::Index(max_frames) * (net.layers.empty() ? 0 : net.layers[0].nodes);
  return {Buffer::Zero(features * columns), Buffer::Zero(features * columns)};
}

BufferView forward(const Sgcn& net, const Eigen::Ref<const Eigen::MatrixXf>& x, SgcnScratch& scratch) {
  const Eigen::Index columns = x.cols();
  Buffer* buffers[2] = {&scratch.ping, &scratch.pong};  // layer l writes buffers[l % 2]
  for (size_t l = 0; l < net.layers.size(); ++l) {
    const GConv& layer = net.layers[l];
    BufferView y = view(*buffers[l % 2], layer.outputs, columns);
    if (l == 0)
      forward(layer, x, y, Activation::Relu);
    else
      forward(layer, view(*buffers[(l - 1) % 2], layer.inputs, columns), y, Activation::Relu);
  }
  return view(*buffers[(net.layers.size() + 1) % 2], net.outputs(), columns);
}

}  // namespace flow
