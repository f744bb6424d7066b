#include "trainer/sgcn.h"

#include "flow/motion/skeleton.h"

namespace flow::train {

SgcnImpl::SgcnImpl(int64_t in_channels_, int64_t channels_, int64_t count)
    : in_channels(in_channels_), channels(channels_) {
  for (int64_t l = 0; l < count; ++l)
    layers.push_back(register_module(std::to_string(l), GConv(l == 0 ? in_channels : channels, channels)));
}

torch::Tensor SgcnImpl::forward(const torch::Tensor& x_b1) {
  const int64_t rows = x_b1.size(0);
  auto x = x_b1.view({rows, kMarkers, in_channels});
  for (auto& layer : layers) x = torch::relu(layer->forward(x));
  return x.reshape({rows, kMarkers * channels});
}

}  // namespace flow::train
