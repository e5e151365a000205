#include "kincal/io/builtin_models.hpp"

#include <filesystem>
#include <string>
#include <vector>

#include "io/detail/builtin_model_texts.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/model_yaml.hpp"

namespace kincal {
namespace {

std::string knownNames() {
  std::string list;
  for (const std::string& name : builtinModelNames()) list += (list.empty() ? "" : ", ") + name;
  return list;
}

const std::string* findText(const std::string& name) {
  const auto& texts = detail::builtinModelTexts();
  const auto found = texts.find(name);
  return found == texts.end() ? nullptr : &found->second;
}

}  // namespace

std::vector<std::string> builtinModelNames() {
  std::vector<std::string> names;
  for (const auto& entry : detail::builtinModelTexts()) names.push_back(entry.first);
  return names;  // sorted: the texts are a std::map
}

std::string builtinModelYaml(const std::string& name) {
  const std::string* text = findText(name);
  if (text == nullptr) {
    throw InputError("unknown built-in model '" + name + "'; built-in models: " + knownNames());
  }
  return *text;
}

KinematicModel builtinModel(const std::string& name) {
  return parseModelYaml(builtinModelYaml(name), "builtin:" + name);
}

KinematicModel loadModel(const std::string& name_or_path) {
  std::error_code error;
  if (std::filesystem::is_regular_file(name_or_path, error)) return readModelYaml(name_or_path);
  if (findText(name_or_path) != nullptr) return builtinModel(name_or_path);
  throw InputError("unknown robot '" + name_or_path +
                   "': not a file and not a built-in model; built-in models: " + knownNames());
}

}  // namespace kincal
