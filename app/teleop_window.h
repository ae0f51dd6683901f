// The interactive teleoperation window: GLFW for the window and the keyboard, MuJoCo's renderer
// drawing the live simulation top-down, following the robot, with the scene's rule overlays, the goal
// and a status line (elapsed time, distance to goal, collisions). Kept out of sim/ (which has no window
// system) and out of render/ (offscreen only).
#pragma once

#include <memory>
#include <string>

#include <mujoco/mujoco.h>

#include "sim/teleop_source.h"
#include "sim/teleop_trial.h"

namespace aplnav::app {

class TeleopWindow {
 public:
  // Opens a window of width x height pixels showing `model` (whose data the trial steps).
  // @throws InputError if no display is available or GLFW cannot create an OpenGL window.
  TeleopWindow(const mjModel& model, const mjData& data, sim::KeySource& keys, const Vec2& goal, double goal_radius_m,
               const std::string& title, int width = 1024, int height = 768);
  ~TeleopWindow();
  TeleopWindow(const TeleopWindow&) = delete;
  TeleopWindow& operator=(const TeleopWindow&) = delete;

  // Handles window events (keys go to the KeySource) and redraws at most 30 times a second.
  // Returns false once the window was closed.
  bool update(const sim::TrialFrame& frame);
  int frames() const { return frames_; }

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
  int frames_ = 0;
};

}  // namespace aplnav::app
