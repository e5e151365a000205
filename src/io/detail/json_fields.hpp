// kincal (private): reading a JSON document whose keys a reader requires, with errors that name
// the key by its whole path ("calibration.parameters") and what was expected there.
//
//   const JsonField doc{&document, "", "the JSON of kincal calibrate --sockets"};
//   const std::string status = doc.at("calibration").text("status");
//   if (doc.has("test")) {
//     const double mean_mm = doc.at("test").at("after").number("consistency_mm");
//   }
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace kincal::detail {

/// A value inside a document, with the path that leads to it.
class JsonField {
 public:
  /// `source` says which document it is in the error messages.
  JsonField(const nlohmann::json* value, std::string path, std::string source);

  /// True when the value is an object holding `key` (null values count as present).
  bool has(const std::string& key) const;
  /// The value at `key`; throws InputError "source: missing key 'path.key'" when absent.
  JsonField at(const std::string& key) const;
  /// The `i`-th element of an array; throws InputError when this is not an array or too short.
  JsonField item(size_t i) const;
  /// Number of elements of an array (0 for an absent or non-array value).
  size_t size() const;
  /// Keys of an object, in the document's order.
  std::vector<std::string> keys() const;

  /// The number at `key`; null (an infinite value in kincal's JSON) reads as +infinity.
  double number(const std::string& key) const;
  /// The integer at `key`.
  int integer(const std::string& key) const;
  /// The string at `key`.
  std::string text(const std::string& key) const;
  /// The boolean at `key`.
  bool flag(const std::string& key) const;
  /// The array of strings at `key`.
  std::vector<std::string> texts(const std::string& key) const;
  /// The array of numbers at `key` (null elements read as NaN).
  std::vector<double> numbers(const std::string& key) const;

  const nlohmann::json& value() const { return *value_; }
  const std::string& path() const { return path_; }

 private:
  [[noreturn]] void fail(const std::string& path, const std::string& what) const;
  std::string childPath(const std::string& key) const;

  const nlohmann::json* value_;
  std::string path_;
  std::string source_;
};

}  // namespace kincal::detail
