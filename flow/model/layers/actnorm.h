// actnorm.h — Glow's activation normalization: y = (x + bias) * exp(logs), per feature.
#pragma once
#include "flow/model/layers/parameter.h"

#include <Eigen/Core>

namespace flow {

struct ActNorm {
  Eigen::VectorXf bias, logs;  // [D]
  Eigen::VectorXf scale;       // exp(logs), derived by prepare()
  float logdet = 0;            // sum(logs), derived: the same for every column
};

ActNorm make_actnorm(int features);
void prepare(ActNorm& layer);
void list_parameters(ActNorm& layer, const std::string& prefix, Parameters& out);

// In place on a D x B batch.
void forward(const ActNorm& layer, Eigen::Ref<Eigen::MatrixXf> x);
void inverse(const ActNorm& layer, Eigen::Ref<Eigen::MatrixXf> y);

}  // namespace flow
