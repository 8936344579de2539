# Fuzz harnesses, one per entry point of a data file (see README.md). Two builds of the same
# sources:
# - the default build (gcc): every harness in one driver, `hocap-fuzz-corpus NAME DIR`, run over
#   its committed corpus as a ctest case (regressions: an input that once escaped stays fixed);
# - the `fuzz` preset (clang, HOCAP_FUZZ=ON): one libFuzzer binary per harness with ASan/UBSan,
#   for campaigns (run_campaign.sh).
set(HOCAP_FUZZ_HARNESSES
  npy pickle mano label_npz npz
  json_constraints json_prompts json_labels json_session json_history json_worker
  image tflite tar_gz mesh yaml_meta yaml_intrinsics yaml_extrinsics bag_image)
set(HOCAP_FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)

if(HOCAP_FUZZ)
  foreach(h IN LISTS HOCAP_FUZZ_HARNESSES)
    add_executable(fuzz_${h} fuzz_${h}.cpp fuzz_support.cpp)
    target_link_libraries(fuzz_${h} PRIVATE hocap_fuzz_core hocap_warnings)
    target_include_directories(fuzz_${h} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
  endforeach()
  return()
endif()

# The driver: each harness's LLVMFuzzerTestOneInput renamed so that all live in one binary.
set(table "")
foreach(h IN LISTS HOCAP_FUZZ_HARNESSES)
  set_source_files_properties(fuzz_${h}.cpp PROPERTIES COMPILE_DEFINITIONS "LLVMFuzzerTestOneInput=hocapFuzz_${h}")
  string(APPEND table "HOCAP_FUZZ_HARNESS(${h})\n")
  list(APPEND harness_sources fuzz_${h}.cpp)
endforeach()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/generated/fuzz_harnesses.inc "${table}")
add_executable(hocap-fuzz-corpus corpus_main.cpp fuzz_support.cpp ${harness_sources})
target_compile_definitions(hocap-fuzz-corpus PRIVATE HOCAP_FUZZ_DRIVER)
target_include_directories(hocap-fuzz-corpus PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(hocap-fuzz-corpus PRIVATE hocap_core hocap_warnings)
foreach(h IN LISTS HOCAP_FUZZ_HARNESSES)
  add_test(NAME fuzz_corpus_${h} COMMAND hocap-fuzz-corpus ${h} ${HOCAP_FUZZ_CORPUS}/${h})
  set_tests_properties(fuzz_corpus_${h} PROPERTIES LABELS fuzz TIMEOUT 300)
endforeach()
