// limits.h — the largest inputs flowstep accepts, stated once; every reader enforces them.
//
// A hostile or corrupted file must fail fast with a one-line error, never inflate until the
// allocator gives up or the disk fills: sizes are checked against these limits (and against the
// bytes actually present) before anything is allocated. Each is an order of magnitude or more above
// anything real (the Bandai clips are under 2 minutes at 30 fps; the bundled models are 4 MB).
#pragma once
#include <cstdint>

namespace flow::limits {

// Clips: 10 hours at 240 fps, before and after resampling.
constexpr int64_t kMaxClipFrames = int64_t(10) * 3600 * 240;  // 8,640,000
// Frame rates (fps in an NPZ, 1 / Frame Time in a BVH, --fps options).
constexpr double kMinFps = 1.0;
constexpr double kMaxFps = 1000.0;

// Archives: no .npy member may inflate past this (the largest clip's markers as float32 are
// 2.2 GB); members over kRatioCheckBytes may not inflate more than kMaxInflateRatio to 1 (motion
// data compresses 1.1-3x; a zip bomb of zeros 1000x). Both are checked against the declared size
// before inflating, and the inflated bytes are never allowed past the declared size.
constexpr uint64_t kMaxMemberBytes = uint64_t(5) << 29;  // 2.5 GiB
constexpr uint64_t kRatioCheckBytes = uint64_t(16) << 20;
constexpr uint64_t kMaxInflateRatio = 100;
constexpr uint64_t kMaxNpyHeaderBytes = 65536;  // numpy writes ~128 bytes; numpy 2 refuses over 10,000
constexpr int kMaxRank = 32;                    // numpy's own limit on dimensions
// The whole archive, budgeted from its directory before any member is inflated: how many members
// (a flowstep clip has eight, an Edinburgh file one), how many bytes all of them inflate to (two
// members at the per-member limit), and the inflate ratio again over the total, so that many small
// members (each under kRatioCheckBytes) cannot add up to a bomb.
constexpr int kMaxArchiveMembers = 64;
constexpr uint64_t kMaxArchiveBytes = 2 * kMaxMemberBytes;  // 5 GiB

// Model files (safetensors) and their tensors.
constexpr uint64_t kMaxModelFileBytes = uint64_t(1) << 30;  // 1 GiB
constexpr uint64_t kMaxTensorBytes = uint64_t(1) << 29;     // 512 MiB
constexpr uint64_t kMaxNameBytes = 256;                     // tensor and metadata key names
// A model's parameters, as float32 once loaded. The hyperparameters alone may not size them: the
// parameter count they imply is checked against the elements the file's tensors actually hold (a
// header-only file claiming hidden = 4096 is refused before a buffer is made), and against this.
constexpr uint64_t kMaxModelParameters = uint64_t(1) << 28;  // 1 GiB of float32

// BVH text: the file, and every OFFSET and channel value (centimetres, metres or degrees: a
// million of any is no skeleton).
constexpr uint64_t kMaxBvhFileBytes = uint64_t(2) << 30;  // 2 GiB: ~2 h at 240 fps of 100 channels
constexpr double kMaxBvhValue = 1e6;

// CSV text, and every coordinate and control value in a CSV or NPZ clip (metres and per-frame
// rates: a million of either is no motion). A CSV's frame rate is 1 / its time step, within kMinFps
// and kMaxFps as everywhere, and its rows at most kMaxClipFrames.
constexpr uint64_t kMaxCsvFileBytes = uint64_t(4) << 30;  // 4 GiB: 10 h at 240 fps of 63 columns
constexpr double kMaxClipValue = 1e6;

// The memory budget of a refusal: a hostile file of any of these formats is refused within a
// second and without allocating more than this (tests/io/test_hostile_inputs.cpp measures both).
constexpr uint64_t kRefusalMemoryBytes = uint64_t(200) << 20;

}  // namespace flow::limits
