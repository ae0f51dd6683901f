aplnav_library(aplnav_sim
  SOURCES
    mujoco_handles.cc
    rectangles.cc
    props.cc
    scene_builder.cc
    path_tracker.cc
    simulation.cc
  DEPS aplnav_worlds aplnav_models mujoco::mujoco)
