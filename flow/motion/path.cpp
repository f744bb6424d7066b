// path.cpp — waypoints, their JSON, the Catmull-Rom curve and the path error (see path.h).
#include "flow/motion/path.h"

#include "flow/core/error.h"
#include "flow/io/atomic_write.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace flow {
namespace {

std::string waypoint_where(const std::string& where, size_t i) { return where + ": waypoint " + std::to_string(i); }

// A finite number, or an error naming the field.
double number_field(const nlohmann::json& point, const char* key, const std::string& where) {
  const nlohmann::json& value = point.at(key);
  if (!value.is_number()) throw Error(where + ": \"" + key + "\" must be a number, got " + value.dump());
  const double v = value.get<double>();
  if (!std::isfinite(v)) throw Error(where + ": \"" + key + "\" is not finite");
  return v;
}

// ---------------------------------------------------------------- the curve
// Centripetal Catmull-Rom (alpha 1/2) through p1 and p2 at u in [0, 1], Barry-Goldman's pyramid.
Eigen::Vector2d catmull_rom(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& p2,
                            const Eigen::Vector2d& p3, double u) {
  const auto knot = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return std::max(std::sqrt((b - a).norm()), 1e-6);
  };
  const double t0 = 0, t1 = t0 + knot(p0, p1), t2 = t1 + knot(p1, p2), t3 = t2 + knot(p2, p3);
  const double t = t1 + u * (t2 - t1);
  const Eigen::Vector2d a1 = (t1 - t) / (t1 - t0) * p0 + (t - t0) / (t1 - t0) * p1;
  const Eigen::Vector2d a2 = (t2 - t) / (t2 - t1) * p1 + (t - t1) / (t2 - t1) * p2;
  const Eigen::Vector2d a3 = (t3 - t) / (t3 - t2) * p2 + (t - t2) / (t3 - t2) * p3;
  const Eigen::Vector2d b1 = (t2 - t) / (t2 - t0) * a1 + (t - t0) / (t2 - t0) * a2;
  const Eigen::Vector2d b2 = (t3 - t) / (t3 - t1) * a2 + (t - t1) / (t3 - t1) * a3;
  return (t2 - t) / (t2 - t1) * b1 + (t - t1) / (t2 - t1) * b2;
}

// The sample index i with s[i] <= s < s[i+1] (clamped).
size_t sample_at(const PathCurve& curve, double s) {
  const auto it = std::upper_bound(curve.s.begin(), curve.s.end(), s);
  const size_t i = it == curve.s.begin() ? 0 : size_t(it - curve.s.begin()) - 1;
  return std::min(i, curve.s.size() - 2);
}

// The closest point of segment [a, b] to p, as a fraction of the segment.
double project_on_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  const Eigen::Vector2d d = b - a;
  const double length2 = d.squaredNorm();
  return length2 > 0 ? std::clamp((p - a).dot(d) / length2, 0.0, 1.0) : 0.0;
}

}  // namespace

// ---------------------------------------------------------------- waypoints and limits
void validate_path(const Path& path, const std::string& where) {
  const auto& w = path.waypoints;
  if (w.size() < 2) throw Error(where + ": a path needs at least 2 waypoints, got " + std::to_string(w.size()));
  if (w.size() > kMaxWaypoints)
    throw Error(where + ": " + std::to_string(w.size()) + " waypoints; at most " + std::to_string(kMaxWaypoints));
  for (size_t i = 0; i < w.size(); ++i) {
    const std::string at = waypoint_where(where, i);
    if (!std::isfinite(w[i].x) || !std::isfinite(w[i].z)) throw Error(at + ": position is not finite");
    if (std::abs(w[i].x) > kMaxPathCoordinate || std::abs(w[i].z) > kMaxPathCoordinate)
      throw Error(at + ": position (" + number_text(w[i].x) + ", " + number_text(w[i].z) + ") is more than " +
                  number_text(kMaxPathCoordinate) + " m from the origin");
    const bool last = i + 1 == w.size();
    if (!last && !(w[i].speed >= kMinPathSpeed && w[i].speed <= kMaxPathSpeed))
      throw Error(at + ": speed " + number_text(w[i].speed) + " m/s is outside [" + number_text(kMinPathSpeed) + ", " +
                  number_text(kMaxPathSpeed) + "] (the walks and runs the models know)");
    if (!(w[i].stop_s >= 0 && w[i].stop_s <= kMaxPathStop))
      throw Error(at + ": stop " + number_text(w[i].stop_s) + " s is outside [0, " + number_text(kMaxPathStop) + "]");
    if (w[i].facing && !std::isfinite(*w[i].facing)) throw Error(at + ": facing is not finite");
    if (!last && std::hypot(w[i + 1].x - w[i].x, w[i + 1].z - w[i].z) < kMinWaypointGap)
      throw Error(at + ": waypoint " + std::to_string(i + 1) + " is less than " + number_text(kMinWaypointGap) +
                  " m from it");
  }
}

// ---------------------------------------------------------------- JSON
Path parse_path(const std::string& json_text, const std::string& where) {
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(json_text);
  } catch (const nlohmann::json::exception& e) {
    throw Error(where + ": not valid JSON (" + escape_bytes(e.what()) + ")");
  }
  if (!json.is_object() || !json.contains("waypoints") || !json.at("waypoints").is_array())
    throw Error(where + ": expected an object with a \"waypoints\" array");
  for (const auto& item : json.items())
    if (item.key() != "waypoints" && item.key() != "format" && item.key() != "name")
      throw Error(where + ": unknown key " + quote_input(item.key()) + " (expected \"waypoints\")");
  const nlohmann::json& points = json.at("waypoints");
  if (points.size() > kMaxWaypoints)
    throw Error(where + ": " + std::to_string(points.size()) + " waypoints; at most " + std::to_string(kMaxWaypoints));
  Path path;
  for (size_t i = 0; i < points.size(); ++i) {
    const nlohmann::json& point = points[i];
    const std::string at = waypoint_where(where, i);
    if (!point.is_object()) throw Error(at + ": expected an object {\"x\", \"z\", \"speed\", ...}");
    if (point.contains("y")) throw Error(at + ": a path lies on the floor (x, z); y is up");
    for (const auto& item : point.items())
      if (item.key() != "x" && item.key() != "z" && item.key() != "speed" && item.key() != "stop" &&
          item.key() != "facing")
        throw Error(at + ": unknown key " + quote_input(item.key()) + " (expected x, z, speed, stop, facing)");
    if (!point.contains("x") || !point.contains("z")) throw Error(at + ": needs \"x\" and \"z\" (metres)");
    const bool last = i + 1 == points.size();
    if (!point.contains("speed") && !last) throw Error(at + ": needs \"speed\" (m/s towards the next waypoint)");
    Waypoint w;
    w.x = number_field(point, "x", at);
    w.z = number_field(point, "z", at);
    if (point.contains("speed")) w.speed = float(number_field(point, "speed", at));
    if (point.contains("stop")) w.stop_s = float(number_field(point, "stop", at));
    if (point.contains("facing")) w.facing = float(number_field(point, "facing", at));
    path.waypoints.push_back(w);
  }
  validate_path(path, where);
  return path;
}

Path load_path(const std::string& file) { return parse_path(read_file(file, uint64_t(16) << 20), file); }

std::string path_to_json(const Path& path) {
  nlohmann::json points = nlohmann::json::array();
  for (const Waypoint& w : path.waypoints) {
    nlohmann::json point = {{"x", w.x}, {"z", w.z}, {"speed", w.speed}};
    if (w.stop_s > 0) point["stop"] = w.stop_s;
    if (w.facing) point["facing"] = *w.facing;
    points.push_back(point);
  }
  return nlohmann::json{{"format", "flowstep-path"}, {"waypoints", points}}.dump(2) + "\n";
}

void save_path(const std::string& file, const Path& path) {
  validate_path(path, file);
  const std::string text = path_to_json(path);
  write_file_atomically(file, [&](std::ostream& out) { out << text; });
}

// ---------------------------------------------------------------- the curve
PathCurve make_curve(const Path& path, double spacing) {
  validate_path(path, "path");
  const auto& w = path.waypoints;
  const size_t n = w.size();
  std::vector<Eigen::Vector2d> p(n);
  for (size_t i = 0; i < n; ++i) p[i] = {w[i].x, w[i].z};
  PathCurve curve;
  curve.points.push_back(p[0]);
  curve.s.push_back(0);
  curve.waypoint_s.push_back(0);
  for (size_t i = 0; i + 1 < n; ++i) {
    // The ends continue straight: a phantom point mirrored through the end waypoint.
    const Eigen::Vector2d p0 = i > 0 ? p[i - 1] : 2 * p[0] - p[1];
    const Eigen::Vector2d p3 = i + 2 < n ? p[i + 2] : 2 * p[n - 1] - p[n - 2];
    // A Catmull-Rom segment is at most ~1.6x its chord: sampled on the chord with margin.
    const int samples = std::max(4, int(std::ceil(2.0 * (p[i + 1] - p[i]).norm() / spacing)));
    for (int k = 1; k <= samples; ++k) {
      const Eigen::Vector2d q = k == samples ? p[i + 1] : catmull_rom(p0, p[i], p[i + 1], p3, double(k) / samples);
      curve.s.push_back(curve.s.back() + (q - curve.points.back()).norm());
      curve.points.push_back(q);
    }
    curve.waypoint_s.push_back(curve.s.back());
  }
  return curve;
}

Eigen::Vector2d curve_point(const PathCurve& curve, double s) {
  s = std::clamp(s, 0.0, curve.length());
  const size_t i = sample_at(curve, s);
  const double ds = curve.s[i + 1] - curve.s[i];
  const double u = ds > 0 ? (s - curve.s[i]) / ds : 0.0;
  return curve.points[i] + u * (curve.points[i + 1] - curve.points[i]);
}

Eigen::Vector2d curve_tangent(const PathCurve& curve, double s) {
  // Over a short chord around s: the polyline's own segments turn in steps.
  const double h = 0.05;
  const double a = std::clamp(s - h, 0.0, curve.length()), b = std::clamp(s + h, 0.0, curve.length());
  Eigen::Vector2d d = curve_point(curve, b) - curve_point(curve, a);
  if (d.norm() < 1e-9) d = curve.points.back() - curve.points.front();
  return d.norm() > 0 ? Eigen::Vector2d(d.normalized()) : Eigen::Vector2d(0, 1);
}

double closest_s(const PathCurve& curve, const Eigen::Vector2d& p, double from, double to) {
  from = std::clamp(from, 0.0, curve.length());
  to = std::clamp(to, from, curve.length());
  const size_t first = sample_at(curve, from), last = sample_at(curve, to);
  double best_s = from, best = std::numeric_limits<double>::infinity();
  for (size_t i = first; i <= last; ++i) {
    const double u = project_on_segment(curve.points[i], curve.points[i + 1], p);
    const Eigen::Vector2d q = curve.points[i] + u * (curve.points[i + 1] - curve.points[i]);
    const double d = (q - p).squaredNorm();
    if (d < best) best = d, best_s = curve.s[i] + u * (curve.s[i + 1] - curve.s[i]);
  }
  return std::clamp(best_s, from, to);
}

double distance_to_curve(const PathCurve& curve, const Eigen::Vector2d& p) {
  return (curve_point(curve, closest_s(curve, p, 0, curve.length())) - p).norm();
}

int segment_at(const PathCurve& curve, double s) {
  const auto& ws = curve.waypoint_s;
  const auto it = std::upper_bound(ws.begin(), ws.end(), s);
  const int i = int(it - ws.begin()) - 1;
  return std::clamp(i, 0, int(ws.size()) - 1);
}

// ---------------------------------------------------------------- measuring a walk against a path
PathError measure_path_error(const Path& path, const PathCurve& curve, const Eigen::Matrix2Xd& hips) {
  PathError error;
  if (hips.cols() == 0) return error;
  for (Eigen::Index t = 0; t < hips.cols(); ++t) {
    const double d = distance_to_curve(curve, hips.col(t));
    error.mean_m += d;
    error.max_m = std::max(error.max_m, d);
  }
  error.mean_m /= double(hips.cols());
  for (size_t i = 0; i < path.waypoints.size(); ++i) {
    const Eigen::Vector2d w(path.waypoints[i].x, path.waypoints[i].z);
    const double closest = (hips.colwise() - w).colwise().norm().minCoeff();
    if (closest > error.worst_waypoint_m || error.worst_waypoint < 0) {
      error.worst_waypoint_m = closest;
      error.worst_waypoint = int(i);
    }
  }
  return error;
}

}  // namespace flow
