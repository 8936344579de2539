# Tests of core/pipeline.
hocap_add_qtest(test_pipeline_basics SOURCES test_pipeline_basics.cpp)
hocap_add_qtest(test_annotation_scene SOURCES test_annotation_scene.cpp FIXTURES synth)
