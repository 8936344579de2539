# Tests of core/synth.
hocap_add_qtest(test_standin_hand SOURCES test_standin_hand.cpp)

# Short synthetic recordings, made once per run and shared: two with the same seed (to check
# determinism) and a clean one (exact depth).
add_test(NAME fixture_synth
  COMMAND bash -c "rm -rf synth_a synth_b synth_clean && \
$<TARGET_FILE:hocap> synth --out synth_a --frames 30 --seed 5 --objects 2 --threads 2 && \
$<TARGET_FILE:hocap> synth --out synth_b --frames 30 --seed 5 --objects 2 --threads 1 && \
$<TARGET_FILE:hocap> synth --out synth_clean --frames 8 --seed 2 --objects 3 --noise clean"
  WORKING_DIRECTORY ${HOCAP_TEST_DATA})
set_tests_properties(fixture_synth PROPERTIES FIXTURES_SETUP synth TIMEOUT 600)
file(MAKE_DIRECTORY ${HOCAP_TEST_DATA})
hocap_add_qtest(test_synth_world SOURCES test_synth_world.cpp FIXTURES synth LIBS opencv_imgproc)
