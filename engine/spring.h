// spring.h — critically damped springs (after Daniel Holden, "Spring-It-On", theorangeduck.com).
//
// The viewer feeds controls through these so a key press becomes a smooth, human-like change of
// velocity rather than a step. Works for float and glm::vec3 alike (templates over the value type).
// A halflife is the time for the distance to the goal to halve; it reads better than a stiffness.
#pragma once

namespace engine {

// exp(-x) for x >= 0, accurate to ~1e-3 and much cheaper (Holden's fast_negexp).
inline float fast_negexp(float x) { return 1.0f / (1.0f + x + 0.48f * x * x + 0.235f * x * x * x); }

inline float halflife_to_damping(float halflife, float eps = 1e-5f) {
  return (4.0f * 0.69314718056f) / (halflife + eps);
}

// Moves x (with velocity v) towards x_goal: the exact solution of the critically damped spring.
template <class T>
void spring_damper_exact(T& x, T& v, const T& x_goal, float halflife, float dt) {
  const float y = halflife_to_damping(halflife) / 2.0f;
  const T j0 = x - x_goal;
  const T j1 = v + j0 * y;
  const float eydt = fast_negexp(y * dt);
  x = eydt * (j0 + j1 * dt) + x_goal;
  v = eydt * (v - j1 * y * dt);
}

// The character spring: the velocity v (acceleration a) is damped towards v_goal and the position x
// integrates it exactly, so the path is smooth even when the goal jumps.
template <class T>
void spring_character_update(T& x, T& v, T& a, const T& v_goal, float halflife, float dt) {
  const float y = halflife_to_damping(halflife) / 2.0f;
  const T j0 = v - v_goal;
  const T j1 = a + j0 * y;
  const float eydt = fast_negexp(y * dt);
  x = eydt * (((-1.0f * j1) / (y * y)) + ((-1.0f * j0 - j1 * dt) / y)) + (j1 / (y * y)) + j0 / y + v_goal * dt + x;
  v = eydt * (j0 + j1 * dt) + v_goal;
  a = eydt * (a - j1 * y * dt);
}

// Where the character spring will be at times dt, 2dt, ... count*dt if the goal stays v_goal
// (the desired trajectory drawn on the ground).
template <class T>
void spring_character_predict(T* positions, int count, T x, T v, T a, const T& v_goal, float halflife, float dt) {
  for (int i = 0; i < count; ++i) {
    spring_character_update(x, v, a, v_goal, halflife, dt);
    positions[i] = x;
  }
}

}  // namespace engine
