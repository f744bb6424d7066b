// viewer_character.h — the contract between the viewer and whatever animates a character.
//
// Each model tick (1/20 s) the viewer hands a source the control it integrated from the user's
// input, the root that control leads to and the marker mask; the source fills one CharacterFrame.
// A flow model fills it through the streaming generator (app/viewer_model.h); without one,
// make_playback_source moves real or synthetic poses along the driven root — labelled as
// playback, never presented as a model.
#pragma once
#include "flow/model/marker_set.h"
#include "flow/motion/clip.h"
#include "flow/motion/features.h"

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>

namespace flow {
struct FlowModel;
}

namespace app {

using flow::MarkerMask;  // true = missing (knocked out)

struct CharacterInput {
  Eigen::Vector3f control = Eigen::Vector3f::Zero();  // c_t in per-frame model units (features.h)
  flow::RootState root;                               // the root after applying c_t
  MarkerMask missing{};
  float temperature = 1.0f;
  bool lock_feet = false;    // a model locks planted feet before the pose joins its history (foot_lock.h)
  bool root_motion = false;  // a model's root follows its planted feet near `root` (root_follow.h)
};

struct CharacterFrame {
  std::array<float, flow::kPoseDim> markers{};  // world space, metres
  MarkerMask missing{};                         // the mask this frame was made with
  bool diverged = false;                        // the source gave up; the viewer freezes it
  bool feet_locked = false;                     // a model's feet were locked on this frame (labelled in the HUD)
  bool root_followed = false;                   // its root followed its feet (labelled in the HUD)
  float log_likelihood = std::numeric_limits<float>::quiet_NaN();  // nats; NaN when not a model
};

struct CharacterSource {
  std::string name;                              // "STMG", "MG", "playback"
  bool is_model = false;                         // false: the HUD says this is playback, not synthesis
  std::shared_ptr<const flow::FlowModel> model;  // the model behind it (reconstruction uses it), or null
  Eigen::VectorXf bone_lengths;                  // kBones reference lengths (the model's own); empty: the viewer's
  // Starts over: the same seed gives the same motion; `missing` applies from the first frame.
  std::function<void(std::uint64_t seed, const MarkerMask& missing)> reset;
  std::function<void(const CharacterInput&, CharacterFrame&)> tick;  // one model tick: one frame
};

// Plays body-frame poses along the driven root, advancing through them in proportion to the
// commanded speed (so stopping holds a pose). Poses: kPoseDim x S, body frame (features.h);
// clip_speed: the poses' own root speed in m/s (how fast they "walk").
CharacterSource make_playback_source(Eigen::MatrixXf body_poses, float clip_speed, float fps);

// Playback of the synthetic walker's straight walk cycle (flow/motion/synthetic_walk.h), for when
// no clip is given.
CharacterSource make_synthetic_source();

}  // namespace app
