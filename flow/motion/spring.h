// spring.h — a critically damped spring, for controllers in flow/ (flow/ never includes engine/,
// whose engine/spring.h feeds the viewer's drive keys the same way).
//
// After Daniel Holden, "Spring-It-On": x (with velocity v) moves towards a goal; the halflife is the
// time for the distance to the goal to halve. The exact solution, so any step dt is stable.
#pragma once
#include <algorithm>
#include <cmath>

namespace flow {

// Moves x, whose rate of change is v, towards x_goal over dt seconds. T: double or an Eigen vector.
template <class T>
void spring_damper(T& x, T& v, const T& x_goal, double halflife, double dt) {
  const double y = 2.0 * 0.69314718055994531 / std::max(halflife, 1e-5);  // half the damping
  const T j0 = x - x_goal;
  const T j1 = v + j0 * y;
  const double eydt = std::exp(-y * dt);
  x = eydt * (j0 + j1 * dt) + x_goal;
  v = eydt * (v - j1 * y * dt);
}

// How far behind a steadily moving goal the spring settles, in seconds (2 / y).
inline double spring_lag_s(double halflife) { return std::max(halflife, 1e-5) / 0.69314718055994531; }

}  // namespace flow
