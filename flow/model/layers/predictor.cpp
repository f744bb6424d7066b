#include "flow/model/layers/predictor.h"

#include "flow/model/contract.h"
#include "flow/motion/skeleton.h"

#include <cassert>

namespace flow {

PosePredictor make_pose_predictor(int history, int width) {
  const int inputs = predictor_inputs(history);
  return {make_linear(inputs, width), make_linear(width + inputs, kPredictorOutputs)};
}

void prepare(PosePredictor& predictor) {
  prepare(predictor.hidden);
  prepare(predictor.out);
}

void list_parameters(PosePredictor& predictor, const std::string& prefix, Parameters& out) {
  list_parameters(predictor.hidden, prefix + ".hidden", out);
  list_parameters(predictor.out, prefix + ".out", out);
}

PredictorScratch make_predictor_scratch(const PosePredictor& predictor, int max_batch) {
  return {Buffer::Zero(Eigen::Index(predictor.width() + predictor.inputs()) * max_batch),
          Buffer::Zero(Eigen::Index(kPredictorOutputs) * max_batch)};
}

void predict(const PosePredictor& predictor, const Eigen::Ref<const Eigen::MatrixXf>& history,
             const Eigen::Ref<const Eigen::MatrixXf>& controls, const Eigen::Ref<const Eigen::MatrixXf>& carried,
             PredictorScratch& scratch, Eigen::Ref<Eigen::MatrixXf> mean, Eigen::Ref<Eigen::MatrixXf> log_scale) {
  const Eigen::Index B = carried.cols(), width = predictor.width(), inputs = predictor.inputs();
  assert(history.rows() + controls.rows() + carried.rows() == inputs);
  BufferView stacked = view(scratch.stacked, width + inputs, B);
  auto e = stacked.bottomRows(inputs);
  e.topRows(history.rows()) = history;
  e.middleRows(history.rows(), controls.rows()) = controls;
  e.bottomRows(kPoseDim) = carried;
  forward(predictor.hidden, e, stacked.topRows(width));
  stacked.topRows(width) = stacked.topRows(width).cwiseMax(0.0f);
  BufferView h = view(scratch.out, kPredictorOutputs, B);
  forward(predictor.out, stacked, h);
  mean = h.topRows(kPoseDim).cwiseProduct(carried) + h.middleRows(kPoseDim, kPoseDim);
  log_scale = kPredictorMaxLogScale * (h.bottomRows(kPoseDim) / kPredictorMaxLogScale).array().tanh().matrix();
}

}  // namespace flow
