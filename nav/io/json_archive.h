#pragma once
/// JSON binding for parameter structs through their Serialize visitor (Drake's name-value
/// pattern). A struct lists its fields once:
///
///   struct Foo {
///     double speed_mps{2.0};            ///< ...
///     std::vector<Bar> bars;            ///< nested structs, vectors, optionals, enums work
///     template <class A> void Serialize(A* a) { a->Visit("speed_mps", &speed_mps); ... }
///     void Validate() const;            ///< throws std::invalid_argument naming the field
///   };
///
/// Reading: unknown keys are errors, a missing key keeps the in-class default, a wrong type is an
/// error naming the field path ("rocks.coverage: expected a number, got string"). Nothing is
/// silently fixed. Writing emits every field, defaults included (the "resolved" config).
/// Enums bind by name through an ADL function `EnumNames(T)` returning pairs {value, "name"}.
///
/// This header is generic (no nav types) and lives in nav's io target because nav/ is the
/// project's pure core that every other module may depend on.
#include <nlohmann/json.hpp>

#include <Eigen/Core>
#include <array>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace rover::nav::io {

namespace internal {

template <class T, class = void>
struct HasSerialize : std::false_type {};
template <class T>
struct HasSerialize<T, std::void_t<decltype(std::declval<T&>().Serialize(
                           static_cast<void*>(nullptr)))>> : std::true_type {};

template <class T>
struct IsVector : std::false_type {};
template <class T, class A>
struct IsVector<std::vector<T, A>> : std::true_type {};

template <class T>
struct IsStdArray : std::false_type {};
template <class T, std::size_t N>
struct IsStdArray<std::array<T, N>> : std::true_type {};

template <class T>
struct IsOptional : std::false_type {};
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};

template <class T>
struct IsEigenVector : std::false_type {};
template <class S, int N>
struct IsEigenVector<Eigen::Matrix<S, N, 1>> : std::bool_constant<(N > 0)> {};

inline std::string TypeName(const nlohmann::json& j) { return j.type_name(); }

inline std::string Join(const std::string& path, const std::string& name) {
  return path.empty() ? name : path + "." + name;
}

}  // namespace internal

class JsonReader;
template <class T>
void ReadValue(const nlohmann::json& j, const std::string& path, T* value);

/// Visits the fields of one JSON object; records which keys were consumed.
class JsonReader {
 public:
  /// @throws std::invalid_argument when `object` is not a JSON object.
  JsonReader(const nlohmann::json& object, std::string path)
      : object_(object), path_(std::move(path)) {
    if (!object_.is_object()) {
      throw std::invalid_argument((path_.empty() ? std::string("top level") : path_) +
                                  ": expected an object, got " + object_.type_name());
    }
  }

  template <class T>
  void Visit(const char* name, T* value) {
    names_.push_back(name);
    const auto it = object_.find(name);
    if (it == object_.end()) return;  // missing keeps the default
    ReadValue(*it, internal::Join(path_, name), value);
  }

  /// @throws std::invalid_argument for the first key that no Visit() asked for.
  void RejectUnknownKeys() const {
    for (const auto& [key, unused] : object_.items()) {
      bool known = false;
      for (const auto& n : names_) known = known || n == key;
      if (known) continue;
      std::string allowed;
      for (const auto& n : names_) allowed += (allowed.empty() ? "" : ", ") + n;
      throw std::invalid_argument(internal::Join(path_, key) + ": unknown key (allowed: " +
                                  allowed + ")");
    }
  }

 private:
  const nlohmann::json& object_;
  std::string path_;
  std::vector<std::string> names_;
};

template <class T>
void ReadValue(const nlohmann::json& j, const std::string& path, T* value) {
  using internal::TypeName;
  if constexpr (std::is_same_v<T, bool>) {
    if (!j.is_boolean()) throw std::invalid_argument(path + ": expected true or false, got " + TypeName(j));
    *value = j.get<bool>();
  } else if constexpr (std::is_integral_v<T>) {
    if (j.is_number_integer()) {
      *value = j.get<T>();
    } else if (j.is_number_float() && j.get<double>() == static_cast<double>(static_cast<long long>(j.get<double>()))) {
      *value = static_cast<T>(j.get<double>());
    } else {
      throw std::invalid_argument(path + ": expected an integer, got " +
                                  (j.is_number() ? j.dump() : TypeName(j)));
    }
  } else if constexpr (std::is_floating_point_v<T>) {
    if (!j.is_number()) throw std::invalid_argument(path + ": expected a number, got " + TypeName(j));
    *value = j.get<T>();
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!j.is_string()) throw std::invalid_argument(path + ": expected a string, got " + TypeName(j));
    *value = j.get<std::string>();
  } else if constexpr (std::is_same_v<T, nlohmann::json>) {
    *value = j;
  } else if constexpr (std::is_enum_v<T>) {
    const auto& names = EnumNames(T{});
    std::string allowed;
    for (const auto& [v, n] : names) allowed += (allowed.empty() ? "" : ", ") + std::string(n);
    if (!j.is_string()) throw std::invalid_argument(path + ": expected one of " + allowed + ", got " + j.dump());
    const std::string s = j.get<std::string>();
    for (const auto& [v, n] : names) {
      if (s == n) {
        *value = v;
        return;
      }
    }
    throw std::invalid_argument(path + ": expected one of " + allowed + ", got \"" + s + "\"");
  } else if constexpr (internal::IsOptional<T>::value) {
    if (j.is_null()) {
      value->reset();
      return;
    }
    typename T::value_type inner{};
    if (value->has_value()) inner = **value;
    ReadValue(j, path, &inner);
    *value = std::move(inner);
  } else if constexpr (internal::IsVector<T>::value) {
    if (!j.is_array()) throw std::invalid_argument(path + ": expected an array, got " + TypeName(j));
    T out(j.size());
    for (std::size_t i = 0; i < j.size(); ++i)
      ReadValue(j[i], path + "[" + std::to_string(i) + "]", &out[i]);
    *value = std::move(out);
  } else if constexpr (internal::IsStdArray<T>::value) {
    if (!j.is_array() || j.size() != value->size())
      throw std::invalid_argument(path + ": expected an array of " + std::to_string(value->size()) +
                                  " values, got " + j.dump());
    for (std::size_t i = 0; i < value->size(); ++i)
      ReadValue(j[i], path + "[" + std::to_string(i) + "]", &(*value)[i]);
  } else if constexpr (internal::IsEigenVector<T>::value) {
    if (!j.is_array() || static_cast<int>(j.size()) != value->size())
      throw std::invalid_argument(path + ": expected an array of " + std::to_string(value->size()) +
                                  " numbers, got " + j.dump());
    for (int i = 0; i < value->size(); ++i)
      ReadValue(j[i], path + "[" + std::to_string(i) + "]", &(*value)[i]);
  } else {
    JsonReader reader(j, path);
    value->Serialize(&reader);
    reader.RejectUnknownKeys();
  }
}

/// Writes every field of a struct (defaults included) as a JSON object.
class JsonWriter {
 public:
  template <class T>
  void Visit(const char* name, const T* value) {
    // optionals that are empty are written as null so the resolved config names every field
    object_[name] = ToJson(*value);
  }
  template <class T>
  static nlohmann::json ToJson(const T& value) {
    if constexpr (std::is_same_v<T, bool> || std::is_arithmetic_v<T> ||
                  std::is_same_v<T, std::string> || std::is_same_v<T, nlohmann::json>) {
      return value;
    } else if constexpr (std::is_enum_v<T>) {
      for (const auto& [v, n] : EnumNames(T{}))
        if (v == value) return n;
      return nullptr;
    } else if constexpr (internal::IsOptional<T>::value) {
      return value.has_value() ? ToJson(*value) : nlohmann::json(nullptr);
    } else if constexpr (internal::IsVector<T>::value || internal::IsStdArray<T>::value) {
      nlohmann::json a = nlohmann::json::array();
      for (const auto& e : value) a.push_back(ToJson(e));
      return a;
    } else if constexpr (internal::IsEigenVector<T>::value) {
      nlohmann::json a = nlohmann::json::array();
      for (int i = 0; i < value.size(); ++i) a.push_back(value[i]);
      return a;
    } else {
      JsonWriter w;
      const_cast<T&>(value).Serialize(&w);
      return w.object_;
    }
  }
  template <class T>
  void Visit(const char* name, T* value) {
    Visit(name, static_cast<const T*>(value));
  }

 private:
  nlohmann::json object_ = nlohmann::json::object();
};

/// Reads a struct from JSON, rejects unknown keys, then runs its Validate() when it has one.
/// @throws std::invalid_argument "field.path: what is wrong".
template <class T>
T FromJson(const nlohmann::json& j, const T& defaults = T{}) {
  T value = defaults;
  ReadValue(j, "", &value);
  if constexpr (requires(const T& t) { t.Validate(); }) value.Validate();
  return value;
}

template <class T>
nlohmann::json ToJson(const T& value) {
  return JsonWriter::ToJson(value);
}

/// Parses a JSON file. @throws std::runtime_error "path: cannot be read" or
/// "path: not valid JSON: <parser message>".
inline nlohmann::json ParseJsonFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    return nlohmann::json::parse(ss.str());
  } catch (const nlohmann::json::parse_error& e) {
    throw std::runtime_error(path + ": not valid JSON: " + e.what());
  }
}

/// Loads and validates a struct from a JSON file; every error message starts with the path.
template <class T>
T LoadJsonFile(const std::string& path, const T& defaults = T{}) {
  const nlohmann::json j = ParseJsonFile(path);
  try {
    return FromJson<T>(j, defaults);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
}

}  // namespace rover::nav::io
