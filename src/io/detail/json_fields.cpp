#include "io/detail/json_fields.hpp"

#include <fmt/format.h>

#include <limits>
#include <utility>

#include "kincal/input_error.hpp"

namespace kincal::detail {

JsonField::JsonField(const nlohmann::json* value, std::string path, std::string source)
    : value_(value), path_(std::move(path)), source_(std::move(source)) {}

void JsonField::fail(const std::string& path, const std::string& what) const {
  throw InputError(fmt::format("{}: key '{}' {}", source_, path, what));
}

std::string JsonField::childPath(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

bool JsonField::has(const std::string& key) const {
  return value_->is_object() && value_->contains(key);
}

JsonField JsonField::at(const std::string& key) const {
  if (!value_->is_object()) fail(path_.empty() ? "(top level)" : path_, "is not an object");
  if (!value_->contains(key)) fail(childPath(key), "is missing");
  return JsonField(&value_->at(key), childPath(key), source_);
}

JsonField JsonField::item(size_t i) const {
  if (!value_->is_array() || i >= value_->size()) {
    fail(fmt::format("{}[{}]", path_, i), "is missing (expected an array element)");
  }
  return JsonField(&(*value_)[i], fmt::format("{}[{}]", path_, i), source_);
}

size_t JsonField::size() const { return value_->is_array() ? value_->size() : 0; }

std::vector<std::string> JsonField::keys() const {
  std::vector<std::string> out;
  if (!value_->is_object()) return out;
  for (auto it = value_->begin(); it != value_->end(); ++it) out.push_back(it.key());
  return out;
}

double JsonField::number(const std::string& key) const {
  const JsonField f = at(key);
  if (f.value().is_null()) return std::numeric_limits<double>::infinity();
  if (!f.value().is_number()) fail(f.path(), "is not a number");
  return f.value().get<double>();
}

int JsonField::integer(const std::string& key) const {
  const JsonField f = at(key);
  if (!f.value().is_number_integer()) fail(f.path(), "is not an integer");
  return f.value().get<int>();
}

std::string JsonField::text(const std::string& key) const {
  const JsonField f = at(key);
  if (!f.value().is_string()) fail(f.path(), "is not a string");
  return f.value().get<std::string>();
}

bool JsonField::flag(const std::string& key) const {
  const JsonField f = at(key);
  if (!f.value().is_boolean()) fail(f.path(), "is not true or false");
  return f.value().get<bool>();
}

std::vector<std::string> JsonField::texts(const std::string& key) const {
  const JsonField f = at(key);
  if (!f.value().is_array()) fail(f.path(), "is not an array of strings");
  std::vector<std::string> out;
  for (const nlohmann::json& v : f.value()) {
    if (!v.is_string()) fail(f.path(), "is not an array of strings");
    out.push_back(v.get<std::string>());
  }
  return out;
}

std::vector<double> JsonField::numbers(const std::string& key) const {
  const JsonField f = at(key);
  if (!f.value().is_array()) fail(f.path(), "is not an array of numbers");
  std::vector<double> out;
  for (const nlohmann::json& v : f.value()) {
    if (v.is_null()) {
      out.push_back(std::numeric_limits<double>::quiet_NaN());
    } else if (v.is_number()) {
      out.push_back(v.get<double>());
    } else {
      fail(f.path(), "is not an array of numbers");
    }
  }
  return out;
}

}  // namespace kincal::detail
