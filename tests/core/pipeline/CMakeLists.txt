# Tests of core/pipeline.
hocap_add_qtest(test_pipeline_basics SOURCES test_pipeline_basics.cpp)
