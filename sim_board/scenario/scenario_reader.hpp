#pragma once
// Host only: the one reader of scenario files (ERM, PA10 and GIRU alike).  A file is read
// strictly: it must be a regular file of at most kMaxFileBytes holding one JSON document with no
// duplicate key and no number beyond the range of double; each value is then taken through a
// `scenario::Value`, which knows its path and refuses unknown keys, wrong types, out-of-range
// numbers and non-integers where an integer is required.  Every refusal throws scenario::Error
// whose message is "PATH: what", the path in one syntax: `commands[3].word`, `q0[6]`,
// `(top level)` for the document itself, `(file)` for the file.
//
//   const scenario::Value root(scenario::ReadFile(path));
//   root.Keys({"duration_s", "commands"});
//   const double d = root["duration_s"].Number(0.01, 3600.0);
//   const scenario::Value cmds = root["commands"];
//   for (size_t i = 0; i < cmds.Size(0, 1000); ++i) cmds[i]["word"].String();
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

namespace scenario {

constexpr size_t kMaxFileBytes = 16u << 20;

struct Error : std::runtime_error {
  Error(const std::string& path, const std::string& what);
  std::string path;
  std::string message;  // "PATH: what" (also what())
};

// The JSON document in a file / in a text, read strictly (see above).
nlohmann::json ReadFile(const std::string& file);
nlohmann::json ParseText(const std::string& text);

// A value of the document and its path.  Holds a reference: the document must outlive it.
class Value {
 public:
  explicit Value(const nlohmann::json& j, std::string path = "") : j_(&j), path_(std::move(path)) {}

  const std::string& path() const { return path_; }
  const nlohmann::json& json() const { return *j_; }
  [[noreturn]] void Fail(const std::string& what) const;

  // Objects: Keys() requires an object with no key outside `allowed`; [key] requires the key.
  void Keys(std::initializer_list<const char*> allowed) const;
  bool Has(const char* key) const;
  Value operator[](const char* key) const;

  // Arrays: Size() requires an array of min..max elements and returns its size.
  size_t Size(size_t min, size_t max) const;
  Value operator[](size_t i) const;
  // For literals: v[0] would otherwise be ambiguous with v[(const char*)0].
  Value operator[](int i) const { return (*this)[static_cast<size_t>(i < 0 ? SIZE_MAX : static_cast<size_t>(i))]; }

  // Scalars.  Number: finite, in [lo, hi].  Integer: a whole number in [lo, hi] (2 and 2.0
  // alike; 2.5 and 1e23 refused).
  double Number(double lo, double hi) const;
  int64_t Integer(int64_t lo, int64_t hi) const;
  bool Bool() const;
  std::string String() const;
  // The index in `names` of this string value; refused (listing them) if it is none of them.
  size_t OneOf(std::initializer_list<const char*> names) const;
  // An array of exactly n numbers in [lo, hi] into out[0..n).
  void Numbers(size_t n, double lo, double hi, double* out) const;
  // A rotation matrix as 3 rows of 3 numbers, row-major into R[0..9): refused unless
  // orthonormal with determinant +1 to 1e-6 (a frame, not a reflection or a scaling).
  void Rotation(double* R) const;

  // Optional members: the default when the key is absent, else as above.
  double Number(const char* key, double lo, double hi, double def) const;
  int64_t Integer(const char* key, int64_t lo, int64_t hi, int64_t def) const;
  bool Bool(const char* key, bool def) const;

 private:
  const nlohmann::json* j_;
  std::string path_;
};

}  // namespace scenario
