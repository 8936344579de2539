# Tests of core/objects.
hocap_add_qtest(test_pose_fusion SOURCES test_pose_fusion.cpp)
hocap_add_qtest(test_global_init SOURCES test_global_init.cpp)
hocap_add_qtest(test_real_scan SOURCES test_real_scan.cpp)
hocap_add_qtest(test_object_registry PERF SOURCES test_object_registry.cpp)
hocap_add_qtest(test_object_symmetry SOURCES test_object_symmetry.cpp)
hocap_add_qtest(test_object_attach SOURCES test_object_attach.cpp FIXTURES synth)
