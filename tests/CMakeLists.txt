find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per source file under tests/, each linked with the library.
function(kincal_add_test name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE kincal::kincal kincal_test_support GTest::gtest_main
                        kincal_warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "KINCAL_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

add_library(kincal_test_support STATIC test_support.cpp)
target_link_libraries(kincal_test_support PUBLIC kincal::kincal GTest::gtest)
target_compile_definitions(kincal_test_support PUBLIC
  KINCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  KINCAL_CLI_PATH="$<TARGET_FILE:kincal_cli>")
target_include_directories(kincal_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# Core mathematics
kincal_add_test(elementary_transform_test)
kincal_add_test(jacobian_test)
kincal_add_test(identifiability_test)
kincal_add_test(levenberg_marquardt_test)
kincal_add_test(simulation_test)
kincal_add_test(error_statistics_test)
kincal_add_test(observability_test)
kincal_add_test(pose_planning_test)
kincal_add_test(planning_comparison_test)
kincal_add_test(inverse_kinematics_test)
kincal_add_test(compensation_test)
kincal_add_test(uncertainty_test)
kincal_add_test(cross_validation_test)
kincal_add_test(frame_registration_test)
kincal_add_test(ceres_calibration_test)
kincal_add_test(monte_carlo_test)
kincal_add_test(allocation_test)
kincal_add_test(measurement_model_test)
kincal_add_test(numerical_robustness_test)

# Files and models
kincal_add_test(model_yaml_test)
kincal_add_test(measurement_csv_test)
kincal_add_test(builtin_models_test)
kincal_add_test(builtin_models_more_test)
kincal_add_test(model_lint_test)
kincal_add_test(atomic_file_test)
kincal_add_test(program_csv_test)
kincal_add_test(urdf_test)
kincal_add_test(parameter_table_test)
kincal_add_test(gnuplot_figure_test)

# End to end
kincal_add_test(calibration_recovery_test)
kincal_add_test(cli_test)
kincal_add_test(cli_calibrate_test)
kincal_add_test(bad_input_corpus_test)
kincal_add_test(study_test)
