# Tests of core/hololens.
hocap_add_qtest(test_pv_pose_refiner SOURCES test_pv_pose_refiner.cpp FIXTURES synth)
