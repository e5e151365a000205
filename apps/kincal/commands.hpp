// kincal command line: each subcommand registers its options and returns the function that runs
// it once argv has been parsed.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace kincal::cli {

/// Runs a parsed subcommand; returns the process exit code (see cli_support.hpp).
using CommandRunner = std::function<int()>;

CommandRunner addModelsCommand(CLI::App& app);
CommandRunner addSimulateCommand(CLI::App& app);
CommandRunner addAnalyzeCommand(CLI::App& app);
CommandRunner addCalibrateCommand(CLI::App& app);
CommandRunner addDiagnoseCommand(CLI::App& app);
CommandRunner addEvaluateCommand(CLI::App& app);
CommandRunner addStudyCommand(CLI::App& app);
CommandRunner addCompensateCommand(CLI::App& app);
CommandRunner addPlanCommand(CLI::App& app);

}  // namespace kincal::cli
