// linear.h — a fully connected layer, y = W x + b (torch.nn.Linear: weight [out, in], bias [out]).
#pragma once
#include "flow/layers/parameter.h"

#include <Eigen/Core>

namespace flow {

struct Linear {
  Eigen::MatrixXf weight;  // [out, in]
  Eigen::VectorXf bias;    // [out]
};

Linear make_linear(int inputs, int outputs);  // zeros
void list_parameters(Linear& layer, const std::string& prefix, Parameters& out);

// x: in x B, y: out x B.
void forward(const Linear& layer, const Eigen::Ref<const Eigen::MatrixXf>& x, Eigen::Ref<Eigen::MatrixXf> y);

}  // namespace flow
