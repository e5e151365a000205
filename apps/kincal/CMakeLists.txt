# The command-line program: the only place that knows about argv.
add_executable(kincal_cli
  main.cpp
  cli_support.cpp
  progress_bar.cpp
  command_models.cpp
  command_simulate.cpp
  command_analyze.cpp
  command_calibrate.cpp
  command_diagnose.cpp
  constraint_calibrate.cpp
  constraint_simulate.cpp
  constraint_plan.cpp
  command_evaluate.cpp
  command_study.cpp
  command_compensate.cpp
  command_plan.cpp
)
set_target_properties(kincal_cli PROPERTIES OUTPUT_NAME kincal)
target_link_libraries(kincal_cli PRIVATE kincal::kincal CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json
                      kincal_warnings)
install(TARGETS kincal_cli RUNTIME DESTINATION bin)
