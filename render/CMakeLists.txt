# aplnav_render: offscreen images through OSMesa and MuJoCo's renderer.
aplnav_library(aplnav_render
  SOURCES
    gl_context.cc
    overlay.cc
    projection.cc
    renderer.cc
  DEPS aplnav_worlds mujoco::mujoco PkgConfig::OSMESA)
