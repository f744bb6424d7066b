// flow_model.cpp — building, running and measuring the flow (see flow_model.h).
//
// Contents:  variants · building · parameters · state and workspace · the conditioning network ·
//            forward / inverse
#include "flow/model/flow_model.h"

#include "flow/core/error.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>

namespace flow {

// ---------------------------------------------------------------- building
namespace {

// What feeds each step's LSTM its history part: the raw window, the step's own ST-GCN or the model's.
HistoryEncoder encoder_of(const FlowModel& model) { return history_encoder(model.variant, model.hyper); }

}  // namespace

FlowModel make_flow_model(Variant variant, const Hyperparameters& hyper) {
  validate(variant, hyper);
  FlowModel model;
  model.variant = variant;
  model.hyper = hyper;
  model.nodes = graph_nodes(variant);
  model.channels = node_channels(variant);
  if (variant != Variant::MG) model.partition = spatial_partition();
  const int parts = int(model.partition.size());
  const auto history_network = [&] {
    return make_stgcn(3, hyper.stgcn_channels, hyper.stgcn_layers, hyper.history, parts, kMarkers,
                      temporal_kernel(variant));
  };
  const HistoryEncoder encoder = history_encoder(variant, hyper);
  if (encoder == HistoryEncoder::Shared) model.encoder = history_network();
  if (hyper.predictor > 0) model.predictor = make_pose_predictor(hyper.history, hyper.predictor);

  for (int k = 0; k < hyper.flow_steps; ++k) {
    FlowStep step;
    step.actnorm = make_actnorm(kPoseDim);
    step.invconv = make_invconv(model.channels);
    step.coupling = make_coupling(model.nodes, model.channels, k);
    if (has_pose_sgcn(variant))
      step.cond.sgcn = make_sgcn(step.coupling.c1, hyper.sgcn_channels, hyper.sgcn_layers, parts, kMarkers);
    if (encoder == HistoryEncoder::PerStep) step.cond.stgcn = history_network();
    step.cond.lstm = make_lstm(input_layout(variant, hyper, k).total(), hyper.hidden);
    step.cond.out = make_linear(hyper.hidden, 2 * model.nodes * step.coupling.c2);
    model.flow_steps.push_back(std::move(step));
  }

  model.norm.pose_mean = Eigen::VectorXf::Zero(kPoseDim);
  model.norm.pose_std = Eigen::VectorXf::Ones(kPoseDim);
  model.norm.control_mean = Eigen::VectorXf::Zero(kControlDim);
  model.norm.control_std = Eigen::VectorXf::Ones(kControlDim);
  model.bone_lengths = Eigen::VectorXf::Zero(kBones);
  prepare(model);
  return model;
}

void prepare(FlowModel& model) {
  prepare(model.encoder, model.partition);
  prepare(model.predictor);
  for (FlowStep& step : model.flow_steps) {
    prepare(step.actnorm);
    prepare(step.invconv);
    prepare(step.cond.sgcn, model.partition);
    prepare(step.cond.stgcn, model.partition);
    prepare(step.cond.lstm);
    prepare(step.cond.out);
  }
}

void set_weight_format(FlowModel& model, WeightFormat format) {
  const WeightFormat dense = format == WeightFormat::I8 ? WeightFormat::F16 : format;
  for (FlowStep& step : model.flow_steps) {
    set_format(step.cond.lstm, format);
    set_format(step.cond.out, dense);
  }
  set_format(model.predictor.hidden, dense);  // like the output layers: it makes the affine directly
  set_format(model.predictor.out, dense);
}

WeightFormat weight_format(const FlowModel& model) {
  if (model.flow_steps.empty()) return WeightFormat::F32;
  const WeightFormat format = model.flow_steps.front().cond.lstm.format;
  for (const FlowStep& step : model.flow_steps)
    if (step.cond.lstm.format != format) return WeightFormat::F32;
  return format;
}

std::optional<WeightFormat> parse_weight_format(std::string_view name) {
  for (WeightFormat f : {WeightFormat::F32, WeightFormat::F16, WeightFormat::I8})
    if (name == weight_format_name(f)) return f;
  return std::nullopt;
}

// ---------------------------------------------------------------- parameters
Parameters list_parameters(FlowModel& model) {
  Parameters out;
  if (!model.encoder.blocks.empty()) list_parameters(model.encoder, "encoder", out);
  if (model.hyper.predictor > 0) list_parameters(model.predictor, "predictor", out);
  for (size_t k = 0; k < model.flow_steps.size(); ++k) {
    FlowStep& step = model.flow_steps[k];
    const std::string prefix = "steps." + std::to_string(k);
    list_parameters(step.actnorm, prefix + ".actnorm", out);
    list_parameters(step.invconv, prefix + ".invconv", out);
    list_parameters(step.cond.sgcn, prefix + ".cond.sgcn", out);
    if (!step.cond.stgcn.blocks.empty()) list_parameters(step.cond.stgcn, prefix + ".cond.stgcn", out);
    list_parameters(step.cond.lstm, prefix + ".cond.lstm", out);
    list_parameters(step.cond.out, prefix + ".cond.out", out);
  }
  return out;
}

int64_t parameter_count(const FlowModel& model) {
  int64_t n = 0;
  for (const ParameterView& p : list_parameters(const_cast<FlowModel&>(model))) n += p.size();  // read only
  return n;
}

namespace {

int64_t float_count(const Stgcn& net) {
  int64_t floats = net.readout_weight.size() + net.readout_bias.size();
  for (const StgcnBlock& b : net.blocks)
    floats += b.gcn.weight.size() + b.gcn.bias.size() + 2 * b.gcn.edges.size() + b.tcn_weight.size() +
              b.tcn_bias.size() + b.residual.weight.size() + b.residual.bias.size();
  return floats;
}

}  // namespace

int64_t frame_weight_bytes(const FlowModel& model) {
  // halves: the LSTM and output matrices in 2-byte units; bytes: int8 ones
  int64_t floats = float_count(model.encoder), halves = 0, bytes = 0;
  for (const Linear* l : {&model.predictor.hidden, &model.predictor.out}) {
    floats += l->bias.size();
    halves += l->weight.size() * (l->packed.empty() ? 2 : 1);
  }
  for (const FlowStep& step : model.flow_steps) {
    floats += 2 * step.actnorm.bias.size() + step.invconv.W.size();
    for (const GConv& g : step.cond.sgcn.layers) floats += g.weight.size() + g.bias.size() + 2 * g.edges.size();
    floats += float_count(step.cond.stgcn);
    floats += step.cond.lstm.bias.size() + step.cond.out.bias.size();
    const Lstm& lstm = step.cond.lstm;
    if (!lstm.packed8.empty())
      bytes += lstm.weight.size() + int64_t(lstm.packed8.scales.size() * sizeof(float));
    else
      halves += lstm.weight.size() * (lstm.packed.empty() ? 2 : 1);
    halves += step.cond.out.weight.size() * (step.cond.out.packed.empty() ? 2 : 1);
  }
  return floats * int64_t(sizeof(float)) + halves * 2 + bytes;
}

// ---------------------------------------------------------------- state and workspace
FlowState make_flow_state(const FlowModel& model, int batch) {
  FlowState state;
  for (const FlowStep& step : model.flow_steps) state.lstm.push_back(make_lstm_state(step.cond.lstm, batch));
  if (encoder_of(model) != HistoryEncoder::Raw) {
    HistoryWindows& w = state.windows;
    if (encoder_of(model) == HistoryEncoder::Shared)
      w.caches.push_back(make_stgcn_cache(model.encoder, batch));
    else
      for (const FlowStep& step : model.flow_steps) w.caches.push_back(make_stgcn_cache(step.cond.stgcn, batch));
    w.last = Eigen::MatrixXf::Zero(model.history_rows(), batch);
    w.seen.assign(size_t(batch), 0);
    w.change.assign(size_t(batch), WindowChange::New);
  }
  return state;
}

void reset(FlowState& state) {
  for (LstmState& s : state.lstm) reset(s);
  std::fill(state.windows.seen.begin(), state.windows.seen.end(), uint8_t{0});
}

FlowWorkspace make_flow_workspace(const FlowModel& model, int max_batch) {
  assert(max_batch >= 1);
  FlowWorkspace work;
  work.max_batch = max_batch;
  Eigen::Index lstm_input = 0, gates = 0, coupling = 0;
  for (const FlowStep& step : model.flow_steps) {
    lstm_input = std::max<Eigen::Index>(lstm_input, step.cond.lstm.weight.cols());
    gates = std::max<Eigen::Index>(gates, step.cond.lstm.weight.rows());
    coupling = std::max<Eigen::Index>(coupling, step.cond.out.weight.rows());
  }
  work.x = work.rotated = work.pass_through = Buffer::Zero(kPoseDim * max_batch);
  work.logdet = Buffer::Zero(max_batch);
  work.lstm_input = Buffer::Zero(lstm_input * max_batch);
  work.gates = Buffer::Zero(gates * max_batch);
  work.coupling = Buffer::Zero(coupling * max_batch);
  for (const FlowStep& step : model.flow_steps) {  // steps differ in their split, so take the largest
    SgcnScratch sgcn = make_sgcn_scratch(step.cond.sgcn, max_batch);
    if (sgcn.ping.size() > work.sgcn.ping.size()) work.sgcn = sgcn;
  }
  const Stgcn& history_net =
      model.flow_steps.empty() || !model.encoder.blocks.empty() ? model.encoder : model.flow_steps[0].cond.stgcn;
  work.stgcn = make_stgcn_scratch(history_net, max_batch);
  const bool predictor = model.hyper.predictor > 0;
  work.carried = work.mean = work.log_scale = Buffer::Zero(predictor ? kPoseDim * max_batch : 0);
  if (predictor) work.predictor = make_predictor_scratch(model.predictor, max_batch);
  work.encoded = Buffer::Zero(model.encoder.blocks.empty() ? 0 : kMarkers * model.encoder.outputs() * max_batch);
  return work;
}

// ---------------------------------------------------------------- the conditioning network
namespace {

// The history as 3 x (N T B) node features, the layout the graph networks read.
ConstBufferView history_nodes(const FlowModel& model, ConstMatrixRef history) {
  return ConstBufferView(history.data(), 3, kMarkers * model.history() * history.cols());
}

// The shared encoder's output for this call's windows, once per frame: (N F_p) x B in work.encoded.
void encode_history(const FlowModel& model, ConstMatrixRef history, FlowState& state, FlowWorkspace& work) {
  if (encoder_of(model) != HistoryEncoder::Shared) return;
  const BufferView p =
      forward(model.encoder, history_nodes(model, history), work.stgcn, state.windows.caches[0], state.windows.change);
  const Eigen::Index rows = kMarkers * model.encoder.outputs(), B = history.cols();
  view(work.encoded, rows, B) = ConstBufferView(p.data(), rows, B);
}

// h = [raw_s; b] ((2 N c2) x B) of one step, from its pass-through part; advances the step's LSTM.
BufferView condition(const FlowModel& model, size_t step_index, const BufferView& pass_through, ConstMatrixRef history,
                     ConstMatrixRef controls, FlowState& state, FlowWorkspace& work) {
  const FlowStep& step = model.flow_steps[step_index];
  LstmState& lstm = state.lstm[step_index];
  const Eigen::Index B = pass_through.cols();
  const InputLayout layout = input_layout(model.variant, model.hyper, int(step_index));
  const Conditioner& cond = step.cond;
  BufferView input = view(work.lstm_input, cond.lstm.weight.cols(), B);

  if (has_pose_sgcn(model.variant)) {  // (c1, N B) node features -> F_g x (N B) = (N F_g) x B
    const ConstBufferView nodes(pass_through.data(), step.coupling.c1, model.nodes * B);
    const BufferView g = forward(cond.sgcn, nodes, work.sgcn);
    input.topRows(layout.pass_through) = ConstBufferView(g.data(), layout.pass_through, B);
  } else {
    input.topRows(layout.pass_through) = pass_through;
  }

  auto history_part = input.middleRows(layout.pass_through, layout.history);
  switch (encoder_of(model)) {
    case HistoryEncoder::Raw:
      history_part = history;
      break;
    case HistoryEncoder::Shared:
      history_part = view(work.encoded, layout.history, B);
      break;
    case HistoryEncoder::PerStep: {
      const BufferView p = forward(cond.stgcn, history_nodes(model, history), work.stgcn,
                                   state.windows.caches[step_index], state.windows.change);
      history_part = ConstBufferView(p.data(), layout.history, B);
    }
  }
  input.middleRows(layout.pass_through + layout.history, layout.controls) = controls;

  forward(cond.lstm, input, view(work.gates, cond.lstm.weight.rows(), B), lstm);
  BufferView h = view(work.coupling, cond.out.weight.rows(), B);
  forward(cond.out, lstm.h, h);
  return h;
}

void check_shapes(const FlowModel& model, ConstMatrixRef in, ConstMatrixRef history, ConstMatrixRef controls,
                  const FlowState& state, const FlowWorkspace& work) {
  (void)model, (void)in, (void)history, (void)controls, (void)state, (void)work;
  assert(in.rows() == kPoseDim && in.cols() <= work.max_batch && in.cols() == state.batch());
  assert(history.rows() == model.history_rows() && history.cols() == in.cols());
  assert(history.outerStride() == history.rows());  // the ST-GCN reads it as one node-feature block
  assert(controls.rows() == model.control_rows() && controls.cols() == in.cols());
}

// Graph histories: how each column's window relates to the one it saw last (HistoryWindows::change),
// then remembers it. A generated frame enters at the end: the last T-1 frames of the old window are the
// first T-1 of the new one, compared exactly.
void note_history(const FlowModel& model, ConstMatrixRef history, HistoryWindows& windows) {
  if (encoder_of(model) == HistoryEncoder::Raw) return;
  const size_t rows = size_t(history.rows()), frame = kPoseDim;
  for (Eigen::Index b = 0; b < history.cols(); ++b) {
    const float* now = history.col(b).data();
    float* last = windows.last.col(b).data();
    WindowChange& change = windows.change[size_t(b)];
    change = WindowChange::New;
    if (windows.seen[size_t(b)]) {
      if (std::memcmp(now, last, rows * sizeof(float)) == 0)
        change = WindowChange::Same;
      else if (std::memcmp(now, last + frame, (rows - frame) * sizeof(float)) == 0)
        change = WindowChange::Slid;
    }
    if (change != WindowChange::Same) std::memcpy(last, now, rows * sizeof(float));
    windows.seen[size_t(b)] = 1;
  }
}

// What every step reads of this call's history, once per call: how each window moved, and the
// shared encoder's output.
void read_history(const FlowModel& model, ConstMatrixRef history, FlowState& state, FlowWorkspace& work) {
  note_history(model, history, state.windows);
  encode_history(model, history, state, work);
}

// The predictor's mean and log-scale of the columns into work.mean / work.log_scale; false without one.
bool predict_of(const FlowModel& model, ConstMatrixRef history, ConstMatrixRef controls, FlowWorkspace& work) {
  if (model.hyper.predictor == 0) return false;
  const Eigen::Index B = history.cols();
  BufferView carried = view(work.carried, kPoseDim, B);
  carried_pose(model, history, controls, carried);
  predict(model.predictor, history, controls, carried, work.predictor, view(work.mean, kPoseDim, B),
          view(work.log_scale, kPoseDim, B));
  return true;
}

// log N(z; 0, I) per column plus the accumulated log-determinant.
void gaussian_log_likelihood(ConstMatrixRef z, const Eigen::Ref<const Eigen::VectorXf>& logdet,
                             Eigen::Ref<Eigen::VectorXf> out) {
  const float log_2pi = 1.8378770664093453f;
  out = (-0.5f * z.colwise().squaredNorm()).transpose() + logdet;
  out.array() -= 0.5f * float(z.rows()) * log_2pi;
}

}  // namespace

// ---------------------------------------------------------------- the carried pose
void carried_pose(const FlowModel& model, ConstMatrixRef history, ConstMatrixRef controls,
                  Eigen::Ref<Eigen::MatrixXf> out) {
  const Normalization& norm = model.norm;
  const Eigen::Index last = model.history_rows() - kPoseDim, c_t = model.control_rows() - kControlDim;
  for (Eigen::Index b = 0; b < history.cols(); ++b) {
    const Eigen::Vector3f c =
        controls.col(b).segment<3>(c_t).cwiseProduct(norm.control_std.head<3>()) + norm.control_mean.head<3>();
    const float cos_turn = std::cos(c[2]), sin_turn = std::sin(c[2]);
    for (int j = 0; j < kMarkers; ++j) {
      const Eigen::Vector3f mean = norm.pose_mean.segment<3>(3 * j), std = norm.pose_std.segment<3>(3 * j);
      const Eigen::Vector3f p = history.col(b).segment<3>(last + 3 * j).cwiseProduct(std) + mean;
      if (p.squaredNorm() < kMissingMarkerEpsilon) {  // missing there: nothing to carry
        out.col(b).segment<3>(3 * j).setZero();
        continue;
      }
      const Eigen::Vector3f moved = p - Eigen::Vector3f(c[1], 0.0f, c[0]);  // the root's step: sideways, forward
      const Eigen::Vector3f carried(cos_turn * moved.x() - sin_turn * moved.z(), moved.y(),
                                    sin_turn * moved.x() + cos_turn * moved.z());  // R_y(-turn)
      out.col(b).segment<3>(3 * j) = (carried - mean).cwiseQuotient(std);
    }
  }
}

// ---------------------------------------------------------------- forward / inverse
void forward(const FlowModel& model, ConstMatrixRef x, ConstMatrixRef history, ConstMatrixRef controls,
             FlowState& state, FlowWorkspace& work, Eigen::Ref<Eigen::MatrixXf> z,
             Eigen::Ref<Eigen::VectorXf> log_likelihood) {
  check_shapes(model, x, history, controls, state, work);
  read_history(model, history, state, work);
  const Eigen::Index B = x.cols(), C = model.channels, NB = model.nodes * B;
  BufferView y = view(work.x, kPoseDim, B), rotated = view(work.rotated, C, NB);
  BufferView channels(y.data(), C, NB);
  auto logdet = work.logdet.head(B);
  y = x;
  logdet.setZero();
  if (predict_of(model, history, controls, work)) {
    const BufferView log_scale = view(work.log_scale, kPoseDim, B);
    y = (y - view(work.mean, kPoseDim, B)).cwiseProduct((-log_scale).array().exp().matrix());
    logdet -= log_scale.colwise().sum().transpose();
  }
  for (size_t k = 0; k < model.flow_steps.size(); ++k) {
    const FlowStep& step = model.flow_steps[k];
    forward(step.actnorm, y);
    forward(step.invconv, channels, rotated);
    channels = rotated;
    BufferView pass = view(work.pass_through, model.nodes * step.coupling.c1, B);
    pass_through_part(step.coupling, y, pass);
    const BufferView h = condition(model, k, pass, history, controls, state, work);
    forward(step.coupling, h, y, logdet);
    logdet.array() += step.actnorm.logdet + float(model.nodes) * step.invconv.logdet_per_node;
  }
  z = y;
  gaussian_log_likelihood(y, logdet, log_likelihood);
}

void inverse(const FlowModel& model, ConstMatrixRef z, ConstMatrixRef history, ConstMatrixRef controls,
             FlowState& state, FlowWorkspace& work, Eigen::Ref<Eigen::MatrixXf> x,
             Eigen::Ref<Eigen::VectorXf> log_likelihood) {
  check_shapes(model, z, history, controls, state, work);
  read_history(model, history, state, work);
  const Eigen::Index B = z.cols(), C = model.channels, NB = model.nodes * B;
  BufferView y = view(work.x, kPoseDim, B), rotated = view(work.rotated, C, NB);
  BufferView channels(y.data(), C, NB);
  auto logdet = work.logdet.head(B);
  y = z;
  logdet.setZero();
  for (size_t k = model.flow_steps.size(); k-- > 0;) {
    const FlowStep& step = model.flow_steps[k];
    BufferView pass = view(work.pass_through, model.nodes * step.coupling.c1, B);
    pass_through_part(step.coupling, y, pass);
    const BufferView h = condition(model, k, pass, history, controls, state, work);
    inverse(step.coupling, h, y, logdet);
    inverse(step.invconv, channels, rotated);
    channels = rotated;
    inverse(step.actnorm, y);
    logdet.array() += step.actnorm.logdet + float(model.nodes) * step.invconv.logdet_per_node;
  }
  if (predict_of(model, history, controls, work)) {
    const BufferView log_scale = view(work.log_scale, kPoseDim, B);
    y = y.cwiseProduct(log_scale.array().exp().matrix()) + view(work.mean, kPoseDim, B);
    logdet -= log_scale.colwise().sum().transpose();
  }
  x = y;
  gaussian_log_likelihood(z, logdet, log_likelihood);
}

}  // namespace flow
