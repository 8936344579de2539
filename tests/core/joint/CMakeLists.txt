# Tests of core/joint.
hocap_add_qtest(test_joint_refiner SOURCES test_joint_refiner.cpp)
