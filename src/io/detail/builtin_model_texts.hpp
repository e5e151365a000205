// kincal (private): the YAML texts of data/models, compiled into the library by
// cmake/embed_models.cmake.
#pragma once

#include <map>
#include <string>

namespace kincal::detail {

/// Each built-in model's YAML text, keyed by its name (the file's base name).
const std::map<std::string, std::string>& builtinModelTexts();

}  // namespace kincal::detail
