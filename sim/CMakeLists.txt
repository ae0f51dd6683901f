aplnav_library(aplnav_sim
  SOURCES
    mujoco_handles.cc
    rectangles.cc
    props.cc
    scene_builder.cc
    path_tracker.cc
    simulation.cc
    batch.cc
    teleop_source.cc
    teleop_trial.cc
    teleop_analysis.cc
    teleop_remote.cc
  DEPS aplnav_worlds aplnav_models mujoco::mujoco nlohmann_json::nlohmann_json)
