// Options structs to and from JSON, derived from their field declarations
// (core/fields.h): one key per field, nested groups as objects, enums by
// name, an unset optional as null. Header-only; the includer links
// nlohmann_json.
#pragma once

#include <string>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "robohop/core/error.h"
#include "robohop/core/fields.h"

namespace robohop::fields {

namespace detail {

template <class J>
class JsonWriter {
 public:
  explicit JsonWriter(J& out) : out_(out) {}
  template <class T>
  void operator()(T& member, const Spec& spec) {
    out_[spec.name] = Value(member);
  }
  // A list as an array of its items' values.
  template <class T>
  static J Value(const T& v) {
    if constexpr (kIsList<T>) {
      J list = J::array();
      for (const auto& x : v) list.push_back(Value(static_cast<typename ListOf<T>::element>(x)));
      return list;
    } else if constexpr (IsOptional<T>::value) {
      return v ? Value(*v) : J(nullptr);
    } else if constexpr (std::is_enum_v<T>) {
      return J(NameOf(v));
    } else {
      return J(v);
    }
  }
  template <class S>
  void Group(const char* name, S& nested) {
    J sub = J::object();
    JsonWriter w(sub);
    nested.Describe(w);
    out_[name] = std::move(sub);
  }

 private:
  J& out_;
};

template <class J>
class JsonReader {
 public:
  JsonReader(const J& in, std::string prefix) : in_(in), prefix_(std::move(prefix)) {}
  template <class T>
  void operator()(T& member, const Spec& spec) {
    const auto it = in_.find(spec.name);
    if (it == in_.end()) return;  // missing: the default
    Read(member, *it, prefix_ + spec.name);
  }
  template <class T>
  static void Read(T& member, const J& j, const std::string& name) {
    if constexpr (kIsText<T>) {
      Require(j.is_string(), name + ": a string is expected");
      member = j.template get<std::string>();
    } else if constexpr (kIsTextList<T>) {
      Require(j.is_array(), name + ": a list of strings is expected");
      T list;
      for (const J& x : j) {
        Require(x.is_string(), name + ": a list of strings is expected");
        list.push_back(x.template get<std::string>());
      }
      member = std::move(list);
    } else if constexpr (kIsList<T>) {
      Require(j.is_array(), name + ": a list is expected");
      T list;
      for (const J& x : j) {
        typename ListOf<T>::element item{};
        Read(item, x, name);
        list.push_back(item);
      }
      member = std::move(list);
    } else if constexpr (IsOptional<T>::value) {
      if (j.is_null()) {
        member.reset();
        return;
      }
      typename T::value_type v{};
      if constexpr (IsOptionalEnum<T>::value) {
        Read(v, j, name);
      } else {
        Require(j.is_number(), name + ": a number or null is expected");
        SetNumber(v, name, j.template get<double>());
      }
      member = v;
    } else if constexpr (std::is_enum_v<T>) {
      Require(j.is_string(), name + ": one of " + EnumChoices<T>() + " is expected");
      member = ParseEnum<T>(j.template get<std::string>(), name);
    } else if constexpr (std::is_same_v<T, bool>) {
      Require(j.is_boolean() || j.is_number(), name + ": true or false is expected");
      if (j.is_boolean()) member = j.template get<bool>();
      else SetNumber(member, name, j.template get<double>());
    } else {
      Require(j.is_number(), name + ": a number is expected");
      SetNumber(member, name, j.template get<double>());
    }
  }
  template <class S>
  void Group(const char* name, S& nested) {
    const auto it = in_.find(name);
    if (it == in_.end()) return;
    Require(it->is_object(), prefix_ + name + ": an object is expected");
    JsonReader r(*it, prefix_ + name + ".");
    nested.Describe(r);
  }

 private:
  const J& in_;
  std::string prefix_;
};

}  // namespace detail

template <class S>
nlohmann::json ToJson(const S& options) {
  S copy = options;
  nlohmann::json out = nlohmann::json::object();
  detail::JsonWriter<nlohmann::json> w(out);
  copy.Describe(w);
  return out;
}

// What FromJson does with a key that names no field: refuse it (user
// input), or ignore it (a file written by a newer version).
enum class UnknownKeys { kRefuse, kIgnore };

// Keys missing from `j` keep their value in `options`; a key that names no
// field (unless `unknown` is kIgnore), or a value of the wrong kind, throws
// Error naming it (prefixed by `what`). Ranges stay in IsValid.
template <class S>
void FromJson(const nlohmann::json& j, S& options, const std::string& what = "options",
              UnknownKeys unknown = UnknownKeys::kRefuse) {
  Require(j.is_object(), what + ": a JSON object is expected");
  S copy = options;
  // Unknown keys: every key must name a field or a group.
  const nlohmann::json known = ToJson(copy);
  auto check_keys = [&](const auto& self, const nlohmann::json& given, const nlohmann::json& ref,
                        const std::string& prefix) -> void {
    for (const auto& [key, value] : given.items()) {
      const auto it = ref.find(key);
      Require(it != ref.end(), what + ": unknown option '" + prefix + key + "'");
      if (it->is_object() && value.is_object()) self(self, value, *it, prefix + key + ".");
    }
  };
  if (unknown == UnknownKeys::kRefuse) check_keys(check_keys, j, known, "");
  try {
    detail::JsonReader<nlohmann::json> r(j, "");
    copy.Describe(r);
  } catch (const Error& e) {
    throw Error(what + ": " + e.what());
  }
  options = copy;
}

}  // namespace robohop::fields
