# Tests of core/geometry.
hocap_add_qtest(test_se3 SOURCES test_se3.cpp)
hocap_add_qtest(test_pinhole_camera SOURCES test_pinhole_camera.cpp)
hocap_add_qtest(test_rasterizer SOURCES test_rasterizer.cpp)
hocap_add_qtest(test_depth_points SOURCES test_depth_points.cpp)
