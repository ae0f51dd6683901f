# aplnav_render: offscreen images through OSMesa and MuJoCo's renderer.
aplnav_library(aplnav_render
  SOURCES
    gl_context.cc
    grid_map_image.cc
    map_drawing.cc
    overlay.cc
    planner_drawing.cc
    projection.cc
    query_image.cc
    renderer.cc
    run_frames.cc
    session_images.cc
    spec_image.cc
    world_scene.cc
  DEPS aplnav_worlds aplnav_planner aplnav_sim aplnav_learning mujoco::mujoco PkgConfig::OSMESA)
