# Tests of core/detect.
hocap_add_qtest(test_external_worker SOURCES test_external_worker.cpp test_worker_scripts.cpp)
