aplnav_test(renderer_test.cc DEPS aplnav_render)
aplnav_test(overlay_test.cc DEPS aplnav_render)
aplnav_test(query_image_test.cc DEPS aplnav_render)
