# Tests of core/sdf.
hocap_add_qtest(test_sdf_grid SOURCES test_sdf_grid.cpp)
hocap_add_qtest(test_sdf_bake PERF SOURCES test_sdf_bake.cpp)
hocap_add_qtest(test_sdf_cache SOURCES test_sdf_cache.cpp)
