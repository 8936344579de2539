# Tests of core/objects.
hocap_add_qtest(test_pose_fusion SOURCES test_pose_fusion.cpp)
