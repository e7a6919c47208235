// Options structs from Python arguments, derived from their declaration
// (core/fields.h: the struct's Describe) and from nothing else (issue 25):
// keyword arguments (MapBuilder(**options), build_map, NavigationMap,
// Navigator) and dicts keyed by the declared names (Navigator(controller=)),
// the listings (robohop.map_options(), controller_options()) and the help()
// text. A keyword is the declared name with '.' -> '_'
// (segmenter.min_area_fraction -> segmenter_min_area_fraction, the CLI's
// --segmenter-min-area-fraction), and the field's Spec::alias (min_area,
// the CLI's --min-area) too. Python types are checked (TypeError naming the
// argument as the user gave it), then the field's declared range or choices
// (fields::CheckField; ValueError "min_area: must be in [0, 1), got 2.0");
// the struct's own cross-field rules stay in its IsValid, called by the
// binding after.
#pragma once

#include <algorithm>
#include <charconv>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <type_traits>
#include <vector>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "robohop/core/error.h"
#include "robohop/core/fields.h"

namespace robohop::python {

namespace py = pybind11;

// The keyword of a declared field: its full name with '.' -> '_'.
inline std::string KeywordOf(std::string field) {
  std::replace(field.begin(), field.end(), '.', '_');
  return field;
}

// How an argument names the fields: keywords ('.' -> '_', and the
// aliases), or the declared names themselves (a dict's keys).
enum class Naming { kKeyword, kField };

// One option as Python shows it.
struct PyOption {
  std::string name;  // what Python passes: the keyword, or the declared name (Naming::kField)
  // The older keywords it takes too: Spec::alias (min_area), then any of
  // Python's own from before the declaration (PyExtras::aliases).
  std::vector<std::string> aliases;
  std::string field;  // the declared name ("segmenter.min_area_fraction"); for an extra, what it sets
  fields::Info info;  // type, default (as text), range or choices, unit, doc
  std::string python_default;  // the default as a Python literal (help())
};

// What Python takes of a struct beyond its declaration, for keywords it had
// before: older names of a field that are not its Spec::alias (the CLI's
// names: Python's masks_dir is the CLI's --masks), and keywords that set
// more than one field or convert (MapBuildOptions' device, resize). Listed
// and documented beside the fields.
template <class S>
struct PyExtras {
  struct Setter {
    PyOption option;
    std::function<void(S&, const py::handle&, const std::string&)> set;  // (options, value, keyword)
  };
  std::vector<std::pair<std::string, std::string>> aliases;  // {keyword, declared field}
  std::vector<Setter> setters;
};

namespace options_detail {

inline std::string PyTypeName(const py::handle& v) { return py::str(py::type::of(v).attr("__name__")); }

inline std::string PyQuote(const std::string& s) { return py::repr(py::str(s)); }

template <class T>
std::string PyLiteral(const T& v) {
  if constexpr (fields::kIsText<T>) {
    return PyQuote(v);
  } else if constexpr (fields::kIsTextList<T>) {
    std::string out;
    for (const std::string& x : v) out += (out.empty() ? "" : ", ") + PyQuote(x);
    return "[" + out + "]";
  } else if constexpr (fields::kIsList<T>) {
    std::string out;
    for (const auto& x : v) out += (out.empty() ? "" : ", ") + PyLiteral(static_cast<typename fields::ListOf<T>::element>(x));
    return "[" + out + "]";
  } else if constexpr (std::is_same_v<T, bool>) {
    return v ? "True" : "False";
  } else if constexpr (fields::IsOptional<T>::value) {
    return v ? PyLiteral(*v) : "None";
  } else if constexpr (std::is_enum_v<T>) {
    return PyQuote(fields::NameOf(v));
  } else if constexpr (std::is_floating_point_v<T>) {
    char text[64];  // the shortest text that reads back as v (0.88, not 0.8799999952)
    const auto end = std::to_chars(text, text + sizeof text, v).ptr;
    std::string out(text, end);
    if (out.find_first_of(".einf") == std::string::npos) out += ".0";
    return out;
  } else {
    return fields::ValueText(v);
  }
}

// `v` as a T, or TypeError / ValueError naming `where`.
template <class T>
void FromPython(T& member, const py::handle& v, const std::string& where) {
  if constexpr (fields::kIsText<T>) {
    if (py::isinstance<py::str>(v)) {
      member = v.cast<std::string>();
    } else if (py::hasattr(v, "__fspath__")) {  // a path (pathlib.Path)
      member = py::module_::import("os").attr("fspath")(v).cast<std::string>();
    } else {
      throw py::type_error(where + ": expected a str, got " + PyTypeName(v));
    }
  } else if constexpr (fields::kIsTextList<T>) {
    if (!py::isinstance<py::list>(v) && !py::isinstance<py::tuple>(v))
      throw py::type_error(where + ": expected a list of str, got " + PyTypeName(v));
    T out;
    for (const py::handle item : v) {
      if (!py::isinstance<py::str>(item))
        throw py::type_error(where + ": expected a list of str, got an item of type " + PyTypeName(item));
      out.push_back(item.cast<std::string>());
    }
    member = std::move(out);
  } else if constexpr (fields::kIsList<T>) {  // each item as a field of its own
    if (!py::isinstance<py::list>(v) && !py::isinstance<py::tuple>(v))
      throw py::type_error(where + ": expected a list, got " + PyTypeName(v));
    T out;
    for (const py::handle item : v) {
      typename fields::ListOf<T>::element x{};
      FromPython(x, item, where);
      out.push_back(x);
    }
    member = std::move(out);
  } else if constexpr (std::is_same_v<T, bool>) {
    if (!py::isinstance<py::bool_>(v)) throw py::type_error(where + ": expected a bool, got " + PyTypeName(v));
    member = v.cast<bool>();
  } else if constexpr (fields::IsOptional<T>::value) {
    if (v.is_none()) {
      member.reset();
    } else {
      typename T::value_type x{};
      FromPython(x, v, where);
      member = x;
    }
  } else if constexpr (std::is_enum_v<T>) {
    const std::string choices = fields::ChoicesText(fields::EnumChoices<T>().c_str());
    if (!py::isinstance<py::str>(v))
      throw py::type_error(where + ": expected a str (" + choices + "), got " + PyTypeName(v));
    const std::string name = v.cast<std::string>();
    try {
      member = fields::ParseEnum<T>(name, where);  // the declared names (and their aliases)
    } catch (const Error&) {
      throw py::value_error(where + ": must be " + choices + ", got " + PyQuote(name));
    }
  } else if constexpr (std::is_integral_v<T>) {
    if (py::isinstance<py::bool_>(v) || !PyIndex_Check(v.ptr()))  // int, numpy integers
      throw py::type_error(where + ": expected an int, got " + PyTypeName(v));
    const py::int_ i = py::reinterpret_steal<py::int_>(PyNumber_Index(v.ptr()));
    if (!i) throw py::error_already_set();
    constexpr auto lo = std::numeric_limits<T>::min(), hi = std::numeric_limits<T>::max();
    if (i < py::int_(lo) || i > py::int_(hi))
      throw py::value_error(where + ": must be a " + std::to_string(8 * sizeof(T)) + "-bit int (in [" +
                            std::to_string(lo) + ", " + std::to_string(hi) + "]), got " + std::string(py::str(v)));
    member = static_cast<T>(i.cast<long long>());
  } else {
    static_assert(std::is_floating_point_v<T>);
    const bool number = PyFloat_Check(v.ptr()) || PyIndex_Check(v.ptr()) || py::hasattr(v, "__float__");
    if (py::isinstance<py::bool_>(v) || py::isinstance<py::str>(v) || !number)
      throw py::type_error(where + ": expected a number, got " + PyTypeName(v));
    double d = 0;
    try {
      d = py::float_(py::reinterpret_borrow<py::object>(v)).cast<double>();
    } catch (const py::error_already_set& e) {
      if (!e.matches(PyExc_OverflowError)) throw py::type_error(where + ": expected a number, got " + PyTypeName(v));
      d = std::numeric_limits<double>::infinity();  // an int beyond a double
    }
    if (!std::isfinite(d) || !std::isfinite(static_cast<T>(d)))
      throw py::value_error(where + ": must be a finite number, got " + std::string(py::str(v)));
    member = static_cast<T>(d);
  }
}

}  // namespace options_detail

// Every declared field of S as Python names it, in declaration order, then
// the extras' setters.
template <class S>
std::vector<PyOption> PyOptions(Naming naming, const PyExtras<S>& extras = {}, const S& defaults = S{}) {
  std::vector<PyOption> out;
  const std::vector<fields::Info> infos = fields::Infos(defaults);
  S copy = defaults;
  std::size_t k = 0;
  fields::ForEachField(copy, [&](const std::string& name, auto& member, const fields::Spec& spec) {
    PyOption o{naming == Naming::kKeyword ? KeywordOf(name) : name, {}, name, infos.at(k++),
               options_detail::PyLiteral(member)};
    if (naming == Naming::kKeyword) {
      if (*spec.alias && o.name != spec.alias) o.aliases.push_back(spec.alias);
      for (const auto& [keyword, field] : extras.aliases)
        if (field == name) o.aliases.push_back(keyword);
    }
    out.push_back(std::move(o));
  });
  for (const auto& setter : extras.setters) out.push_back(setter.option);
  return out;
}

// Sets the declared field `field` from a Python value: its type checked
// (TypeError), then its declared range or choices (ValueError), both naming
// `where` (the keyword or key as the user gave it). A refused value changes
// nothing.
template <class S>
void SetField(S& options, const std::string& field, const py::handle& value, const std::string& where) {
  S copy = options;
  bool found = false;
  fields::ForEachField(copy, [&](const std::string& name, auto& member, const fields::Spec&) {
    if (name != field) return;
    found = true;
    options_detail::FromPython(member, value, where);
  });
  Require(found, "internal: no option '" + field + "'");
  std::string rule;
  if (!fields::CheckField(copy, field, &rule)) {
    // "must be in [0, 1), got 2": the value as the user wrote it.
    const std::size_t got = rule.rfind(", got ");
    if (got != std::string::npos) rule = rule.substr(0, got) + ", got " + std::string(py::repr(value));
    throw py::value_error(where + ": " + rule);
  }
  options = copy;
}

// "a, b (or c), d".
inline std::string OptionList(const std::vector<PyOption>& options) {
  std::string out;
  for (const PyOption& o : options) {
    out += (out.empty() ? "" : ", ") + o.name;
    for (std::size_t i = 0; i < o.aliases.size(); ++i) out += (i == 0 ? " (or " : ", ") + o.aliases[i];
    if (!o.aliases.empty()) out += ")";
  }
  return out;
}

// S from keyword arguments: each a declared field's keyword or one of its
// aliases, or one of the extras' setters (applied first, so that a field's
// own keyword wins over a setter that sets it too). An unknown keyword, or
// two naming one field, is a TypeError (`what` names the call) listing the
// valid ones. Returns the declared names of the fields set by their own
// keywords.
template <class S>
std::vector<std::string> SetFromKwargs(S& options, const py::kwargs& kwargs, const std::string& what,
                                       const PyExtras<S>& extras = {}) {
  const std::vector<PyOption> all = PyOptions<S>(Naming::kKeyword, extras);
  std::map<std::string, std::string> field_of;  // keyword or alias -> field
  for (const PyOption& o : all) {
    if (std::any_of(extras.setters.begin(), extras.setters.end(),
                    [&](const auto& x) { return x.option.name == o.name; }))
      continue;
    field_of[o.name] = o.field;
    for (const std::string& a : o.aliases) field_of[a] = o.field;
  }
  for (const auto& [key, value] : kwargs) {
    const std::string name = py::str(key);
    const auto e = std::find_if(extras.setters.begin(), extras.setters.end(),
                                [&](const auto& x) { return x.option.name == name; });
    if (e != extras.setters.end()) e->set(options, value, name);
    else if (!field_of.count(name))
      throw py::type_error(what + ": unknown option '" + name + "' (the options: " + OptionList(all) + ")");
  }
  std::map<std::string, std::string> given;  // field -> the keyword that set it
  std::vector<std::string> set;
  for (const auto& [key, value] : kwargs) {
    const std::string name = py::str(key);
    const auto it = field_of.find(name);
    if (it == field_of.end()) continue;  // a setter's
    const auto [before, first] = given.emplace(it->second, name);
    if (!first)
      throw py::type_error(what + ": " + before->second + " and " + name + " are the same option (" + it->second +
                           "): give one");
    SetField(options, it->second, value, name);
    set.push_back(it->second);
  }
  return set;
}

// A message of S's IsValid (its cross-field rules name the declared
// fields: "graph.association 'keypoints' needs keypoints.method ...") with
// each declared name as its keyword (graph_association, keypoints_method).
template <class S>
std::string InKeywords(std::string message) {
  std::vector<std::string> names = fields::Names<S>();
  std::sort(names.begin(), names.end(), [](const std::string& a, const std::string& b) { return a.size() > b.size(); });
  for (const std::string& name : names) {
    if (name.find('.') == std::string::npos) continue;
    const std::string keyword = KeywordOf(name);
    for (std::size_t at = message.find(name); at != std::string::npos; at = message.find(name, at + keyword.size()))
      message.replace(at, name.size(), keyword);
  }
  return message;
}

// S from a dict keyed by the declared names (Navigator(controller={...})):
// a key that names no field is a ValueError listing the valid ones, values
// are checked as SetField's, named "<what>['<key>']".
template <class S>
void SetFromDict(S& options, const py::handle& dict, const std::string& what) {
  if (!py::isinstance<py::dict>(dict))
    throw py::type_error(what + ": expected a dict of option name -> value, got " +
                         options_detail::PyTypeName(dict));
  const std::vector<PyOption> all = PyOptions<S>(Naming::kField);
  for (const auto& [key, value] : py::reinterpret_borrow<py::dict>(dict)) {
    if (!py::isinstance<py::str>(key)) throw py::type_error(what + ": option names must be str");
    const std::string name = py::str(key);
    if (std::none_of(all.begin(), all.end(), [&](const PyOption& o) { return o.field == name; }))
      throw py::value_error(what + ": unknown option '" + name + "' (the names: " + OptionList(all) + ")");
    SetField(options, name, value, what + "['" + name + "']");
  }
}

// The listing (robohop.map_options(), controller_options()): one dict per
// option with name, aliases, field, type, default (text), range, unit, doc.
inline py::list OptionDicts(const std::vector<PyOption>& options) {
  py::list out;
  for (const PyOption& o : options)
    out.append(py::dict(py::arg("name") = o.name, py::arg("aliases") = py::cast(o.aliases),
                        py::arg("field") = o.field, py::arg("type") = o.info.type,
                        py::arg("default") = o.info.default_value, py::arg("range") = o.info.range,
                        py::arg("unit") = o.info.unit, py::arg("doc") = o.info.doc));
  return out;
}

// help() lines, "  name=default (or alias) (type, range, unit): doc", one per option.
inline std::string OptionsHelp(const std::vector<PyOption>& options) {
  std::string out;
  for (const PyOption& o : options) {
    std::string kind = o.info.type;
    if (!o.info.range.empty() && o.info.range != o.info.type) kind += ", " + o.info.range;
    if (!o.info.unit.empty()) kind += ", " + o.info.unit;
    std::string aliases;
    for (const std::string& a : o.aliases) aliases += (aliases.empty() ? " (or " : ", ") + a;
    if (!aliases.empty()) aliases += ")";
    out += "\n  " + o.name + "=" + o.python_default + aliases + " (" + kind + "): " + o.info.doc;
  }
  return out;
}

}  // namespace robohop::python
