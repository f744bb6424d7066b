// linear.h — a fully connected layer, y = W x + b (torch.nn.Linear: weight [out, in], bias [out]).
// A float16 layer's weights are float16 values (set_format); a single column then reads their packed
// copy, and batches the float32 matrix of the same values. (Int8 is the LSTM's alone: flow_model.h.)
#pragma once
#include "flow/model/layers/half_matrix.h"
#include "flow/model/layers/parameter.h"

#include <Eigen/Core>

namespace flow {

struct Linear {
  Eigen::MatrixXf weight;                   // [out, in]
  Eigen::VectorXf bias;                     // [out]
  WeightFormat format = WeightFormat::F32;  // F32 or F16: the values weight holds
  HalfMatrix packed;                        // float16: weight packed, derived by prepare()
};

Linear make_linear(int inputs, int outputs);          // zeros
void prepare(Linear& layer);                          // for a float16 layer, rounds weight to float16 and packs it
void set_format(Linear& layer, WeightFormat format);  // F32 or F16; back to F32 keeps the rounded values
void list_parameters(Linear& layer, const std::string& prefix, Parameters& out);

// y = W x, no bias: one column reads the packed float16 copy when the layer has one.
void multiply(const Linear& layer, const Eigen::Ref<const Eigen::MatrixXf>& x, Eigen::Ref<Eigen::MatrixXf> y);
// x: in x B, y: out x B.
void forward(const Linear& layer, const Eigen::Ref<const Eigen::MatrixXf>& x, Eigen::Ref<Eigen::MatrixXf> y);

}  // namespace flow
