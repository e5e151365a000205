// kincal models: the built-in robot models.
#include <fmt/core.h>

#include <memory>

#include "cli_support.hpp"
#include "commands.hpp"
#include "kincal/io/builtin_models.hpp"
#include "kincal/model/model_lint.hpp"

namespace kincal::cli {
namespace {

struct ModelsOptions {
  std::string show;
  bool lint = false;
};

int runModels(const ModelsOptions& o) {
  if (!o.show.empty()) {
    const KinematicModel model = loadModelForCli(o.show);
    if (!o.lint) fmt::print("{}", builtinModelYaml(model.name));
    return kExitOk;
  }
  fmt::print("{:<16} {:>6} {:>10}  {}\n", "name", "joints", "parameters", "description");
  for (const std::string& name : builtinModelNames()) {
    const KinematicModel model = builtinModel(name);
    fmt::print("{:<16} {:>6} {:>10}  {}\n", name, jointCount(model), parameterCount(model),
               model.description);
    if (o.lint) {
      for (const LintWarning& w : lintModel(model)) fmt::print("{:<16} lint: {}\n", "", w.message);
    }
  }
  return kExitOk;
}

}  // namespace

CommandRunner addModelsCommand(CLI::App& app) {
  auto options = std::make_shared<ModelsOptions>();
  CLI::App* sub = app.add_subcommand("models", "List the built-in robot models");
  sub->add_option("--show", options->show, "Print the YAML of a built-in model");
  sub->add_flag("--lint", options->lint, "Also print the model lint's warnings");
  return [options] { return runModels(*options); };
}

}  // namespace kincal::cli
