# aplnav_render: offscreen images through OSMesa and MuJoCo's renderer.
aplnav_library(aplnav_render
  SOURCES
    gl_context.cc
    map_drawing.cc
    overlay.cc
    projection.cc
    query_image.cc
    renderer.cc
  DEPS aplnav_worlds mujoco::mujoco PkgConfig::OSMESA)
