// path.h — a walking path on the floor: waypoints, their JSON form, and the curve through them.
//
// A path is what an animator draws: waypoints in metres on the floor (x, z; y is up), each with the
// speed (m/s) to walk towards the next one, an optional stop (seconds standing at it) and an optional
// facing (degrees about y, 0 = +z, 90 = +x: the direction to face while standing there). The
// character starts at the first waypoint facing the second and ends at the last. JSON:
//   {"waypoints": [{"x": 0, "z": 0, "speed": 1.2}, {"x": 6, "z": 0, "speed": 1.2, "stop": 1.0},
//                  {"x": 6, "z": 4, "speed": 2.5, "facing": 90}, ...]}
// The last waypoint's speed is optional (nothing follows it). Every check names the file, the
// waypoint and the problem on one line.
// The curve is a centripetal Catmull-Rom spline through the waypoints (no cusps or loops between
// close points), sampled densely into a polyline with its arc length, so that projecting a point and
// walking a distance along the path are cheap and exact to the sampling.
//
// Contents:  waypoints and limits · JSON · the curve · measuring a walk against a path
#pragma once
#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace flow {

// ---------------------------------------------------------------- waypoints and limits
struct Waypoint {
  double x = 0, z = 0;          // metres on the floor
  float speed = 1.2f;           // m/s towards the next waypoint
  float stop_s = 0;             // seconds standing here before going on (at the last: before the take ends)
  std::optional<float> facing;  // degrees about y (0 = +z, 90 = +x), faced while standing here
};

struct Path {
  std::vector<Waypoint> waypoints;
};

// What a path may hold: speeds within the walks and runs the models were trained on.
constexpr float kMinPathSpeed = 0.2f;           // m/s
constexpr float kMaxPathSpeed = 4.0f;           // m/s
constexpr float kMaxPathStop = 600.0f;          // s
constexpr double kMaxPathCoordinate = 10000.0;  // m
constexpr double kMinWaypointGap = 0.05;        // m between consecutive waypoints
constexpr size_t kMaxWaypoints = 10000;

// Throws flow::Error "<where>: waypoint N: <problem>" (or "<where>: <problem>") for fewer than two
// waypoints, non-finite or out-of-range numbers, coincident consecutive waypoints.
void validate_path(const Path& path, const std::string& where);

// ---------------------------------------------------------------- JSON
Path parse_path(const std::string& json_text, const std::string& where);  // validated
Path load_path(const std::string& file);                                  // read and parsed
std::string path_to_json(const Path& path);                               // the form parse_path reads
void save_path(const std::string& file, const Path& path);                // atomically

// ---------------------------------------------------------------- the curve
struct PathCurve {
  std::vector<Eigen::Vector2d> points;  // (x, z) samples, first and last at the end waypoints
  std::vector<double> s;                // arc length at each sample (s[0] = 0)
  std::vector<double> waypoint_s;       // arc length at each waypoint
  double length() const { return s.empty() ? 0.0 : s.back(); }
};

// `spacing`: the largest distance between samples, metres.
PathCurve make_curve(const Path& path, double spacing = 0.02);
Eigen::Vector2d curve_point(const PathCurve& curve, double s);    // s clamped to [0, length]
Eigen::Vector2d curve_tangent(const PathCurve& curve, double s);  // unit
// The arc length of the closest point of the curve to p among s in [from, to].
double closest_s(const PathCurve& curve, const Eigen::Vector2d& p, double from, double to);
double distance_to_curve(const PathCurve& curve, const Eigen::Vector2d& p);
// The waypoint whose segment holds s (the last waypoint's index at the end).
int segment_at(const PathCurve& curve, double s);

// ---------------------------------------------------------------- measuring a walk against a path
struct PathError {
  double mean_m = 0;            // the hip's mean distance to the curve over the frames
  double max_m = 0;             // ... its largest
  double worst_waypoint_m = 0;  // the largest, over waypoints, of the hip's closest approach to it
  int worst_waypoint = -1;
};
// `hips`: 2 x T floor positions of the hip (x, z), one per frame.
PathError measure_path_error(const Path& path, const PathCurve& curve, const Eigen::Matrix2Xd& hips);

}  // namespace flow
