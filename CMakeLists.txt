cmake_minimum_required(VERSION 3.20)
project(kincal VERSION 0.1.0 LANGUAGES CXX)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_BINARY_DIR)
  message(FATAL_ERROR "Build kincal out of the source tree: cmake -S . -B build")
endif()

option(KINCAL_BUILD_TESTS "Build the GoogleTest suite" ON)
option(KINCAL_BUILD_BENCHMARKS "Build the Google Benchmark suite" ON)
option(KINCAL_WERROR "Treat warnings as errors" OFF)
option(KINCAL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(KINCAL_FUZZ "Build the libFuzzer harnesses (needs clang)" OFF)
option(KINCAL_WITH_CERES "Build the Ceres Solver comparator (calibrateWithCeres, --solver ceres)" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# A compiler cache when the machine has one (Debian's ccache, installed by scripts/install-deps.sh):
# paths taken relative to the source tree, and the build folder left out of the key of builds
# with debug information (the sanitizer and fuzzing builds), so that two clones or build folders
# share it. (The debug information of a cached object may then name another clone's folder.)
option(KINCAL_CCACHE "Compile through ccache when it is installed" ON)
find_program(KINCAL_CCACHE_PROGRAM ccache)
if(KINCAL_CCACHE AND KINCAL_CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${CMAKE_SOURCE_DIR}
                                  CCACHE_NOHASHDIR=1 ${KINCAL_CCACHE_PROGRAM})
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(urdfdom REQUIRED)
# LAPACK (Debian: OpenBLAS's) through its C interface LAPACKE, for the singular values of the
# identifiability analysis.
find_package(LAPACK REQUIRED)
find_path(LAPACKE_INCLUDE_DIR lapacke.h REQUIRED)
find_library(LAPACKE_LIBRARY lapacke REQUIRED)
if(KINCAL_WITH_CERES)
  find_package(Ceres REQUIRED)
endif()

add_library(kincal_warnings INTERFACE)
target_compile_options(kincal_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       $<$<BOOL:${KINCAL_WERROR}>:-Werror>)
if(KINCAL_SANITIZE)
  target_compile_options(kincal_warnings INTERFACE -fsanitize=address,undefined
                         -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(kincal_warnings INTERFACE -fsanitize=address,undefined)
endif()

# Built-in robot models: the YAML files of data/models, compiled into the library.
set(KINCAL_BUILTIN_MODELS
  data/models/irb140-paper.yaml
  data/models/irb140.yaml
  data/models/iiwa14.yaml
  data/models/ur5.yaml
  data/models/ur10e.yaml
  data/models/kr6-r900.yaml
  data/models/panda.yaml
  data/models/ur3e.yaml
  data/models/ur5e.yaml
  data/models/ur16e.yaml
  data/models/ur3.yaml
  data/models/ur10.yaml
)
set(KINCAL_BUILTIN_CPP ${CMAKE_CURRENT_BINARY_DIR}/builtin_models_data.cpp)
string(REPLACE ";" "|" KINCAL_BUILTIN_MODELS_ARG "${KINCAL_BUILTIN_MODELS}")
add_custom_command(
  OUTPUT ${KINCAL_BUILTIN_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${KINCAL_BUILTIN_CPP} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}
          -DMODELS=${KINCAL_BUILTIN_MODELS_ARG} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_models.cmake
  DEPENDS ${KINCAL_BUILTIN_MODELS} cmake/embed_models.cmake
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  COMMENT "Embedding built-in robot models"
  VERBATIM)

add_library(kincal
  src/input_error.cpp
  src/random.cpp
  src/model/units.cpp
  src/model/elementary_transform.cpp
  src/model/kinematic_model.cpp
  src/model/forward_kinematics.cpp
  src/model/jacobian.cpp
  src/model/gravity_torque.cpp
  src/model/joint_error_basis.cpp
  src/model/joint_errors.cpp
  src/model/joint_error_evaluator.cpp
  src/measure/measurement.cpp
  src/model/orientation.cpp
  src/measure/error_statistics.cpp
  src/identify/column_scaling.cpp
  src/identify/detail/lapack_singular_values.cpp
  src/identify/identifiability.cpp
  src/identify/identifiability_report.cpp
  src/identify/levenberg_marquardt.cpp
  src/identify/detail/problem_setup.cpp
  src/measure/robust_loss.cpp
  src/measure/measurement_residuals.cpp
  src/measure/suspicious_measurements.cpp
  src/measure/fit_quality.cpp
  src/measure/constraint_measurement.cpp
  src/measure/constraint_residuals.cpp
  src/measure/constraint_metrics.cpp
  src/measure/constraint_fit_quality.cpp
  src/identify/constraint_identifiability.cpp
  src/identify/constraint_calibration.cpp
  src/identify/constraint_validation.cpp
  src/identify/constraint_selection.cpp
  src/identify/constraint_pipeline.cpp
  src/identify/constraint_workflow.cpp
  src/identify/calibration_pipeline.cpp
  src/identify/calibration_workflow.cpp
  src/identify/workflow_log.cpp
  src/identify/prior_widths.cpp
  src/identify/plausibility.cpp
  src/identify/ceres_calibration.cpp
  src/campaign/monte_carlo.cpp
  src/campaign/simulation.cpp
  src/campaign/constraint_simulation.cpp
  src/campaign/socket_planning.cpp
  src/deploy/inverse_kinematics.cpp
  src/deploy/compensation.cpp
  src/identify/observability.cpp
  src/campaign/pose_planning.cpp
  src/campaign/planning_comparison.cpp
  src/model/model_lint.cpp
  src/io/builtin_models.cpp
  src/io/setting_text.cpp
  src/identify/uncertainty.cpp
  src/identify/variance_components.cpp
  src/identify/setup_diagnosis.cpp
  src/identify/cross_validation.cpp
  src/identify/model_selection.cpp
  src/identify/joint_error_selection.cpp
  src/identify/joint_error_summary.cpp
  src/identify/frame_registration.cpp
  src/campaign/selection_comparison.cpp
  src/campaign/study.cpp
  src/io/atomic_file.cpp
  src/io/model_yaml.cpp
  src/io/measurement_csv.cpp
  src/io/urdf.cpp
  src/report/parameter_table.cpp
  src/io/urdf_patch.cpp
  src/io/ur_calibration.cpp
  src/io/detail/xml_spans.cpp
  src/io/program_csv.cpp
  src/io/robot_program.cpp
  src/io/robot_program_urscript.cpp
  src/io/robot_program_krl.cpp
  src/io/robot_program_rapid.cpp
  src/io/robot_program_fanuc.cpp
  src/io/detail/program_text.cpp
  src/io/detail/orientation_columns.cpp
  src/io/detail/csv_reader.cpp
  src/io/detail/chain_rows.cpp
  src/report/gnuplot_figure.cpp
  src/report/study_figures.cpp
  src/io/plan_csv.cpp
  src/report/calibration_report.cpp
  src/report/joint_error_report.cpp
  src/report/constraint_report.cpp
  src/io/detail/json_fields.cpp
  src/io/socket_data.cpp
  src/io/constraint_files.cpp
  ${KINCAL_BUILTIN_CPP}
)
add_library(kincal::kincal ALIAS kincal)
target_compile_features(kincal PUBLIC cxx_std_17)
target_include_directories(kincal PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(kincal PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
                      PRIVATE yaml-cpp fmt::fmt kincal_warnings)
target_link_libraries(kincal PRIVATE urdfdom::urdfdom_model)
target_include_directories(kincal SYSTEM PRIVATE ${LAPACKE_INCLUDE_DIR})
target_link_libraries(kincal PRIVATE ${LAPACKE_LIBRARY} LAPACK::LAPACK)
if(KINCAL_WITH_CERES)
  target_link_libraries(kincal PRIVATE Ceres::ceres)
  target_compile_definitions(kincal PUBLIC KINCAL_HAVE_CERES)
endif()
set_target_properties(kincal PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_subdirectory(apps/kincal)
add_subdirectory(examples)

if(KINCAL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(KINCAL_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
include(cmake/kincal_python.cmake)
if(KINCAL_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(KINCAL_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

include(GNUInstallDirs)
install(TARGETS kincal kincal_warnings EXPORT kincalTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/kincal DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT kincalTargets NAMESPACE kincal:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/kincal)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/kincalConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/kincalConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/kincal)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/kincalConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/kincalConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/kincalConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/kincal)
