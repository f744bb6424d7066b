// scratch.h — preallocated work buffers, viewed at the size of the current batch. Workspaces are
// sized once for a maximum batch, so the per-frame path never touches the heap.
#pragma once
#include <Eigen/Core>

#include <cassert>

namespace flow {

using Buffer = Eigen::VectorXf;
using BufferView = Eigen::Map<Eigen::MatrixXf>;
using ConstBufferView = Eigen::Map<const Eigen::MatrixXf>;

inline BufferView view(Buffer& buffer, Eigen::Index rows, Eigen::Index cols) {
  assert(rows * cols <= buffer.size());
  return BufferView(buffer.data(), rows, cols);
}

}  // namespace flow
