find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per source file under tests/, each linked with the library.
function(kincal_add_test stage name)
  add_executable(${name} ${stage}/${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE kincal::kincal kincal_test_support GTest::gtest_main
                        kincal_warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "KINCAL_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

add_library(kincal_test_support STATIC test_support.cpp)
target_link_libraries(kincal_test_support PUBLIC kincal::kincal GTest::gtest)
# PRIVATE: only test_support.cpp knows the paths (sourcePath, cliPath), so that the tests'
# objects do not depend on where the tree is, and a compiler cache serves every clone.
target_compile_definitions(kincal_test_support PRIVATE
  KINCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  KINCAL_CLI_PATH="$<TARGET_FILE:kincal_cli>")
target_include_directories(kincal_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# Core mathematics
kincal_add_test(model elementary_transform_test)
kincal_add_test(model jacobian_test)
kincal_add_test(model joint_error_basis_test)
kincal_add_test(model joint_errors_test)
kincal_add_test(io urdf_gravity_test)
kincal_add_test(identify identifiability_test)
kincal_add_test(identify joint_error_selection_test)
kincal_add_test(identify joint_error_seeds_test)
kincal_add_test(identify levenberg_marquardt_test)
kincal_add_test(campaign simulation_test)
kincal_add_test(measure error_statistics_test)
kincal_add_test(identify observability_test)
kincal_add_test(campaign pose_planning_test)
kincal_add_test(campaign planning_comparison_test)
kincal_add_test(deploy inverse_kinematics_test)
kincal_add_test(deploy compensation_test)
kincal_add_test(deploy joint_error_compensation_test)
kincal_add_test(identify uncertainty_test)
kincal_add_test(identify cross_validation_test)
kincal_add_test(identify model_selection_test)
kincal_add_test(identify map_calibration_test)
kincal_add_test(identify frame_registration_test)
kincal_add_test(identify orientation_frame_test)
kincal_add_test(identify variance_components_test)
kincal_add_test(identify setup_diagnosis_test)
kincal_add_test(identify plausibility_test)
kincal_add_test(identify ceres_calibration_test)
kincal_add_test(campaign monte_carlo_test)
# The counting operator new of the benchmarks, shared.
kincal_add_test(identify allocation_test ${PROJECT_SOURCE_DIR}/bench/allocation_counter.cpp)
target_include_directories(allocation_test PRIVATE ${PROJECT_SOURCE_DIR}/bench)
kincal_add_test(measure measurement_model_test)
kincal_add_test(measure constraint_residuals_test)
kincal_add_test(measure constraint_compliance_test)
kincal_add_test(measure constraint_fit_quality_test)
kincal_add_test(identify constraint_calibration_test)
kincal_add_test(identify constraint_compliance_calibration_test)
kincal_add_test(identify constraint_validation_test)
kincal_add_test(identify constraint_selection_test)
kincal_add_test(campaign constraint_simulation_test)
kincal_add_test(io socket_data_test)
kincal_add_test(report constraint_report_test)
kincal_add_test(identify numerical_robustness_test)

# Files and models
kincal_add_test(io model_yaml_test)
kincal_add_test(io measurement_csv_test)
kincal_add_test(io builtin_models_test)
kincal_add_test(io builtin_models_more_test)
kincal_add_test(model model_lint_test)
kincal_add_test(io atomic_file_test)
kincal_add_test(io program_csv_test)
kincal_add_test(io robot_program_urscript_test)
kincal_add_test(io robot_program_rapid_test)
kincal_add_test(io robot_program_krl_test)
kincal_add_test(io robot_program_fanuc_test)
kincal_add_test(io program_csv_conventions_test)
kincal_add_test(io robot_program_files_test)
kincal_add_test(io urdf_test)
kincal_add_test(report parameter_table_test)
kincal_add_test(report gnuplot_figure_test)
kincal_add_test(io urdf_patch_test)
kincal_add_test(io ur_calibration_test)
target_link_libraries(urdf_patch_test PRIVATE urdfdom::urdfdom_model)
kincal_add_test(io umbrella_header_test)

# End to end
kincal_add_test(identify calibration_recovery_test)
kincal_add_test(cli cli_test)
kincal_add_test(cli cli_calibrate_test)
kincal_add_test(cli cli_report_verdict_test)
kincal_add_test(cli cli_ur_calibration_test)
kincal_add_test(cli cli_constraints_test)
kincal_add_test(cli bad_input_corpus_test)
kincal_add_test(campaign study_test)
kincal_add_test(campaign selection_comparison_test)

# The shared Levenberg-Marquardt loop and the prior's rows: internal headers of src/.
kincal_add_test(identify levenberg_marquardt_loop_test)
target_include_directories(levenberg_marquardt_loop_test PRIVATE ${PROJECT_SOURCE_DIR}/src)

# The stage check (cmake/check_stages.cmake): passes on the tree, fails on a tree with a
# deliberate upward include.
add_test(NAME stage_check_passes_on_the_tree
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
                 -P ${PROJECT_SOURCE_DIR}/cmake/check_stages.cmake)
add_test(NAME stage_check_refuses_an_upward_include
         COMMAND ${CMAKE_COMMAND} -DCHECK=${PROJECT_SOURCE_DIR}/cmake/check_stages.cmake
                 -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/data/stage_check/upward
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/stage_check_refuses.cmake)

# The documentation checks (tests/docs/): docs/architecture.md lists every public header; the
# self-test runs the check on a tree with an unlisted header and passes only when it is refused.
add_test(NAME docs_header_index_lists_every_header
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_header_index.cmake)
add_test(NAME docs_header_index_refuses_an_unlisted_header
         COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/docs/data/unlisted_header
                 -DSCRIPT=${CMAKE_CURRENT_SOURCE_DIR}/docs/check_header_index.cmake
                 "-DEXPECTED=the public header include/kincal/model/robot.hpp is not listed"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/docs/expect_failure.cmake)

# The README's map of the documentation links every page of docs/.
add_test(NAME docs_readme_links_every_page
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_docs_map.cmake)

# The header examples (tests/docs/header_examples.py): every `// Example:` block of a public
# header's opening comment, wrapped in a function and compiled syntax-only (one translation unit,
# a few seconds); the self-test passes only when a broken example is refused at its own line.
# Not in the sanitizer build: it compiles nothing it runs.
find_program(KINCAL_DOCS_PYTHON NAMES python3)
if(KINCAL_DOCS_PYTHON AND NOT KINCAL_SANITIZE)
  set(kincal_example_flags
      --compiler ${CMAKE_CXX_COMPILER}
      "--includes=$<JOIN:$<TARGET_PROPERTY:kincal,INTERFACE_INCLUDE_DIRECTORIES>,|>"
      "--defines=$<JOIN:$<TARGET_PROPERTY:kincal,INTERFACE_COMPILE_DEFINITIONS>,|>")
  add_test(NAME docs_header_examples_compile
           COMMAND ${KINCAL_DOCS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/docs/header_examples.py
                   --root ${PROJECT_SOURCE_DIR} ${kincal_example_flags}
                   --out ${CMAKE_CURRENT_BINARY_DIR}/docs/header_examples)
  add_test(NAME docs_header_examples_refuse_a_broken_example
           COMMAND ${KINCAL_DOCS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/docs/header_examples.py
                   --root ${CMAKE_CURRENT_SOURCE_DIR}/docs/data/broken_example
                   ${kincal_example_flags}
                   --out ${CMAKE_CURRENT_BINARY_DIR}/docs/broken_example)
  set_tests_properties(docs_header_examples_refuse_a_broken_example PROPERTIES
                       PASS_REGULAR_EXPRESSION "model/robot\\.hpp:5:[0-9]+: error: [^\n]*noSuchFunction")
endif()

# The README's shell blocks (tests/docs/readme_blocks.sh) run in a scratch folder with the
# program just built first on PATH; blocks marked <!-- readme-test: skip (...) --> (set-up) are
# left out. The self-test passes only when a failing block is reported at its line.
if(NOT KINCAL_SANITIZE)
  add_test(NAME docs_readme_shell_blocks_run
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docs/readme_blocks.sh
                   ${PROJECT_SOURCE_DIR}/README.md $<TARGET_FILE:kincal_cli> ${PROJECT_SOURCE_DIR})
  add_test(NAME docs_readme_shell_blocks_report_a_failing_block
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docs/readme_blocks.sh
                   ${CMAKE_CURRENT_SOURCE_DIR}/docs/data/failing_readme.md
                   $<TARGET_FILE:kincal_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(docs_readme_shell_blocks_report_a_failing_block PROPERTIES
                       PASS_REGULAR_EXPRESSION "failing_readme\\.md:12: this shell block failed \\(exit 2\\)")
  set_tests_properties(docs_readme_shell_blocks_run PROPERTIES TIMEOUT 900)
endif()

# The figures the documents quote for the worked examples (scripts/doc_numbers.py): computed by
# running the examples, and compared with the <!--n:KEY-->VALUE<!--/n--> marks of the documents.
if(KINCAL_DOCS_PYTHON AND NOT KINCAL_SANITIZE)
  add_test(NAME docs_numbers_match_the_runs
           COMMAND ${KINCAL_DOCS_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/doc_numbers.py
                   --kincal $<TARGET_FILE:kincal_cli> --check)
  set_tests_properties(docs_numbers_match_the_runs PROPERTIES TIMEOUT 300)
endif()
