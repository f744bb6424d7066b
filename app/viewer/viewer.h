// viewer.h — `flowstep view`: the window loop that composes the engine with flow data.
//
// Time: the simulation advances in fixed model ticks of 1/20 s (viewer_sim.cpp); rendering runs
// as fast as the display allows and interpolates between the last two model frames. Scripted and
// --frames runs use a virtual clock of exactly 1/60 s per frame, so they are deterministic.
#pragma once
#include "app/viewer/viewer_state.h"

namespace app {

int run_viewer(const ViewerOptions& options);  // returns the process exit status

// Actions shared by the panels and the script runner.
void open_clip(ViewerState& state, const std::string& path);  // throws flow::Error
void set_mode(ViewerState& state, Mode mode);
void set_compare(ViewerState& state, bool on);
// Puts models[choice] (-1: playback) in slot 0 or 1 and restarts; throws flow::Error if it fails to load.
void set_slot_model(ViewerState& state, int slot, int choice);
void request_screenshot(ViewerState& state, const std::string& path);  // throws flow::Error for a bad path

// The viewer's outputs checked before anything is written (flow/io/output_path.h): a PNG screenshot;
// a take as .npz, .csv or .bvh; a video file (.mp4, .mkv or .mov, with ffmpeg installed) or a folder
// of PNG frames (a path ending in '/'). Each throws flow::Error naming the path and the problem.
void check_screenshot_path(const std::string& path, const ViewerOptions& options);
void check_take_path(const std::string& path, const ViewerOptions& options);
void check_video_path(const std::string& path, const ViewerOptions& options);
// The take in the format its extension names (.npz, .csv or .bvh).
void export_take(const Take& take, const std::string& path);

// Writes a take as a flowstep clip NPZ (markers, controls, fps) plus `missing` (T, 21) u8 and
// `log_likelihood` (T) f32; or as CSV (frame, time, 63 marker coordinates, 3 controls, missing bits).
void export_take_npz(const Take& take, const std::string& path);
void export_take_csv(const Take& take, const std::string& path);
// As BVH (joint rotations fitted to the markers, flow/exchange/clip_export.h).
void export_take_bvh(const Take& take, const std::string& path);
flow::Clip take_clip(const Take& take);  // markers and controls at the model rate
Take clean_feet_take(const Take& take);  // the take with its feet cleaned (flow/motion/foot_cleanup.h), labelled

}  // namespace app
