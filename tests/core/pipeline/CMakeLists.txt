# Tests of core/pipeline.
hocap_add_qtest(test_pipeline_basics SOURCES test_pipeline_basics.cpp)
hocap_add_qtest(test_annotation_scene SOURCES test_annotation_scene.cpp FIXTURES synth)
hocap_add_qtest(test_pipeline_job SOURCES test_pipeline_job.cpp FIXTURES synth)
hocap_add_qtest(test_stage_params SOURCES test_stage_params.cpp)
hocap_add_qtest(test_constraints SOURCES test_constraints.cpp)
hocap_add_qtest(test_prompt_set SOURCES test_prompt_set.cpp)
hocap_add_qtest(test_chunk_merge SOURCES test_chunk_merge.cpp)
hocap_add_qtest(test_cluster_plan SOURCES test_cluster_plan.cpp)
