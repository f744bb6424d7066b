// linear.h — a fully connected layer, y = W x + b (torch.nn.Linear: weight [out, in], bias [out]).
// A half layer's weights are float16 values; a single column then reads their packed float16 copy.
#pragma once
#include "flow/layers/half_matrix.h"
#include "flow/layers/parameter.h"

#include <Eigen/Core>

namespace flow {

struct Linear {
  Eigen::MatrixXf weight;  // [out, in]
  Eigen::VectorXf bias;    // [out]
  bool half = false;       // weight holds float16 values (prepare() rounds it so)
  HalfMatrix packed;       // weight as float16, derived by prepare() for a half layer
};

Linear make_linear(int inputs, int outputs);  // zeros
void prepare(Linear& layer);  // for a half layer, rounds weight to float16 and packs it
void list_parameters(Linear& layer, const std::string& prefix, Parameters& out);

// x: in x B, y: out x B.
void forward(const Linear& layer, const Eigen::Ref<const Eigen::MatrixXf>& x, Eigen::Ref<Eigen::MatrixXf> y);

}  // namespace flow
