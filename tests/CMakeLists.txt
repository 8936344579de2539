# Qt Test suites, one executable per tested file, mirroring core/, views/ and app/.
# Python checks use Debian's /usr/bin/python3 with numpy (python3 on PATH may lack numpy).
set(HOCAP_TEST_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with numpy for the file checks")
set(HOCAP_TEST_DATA ${CMAKE_BINARY_DIR}/test-data)
set(HOCAP_FIXTURES ${CMAKE_CURRENT_SOURCE_DIR}/fixtures)
# Every test's object registry is the build's own, never the user's: the stages read the
# objects' symmetries from it, and a person's registry must neither change results nor be touched.
set(HOCAP_TEST_REGISTRY_ENV "HOCAP_REGISTRY=set:${HOCAP_TEST_DATA}/registry/objects.sqlite")

add_library(hocap_test_support STATIC test_support.cpp)
target_link_libraries(hocap_test_support PUBLIC Qt6::Test hocap_core PRIVATE hocap_warnings)
target_include_directories(hocap_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(hocap_test_support PRIVATE
  HOCAP_TEST_PYTHON="${HOCAP_TEST_PYTHON}" HOCAP_TEST_DATA="${HOCAP_TEST_DATA}" HOCAP_CLI="$<TARGET_FILE:hocap>")

# hocap_add_qtest(NAME [PERF] SOURCES... [LIBS libs...] [FIXTURES fixtures...] [LABELS labels...])
# PERF: the suite bounds a time (a repaint, a guard against a reader's pathological loop): it
# runs alone (RUN_SERIAL), never beside the parallel suites that would make the bound noise, and
# carries the `perf` label (ctest -LE perf leaves it out on a loaded machine).
function(hocap_add_qtest name)
  cmake_parse_arguments(T "PERF" "" "SOURCES;LIBS;FIXTURES;LABELS" ${ARGN})
  if(T_PERF)
    list(APPEND T_LABELS perf)
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE hocap_core hocap_test_support hocap_warnings Qt6::Test ${T_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  set_target_properties(${name} PROPERTIES AUTOMOC ON)
  target_compile_definitions(${name} PRIVATE
    HOCAP_TEST_PYTHON="${HOCAP_TEST_PYTHON}"
    HOCAP_TEST_DATA="${HOCAP_TEST_DATA}"
    HOCAP_FIXTURES="${HOCAP_FIXTURES}"
    HOCAP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    HOCAP_CLI="$<TARGET_FILE:hocap>")
  add_dependencies(${name} hocap)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES TIMEOUT 600 LABELS "${T_LABELS}" ENVIRONMENT_MODIFICATION "${HOCAP_TEST_REGISTRY_ENV}")
  if(T_FIXTURES)
    set_tests_properties(${name} PROPERTIES FIXTURES_REQUIRED "${T_FIXTURES}")
  endif()
  if(T_PERF)
    set_tests_properties(${name} PROPERTIES RUN_SERIAL TRUE)
  endif()
  # GUI suites share one X server under ctest -j: one at a time, so keyboard focus stays with
  # the window a suite types into.
  if("gui" IN_LIST T_LABELS)
    set_tests_properties(${name} PROPERTIES RESOURCE_LOCK x_display)
  endif()
endfunction()

# The HO-Cap trees, written once per run by an independent Python writer and shared.
add_test(NAME fixture_hocap_trees
  COMMAND ${CMAKE_COMMAND} -E env
          ${HOCAP_TEST_PYTHON} ${HOCAP_FIXTURES}/make_hocap_trees.py ${HOCAP_TEST_DATA})
set_tests_properties(fixture_hocap_trees PROPERTIES FIXTURES_SETUP hocap_trees TIMEOUT 300)

hocap_add_qtest(test_npy SOURCES core/io/test_npy.cpp)
hocap_add_qtest(test_npz SOURCES core/io/test_npz.cpp)
hocap_add_qtest(test_tar_gz SOURCES core/io/test_tar_gz.cpp)
hocap_add_qtest(test_atomic_write SOURCES core/io/test_atomic_write.cpp)
hocap_add_qtest(test_calibration SOURCES core/io/test_calibration.cpp)
hocap_add_qtest(test_annotation_files SOURCES core/io/test_annotation_files.cpp FIXTURES hocap_trees)
hocap_add_qtest(test_pose_tracks SOURCES core/io/test_pose_tracks.cpp)
hocap_add_qtest(test_sequence_meta SOURCES core/io/test_sequence_meta.cpp)
hocap_add_qtest(test_sequence SOURCES core/io/test_sequence.cpp FIXTURES hocap_trees)
hocap_add_qtest(test_image_io SOURCES core/io/test_image_io.cpp LIBS opencv_imgcodecs)
hocap_add_qtest(test_mesh_io PERF SOURCES core/io/test_mesh_io.cpp)
hocap_add_qtest(test_object_list SOURCES core/io/test_object_list.cpp)
hocap_add_qtest(test_info_command SOURCES app/test_info_command.cpp FIXTURES hocap_trees)
# Each hostile file of issue 25 given to info --deep, run and export: an exit code, never a signal.
hocap_add_qtest(test_hostile_recordings SOURCES app/test_hostile_recordings.cpp FIXTURES hocap_trees)
hocap_add_qtest(test_run_command SOURCES app/test_run_command.cpp FIXTURES synth LIBS opencv_imgcodecs)
hocap_add_qtest(test_run_hands SOURCES app/test_run_hands.cpp FIXTURES synth)
hocap_add_qtest(test_run_joint SOURCES app/test_run_joint.cpp FIXTURES synth)
hocap_add_qtest(test_run_labels SOURCES app/test_run_labels.cpp FIXTURES synth LIBS opencv_imgcodecs)
hocap_add_qtest(test_run_segment SOURCES app/test_run_segment.cpp FIXTURES synth)
hocap_add_qtest(test_run_hand_detect SOURCES app/test_run_hand_detect.cpp FIXTURES synth)
hocap_add_qtest(test_run_workers SOURCES app/test_run_workers.cpp FIXTURES synth)
hocap_add_qtest(test_run_constraints SOURCES app/test_run_constraints.cpp FIXTURES synth)
hocap_add_qtest(test_fix_command SOURCES app/test_fix_command.cpp FIXTURES synth)
# A real local Slurm (tests/fixtures/local_slurm.sh) runs hocap submit's job arrays.
hocap_add_qtest(test_submit SOURCES app/test_submit.cpp FIXTURES synth LABELS slurm)
hocap_add_qtest(test_import_bag SOURCES app/test_import_bag.cpp)
hocap_add_qtest(test_import_bag_dialog SOURCES app/test_import_bag_dialog.cpp LIBS hocap_studio_window LABELS gui)
set_tests_properties(test_submit PROPERTIES TIMEOUT 900 RESOURCE_LOCK slurm)
# The synthetic recording through every stage, once per run and shared (the exports and the
# evaluation read it): synth_a copied to annotated_a, then `hocap run --stages all`.
add_test(NAME fixture_annotated
  COMMAND bash -c "set -e; rm -rf annotated_a; cp -r synth_a annotated_a; \
seq=$(ls -d annotated_a/subject_*/*/ | head -n1); $<TARGET_FILE:hocap> run \"$seq\" --stages all --threads 2"
  WORKING_DIRECTORY ${HOCAP_TEST_DATA})
set_tests_properties(fixture_annotated PROPERTIES FIXTURES_SETUP annotated FIXTURES_REQUIRED synth TIMEOUT 1800)
# 60 frames whose simulated detectors fail badly in 30..37, through every stage: the
# self-consistency check must find that stretch without ground truth.
add_test(NAME fixture_bad_stretch
  COMMAND bash -c "set -e; rm -rf bad_a; $<TARGET_FILE:hocap> synth --out bad_a --frames 60 --seed 5 --objects 2 --bad-stretch 30:38 --threads 2; \
seq=$(ls -d bad_a/subject_*/*/ | head -n1); $<TARGET_FILE:hocap> run \"$seq\" --stages all --threads 2"
  WORKING_DIRECTORY ${HOCAP_TEST_DATA})
set_tests_properties(fixture_bad_stretch PROPERTIES FIXTURES_SETUP bad_stretch TIMEOUT 1800)
# Issue 26's recordings, 60 frames each (seed 11, realistic noise, two objects, right hand): the
# plain one through every stage (the joint stage is checked against object-track) and the four
# hard cases of object 0 through object-init and object-track.
add_test(NAME fixture_object_hard_cases
  COMMAND bash -c "set -e; for c in none fast-turn thin occluded leave-view; do rm -rf hard_$c; \
$<TARGET_FILE:hocap> synth --out hard_$c --frames 60 --objects 2 --hands right --seed 11 --hard-case $c --threads 2 >/dev/null; \
seq=$(ls -d hard_$c/subject_*/*/ | head -n1); stages=object-init,object-track; [ $c = none ] && stages=all; \
$<TARGET_FILE:hocap> run \"$seq\" --stages $stages --threads 2 >/dev/null; done"
  WORKING_DIRECTORY ${HOCAP_TEST_DATA})
set_tests_properties(fixture_object_hard_cases PROPERTIES FIXTURES_SETUP object_hard_cases TIMEOUT 1200)
hocap_add_qtest(test_object_track_hard_cases SOURCES app/test_object_track_hard_cases.cpp FIXTURES object_hard_cases LIBS opencv_imgcodecs opencv_imgproc)
hocap_add_qtest(test_qa_command SOURCES app/test_qa_command.cpp FIXTURES object_hard_cases)
# Issue 28's released dataset: two synthetic recordings (60 frames, one object, both hands, seeds
# 21 and 30: in most others the synthetic grasps make the ground truth's own hands jump back and
# forth and sink into the object, which qa rightly finds)
# whose annotation is their ground truth (given to the labels stage as the joint stage's
# result), exported as HO-Cap releases them: root poses, label files, images; no processed/.
# MANO is not shipped with a release: its stand-in goes where a user installs theirs.
add_test(NAME fixture_qa_release
  COMMAND bash -c "set -e; for s in 21 30; do rm -rf qa_src_$s qa_rel_$s; \
$<TARGET_FILE:hocap> synth --out qa_src_$s --frames 60 --objects 1 --hands both --seed $s --threads 2 >/dev/null; \
seq=$(ls -d qa_src_$s/subject_*/*/ | head -n1); mkdir -p $seq/processed/joint_pose_solver; \
cp $seq/ground_truth/poses_o.npy $seq/ground_truth/poses_m.npy $seq/processed/joint_pose_solver/; \
$<TARGET_FILE:hocap> run \"$seq\" --stages labels --threads 2 >/dev/null; \
$<TARGET_FILE:hocap> export \"$seq\" --format hocap --with-images --out qa_rel_$s >/dev/null; \
cp -r qa_src_$s/mano_models qa_rel_$s/; done"
  WORKING_DIRECTORY ${HOCAP_TEST_DATA})
set_tests_properties(fixture_qa_release PROPERTIES FIXTURES_SETUP qa_release TIMEOUT 900)
hocap_add_qtest(test_qa_dataset SOURCES app/test_qa_dataset.cpp FIXTURES qa_release)
hocap_add_qtest(test_findings_dock SOURCES app/test_findings_dock.cpp LIBS hocap_studio_window FIXTURES qa_release LABELS gui)
hocap_add_qtest(test_eval_command SOURCES app/test_eval_command.cpp FIXTURES annotated bad_stretch LIBS opencv_imgcodecs)
hocap_add_qtest(test_export_command SOURCES app/test_export_command.cpp FIXTURES annotated LIBS opencv_imgcodecs opencv_imgproc opencv_videoio)
hocap_add_qtest(test_problem_table_model SOURCES views/test_problem_table_model.cpp LIBS hocap_views)
hocap_add_qtest(test_scene_view PERF SOURCES views/test_scene_view.cpp LIBS hocap_views LABELS gui)
hocap_add_qtest(test_vtk_widget SOURCES views/test_vtk_widget.cpp LIBS hocap_views ${VTK_LIBRARIES} LABELS gui)
vtk_module_autoinit(TARGETS test_vtk_widget MODULES ${VTK_LIBRARIES})
hocap_add_qtest(test_timeline PERF SOURCES views/test_timeline.cpp LIBS hocap_views LABELS gui)
hocap_add_qtest(test_pipeline_panel SOURCES views/test_pipeline_panel.cpp LIBS hocap_views FIXTURES synth LABELS gui)
hocap_add_qtest(test_object_picker SOURCES views/test_object_picker.cpp LIBS hocap_views LABELS gui)
hocap_add_qtest(test_frame_prefetcher SOURCES views/test_frame_prefetcher.cpp LIBS hocap_views FIXTURES annotated)
# The annotation story's recording: 40 frames whose detectors fail in 20..27, without SAM2
# masks or prompts (the story clicks the prompts and the built-in segmenter uses them).
add_test(NAME fixture_story
  COMMAND bash -c "set -e; rm -rf story_a story_run story_cli; $<TARGET_FILE:hocap> synth --out story_a --frames 40 --seed 7 --objects 2 --bad-stretch 20:28 --threads 2; \
seq=$(ls -d story_a/subject_*/*/ | head -n1); rm -rf \"$seq/processed/segmentation/sam2\" \"$seq/processed/studio/prompts.json\""
  WORKING_DIRECTORY ${HOCAP_TEST_DATA})
set_tests_properties(fixture_story PROPERTIES FIXTURES_SETUP story TIMEOUT 900)
hocap_add_qtest(test_annotation_story SOURCES app/test_annotation_story.cpp LIBS hocap_studio_window opencv_imgproc FIXTURES story LABELS gui)
target_compile_definitions(test_annotation_story PRIVATE HOCAP_STUDIO="$<TARGET_FILE:hocap-studio>")
set_tests_properties(test_annotation_story PROPERTIES TIMEOUT 2400)
# The review window on the annotated fixture, in-process and through the hocap-studio binary.
hocap_add_qtest(test_studio_window SOURCES app/test_studio_window.cpp LIBS hocap_studio_window FIXTURES annotated LABELS gui)
target_compile_definitions(test_studio_window PRIVATE HOCAP_STUDIO="$<TARGET_FILE:hocap-studio>")
add_dependencies(test_studio_window hocap-studio)
# The review window on a copy of it with hostile files: opens, lists them, stays usable.
hocap_add_qtest(test_studio_hostile SOURCES app/test_studio_hostile.cpp LIBS hocap_studio_window FIXTURES annotated LABELS gui)
target_compile_definitions(test_studio_hostile PRIVATE HOCAP_STUDIO="$<TARGET_FILE:hocap-studio>")
add_dependencies(test_studio_hostile hocap-studio)
# One run request through every door (pipeline panel, hocap-studio --run, hocap run, hocap submit on
# a local Slurm): byte-identical results.
hocap_add_qtest(test_same_run_everywhere SOURCES app/test_same_run_everywhere.cpp LIBS hocap_views FIXTURES synth LABELS gui slurm)
target_compile_definitions(test_same_run_everywhere PRIVATE HOCAP_STUDIO="$<TARGET_FILE:hocap-studio>")
# One X server and one local Slurm at a time, as for the other suites that use them.
set_tests_properties(test_same_run_everywhere PROPERTIES RESOURCE_LOCK "x_display;slurm" TIMEOUT 900)
add_dependencies(test_same_run_everywhere hocap-studio)
# The validation labelling story: simulated clicks in the labelling window on the annotated fixture.
hocap_add_qtest(test_labelling_window SOURCES app/test_labelling_window.cpp LIBS hocap_studio_window FIXTURES annotated LABELS gui)
target_compile_definitions(test_labelling_window PRIVATE HOCAP_STUDIO="$<TARGET_FILE:hocap-studio>")
add_dependencies(test_labelling_window hocap-studio)

add_subdirectory(core/concurrency)
add_subdirectory(core/geometry)
add_subdirectory(core/hands)
add_subdirectory(core/synth)
add_subdirectory(core/sdf)
add_subdirectory(core/objects)
add_subdirectory(core/pipeline)
add_subdirectory(core/joint)
add_subdirectory(core/hololens)
add_subdirectory(core/export)
add_subdirectory(core/eval)
add_subdirectory(core/detect)
add_subdirectory(core/review)
add_subdirectory(core/capture)
add_subdirectory(core/qa)
# Every fuzz harness over its committed corpus (regressions); campaigns: tests/fuzz/README.md.
add_subdirectory(fuzz)

hocap_add_qtest(test_stack_links SOURCES test_stack_links.cpp
  LIBS ${VTK_LIBRARIES} ${PCL_LIBRARIES} opencv_dnn Ceres::ceres assimp::assimp glm::glm)
vtk_module_autoinit(TARGETS test_stack_links MODULES ${VTK_LIBRARIES})

# Acceptance figures on 300 frames (left out of CI; run with: bash packaging/run-tests.sh -L acceptance).
add_test(NAME acceptance_object_poses_300
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/acceptance/object_poses_300.sh $<TARGET_FILE:hocap> ${HOCAP_TEST_DATA})
set_tests_properties(acceptance_object_poses_300 PROPERTIES LABELS acceptance TIMEOUT 1800 RESOURCE_LOCK acc300)
add_test(NAME acceptance_hands_300
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/acceptance/hands_300.sh $<TARGET_FILE:hocap> ${HOCAP_TEST_DATA})
set_tests_properties(acceptance_hands_300 PROPERTIES LABELS acceptance TIMEOUT 1800 RESOURCE_LOCK acc300)
add_test(NAME acceptance_pipeline_300
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/acceptance/pipeline_300.sh $<TARGET_FILE:hocap> ${HOCAP_TEST_DATA})
set_tests_properties(acceptance_pipeline_300 PROPERTIES LABELS acceptance TIMEOUT 3600 RESOURCE_LOCK acc300)

# No Qt5 library may be linked into any of our binaries (VTK and PCL pull Qt5 onto the disk).
# Every layout name in core/io/layout_paths.h only: a second spelling of a file's name is refused.
add_test(NAME test_layout_paths_in_one_place COMMAND ${HOCAP_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_layout_paths.py ${CMAKE_SOURCE_DIR})
add_test(NAME test_layout_paths_check_finds_one COMMAND ${HOCAP_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_layout_paths.py ${CMAKE_SOURCE_DIR} --self)
# Poses in core headers are named by their frames (world_from_object), never a bare `pose`.
add_test(NAME test_pose_names COMMAND ${HOCAP_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_pose_names.py ${CMAKE_SOURCE_DIR})
add_test(NAME test_pose_names_check_finds_one COMMAND ${HOCAP_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_pose_names.py ${CMAKE_SOURCE_DIR} --self)
add_test(NAME test_no_qt5_linked
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_no_qt5.sh ${CMAKE_BINARY_DIR})
set_tests_properties(test_no_qt5_linked PROPERTIES TIMEOUT 120)

# The fixtures and acceptance scripts run the stages too: the build's registry for them as well.
set_tests_properties(fixture_annotated fixture_bad_stretch fixture_story acceptance_object_poses_300 acceptance_hands_300
                     acceptance_pipeline_300 PROPERTIES ENVIRONMENT_MODIFICATION "${HOCAP_TEST_REGISTRY_ENV}")

# The Debian package built, installed by dpkg into its own root, and run from there.
add_test(NAME test_deb_package COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/packaging/test_deb.sh ${CMAKE_BINARY_DIR} ${HOCAP_TEST_DATA}/deb ${PROJECT_VERSION})
set_tests_properties(test_deb_package PROPERTIES TIMEOUT 600 LABELS packaging)
