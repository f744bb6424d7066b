// path_follow.cpp — the look-ahead path controller (see path_follow.h).
#include "flow/motion/path_follow.h"

#include "flow/motion/spring.h"

#include <algorithm>
#include <cmath>

namespace flow {
namespace {

constexpr double kPi = 3.14159265358979323846;

double wrap_angle(double a) { return std::remainder(a, 2 * kPi); }

// heading 0 faces +z; heading h faces (sin h, cos h) on the floor.
double heading_of(const Eigen::Vector2d& direction) { return std::atan2(direction.x(), direction.y()); }

// The curvature (1/m) of the curve at s: the turn of its tangent over half a metre.
double curvature_at(const PathCurve& curve, double s) {
  const Eigen::Vector2d a = curve_tangent(curve, s - 0.25), b = curve_tangent(curve, s + 0.25);
  return std::abs(std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b))) / 0.5;
}

// The fastest speed at s from which every bend up to `horizon` metres ahead can still be taken: a bend
// of curvature k at distance d allows sqrt(lateral / k) there, and braking reaches it from
// sqrt(that^2 + 2 brake d) here.
double bend_speed(const PathCurve& curve, double s, double horizon, const FollowOptions& o) {
  double limit = 1e9;
  for (double d = 0; d <= horizon; d += 0.25) {
    const double k = curvature_at(curve, s + d);
    if (k < 1e-6) continue;
    const double at_bend = std::sqrt(o.lateral_mps2 / k);
    limit = std::min(limit, std::sqrt(at_bend * at_bend + 2.0 * o.brake_mps2 * d));
  }
  return limit;
}

size_t next_stop_after(const Path& path, size_t i) {
  const size_t n = path.waypoints.size();
  for (size_t k = i + 1; k < n; ++k)
    if (path.waypoints[k].stop_s > 0 || k + 1 == n) return k;
  return n - 1;
}

}  // namespace

PathFollower make_follower(const Path& path, const FollowOptions& options) {
  PathFollower f;
  f.path = path;
  f.curve = make_curve(path);
  f.options = options;
  f.next_stop = next_stop_after(path, 0);
  return f;
}

RootState path_start(const Path& path) {
  validate_path(path, "path");
  const Waypoint &a = path.waypoints[0], &b = path.waypoints[1];
  return {a.x, a.z, heading_of({b.x - a.x, b.z - a.z})};
}

Eigen::Vector3f follow_step(PathFollower& f, const RootState& root, float fps) {
  const double dt = 1.0 / fps;
  const FollowOptions& o = f.options;
  const PathCurve& curve = f.curve;
  const Eigen::Vector2d p(root.x, root.z);
  const double lag = spring_lag_s(o.halflife_s);
  const double speed_now = f.velocity.norm();

  // Progress: the closest point a little behind to a little ahead of the progress so far, no further
  // ahead than a few frames' travel, so that a bend that comes back close to itself is not cut.
  const double s_stop = curve.waypoint_s[f.next_stop];
  const double window = 0.25 + 3.0 * speed_now * dt;
  const double s = closest_s(curve, p, f.progress - 0.5, std::min(f.progress + window, s_stop));
  f.progress = std::max(f.progress, s);

  Eigen::Vector2d v_goal(0, 0);
  double heading_goal = root.heading;
  const Waypoint& stop = f.path.waypoints[f.next_stop];
  if (!f.standing && !f.done) {
    const double along = s_stop - s, direct = (curve_point(curve, s_stop) - p).norm();
    // Arrived: at it along the curve, or beside it and slow once near it along the curve (a path that
    // comes back past its own stop must not end the first time it passes close).
    if (along <= 0.01 || (direct < o.arrive_m && speed_now < 0.3 && along < 0.5)) {
      f.standing = true;
      f.stop_left = stop.stop_s + (f.next_stop + 1 == f.path.waypoints.size() ? o.settle_s : 0.0);
    } else {
      // The speed of this segment, braked so that the sprung velocity (which lags the goal) comes to
      // rest at the stop: the remaining distance less what the lag will still cover.
      const double segment_speed = f.path.waypoints[size_t(segment_at(curve, s))].speed;
      const double braking = std::max(0.0, along - speed_now * lag * 0.5);
      const double horizon = std::min(along, speed_now * speed_now / (2.0 * o.brake_mps2) + speed_now * lag + 0.5);
      const double speed = std::min(
          {segment_speed, std::sqrt(2.0 * o.brake_mps2 * braking), bend_speed(curve, s + speed_now * lag, horizon, o)});
      const Eigen::Vector2d ahead = curve_tangent(curve, std::min(s + speed_now * lag, s_stop));
      // The pull is a velocity (not a turn of the direction), so that it corrects as fast at a run
      // as at a walk without making the loop through the spring's lag ring at a run.
      v_goal = speed * ahead + o.pull_per_s * (curve_point(curve, s) - p);
      if (along < 0.3) v_goal = speed * (curve_point(curve, s_stop) - p).normalized();  // the last steps
      if (v_goal.norm() > 1.2 * speed) v_goal *= 1.2 * speed / v_goal.norm();
      // Facing where it goes; at a crawl, the path's direction (the velocity's is noise there).
      heading_goal = heading_of(speed > 0.2 && v_goal.norm() > 1e-9 ? Eigen::Vector2d(v_goal) : ahead);
    }
  }
  if (f.standing && !f.done) {
    if (stop.facing) heading_goal = double(*stop.facing) * kPi / 180.0;
    f.stop_left -= dt;
    if (f.stop_left <= 0) {
      f.standing = false;
      if (f.next_stop + 1 == f.path.waypoints.size())
        f.done = true;
      else {
        f.progress = s_stop;
        f.next_stop = next_stop_after(f.path, f.next_stop);
      }
    }
  }

  spring_damper(f.velocity, f.acceleration, v_goal, o.halflife_s, dt);
  double heading = root.heading;
  spring_damper(heading, f.turn_rate, root.heading + wrap_angle(heading_goal - root.heading), o.turn_halflife_s, dt);
  ++f.frames;

  // The floor displacement in the body frame of `root` (features.h: local x = left, z = forward).
  const Eigen::Vector2d d = f.velocity * dt;
  const double c = std::cos(root.heading), sn = std::sin(root.heading);
  return {float(sn * d.x() + c * d.y()), float(c * d.x() - sn * d.y()), float(heading - root.heading)};
}

int follow_frame_budget(const Path& path, float fps) {
  double seconds = 5.0;
  const auto& w = path.waypoints;
  for (size_t i = 0; i < w.size(); ++i) {
    seconds += w[i].stop_s + 1.0;
    if (i + 1 < w.size()) seconds += 2.0 * 1.6 * std::hypot(w[i + 1].x - w[i].x, w[i + 1].z - w[i].z) / w[i].speed;
  }
  return int(std::ceil(seconds * fps));
}

}  // namespace flow
