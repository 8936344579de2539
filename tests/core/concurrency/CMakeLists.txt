# Tests of core/concurrency.
hocap_add_qtest(test_parallel_for SOURCES test_parallel_for.cpp)
