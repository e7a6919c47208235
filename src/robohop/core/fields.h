// One declaration per option (issue 25): an options struct lists its fields
// once, in a member template `Describe(visitor)` beside the struct, and
// every use is derived from that list: range checks (CheckRanges, called by
// the struct's IsValid beside its cross-field rules), JSON (options_json.h),
// setting by name from text or numbers (SetByName: --controller, Python,
// ROS parameters), the names (Names) and a listing with range, default and
// doc (Infos).
//
//   struct FooOptions {
//     double gain = 3.0;
//     bool lock = true;
//     Mode mode = Mode::kA;  // an enum: its names by EnumNames(Mode), below
//     BarOptions bar;        // nested: names "bar.<field>"
//     template <class V> void Describe(V& v) {
//       v(gain, {.name = "gain", .range = fields::Above(0), .unit = "rad/s", .doc = "steering gain"});
//       v(lock, {.name = "lock", .doc = "lock on the goal"});
//       v(mode, {.name = "mode", .doc = "which one"});
//       v.Group("bar", bar);
//     }
//     bool IsValid(std::string* error) const { return fields::CheckRanges(*this, error) && ...; }
//   };
//
// An enum declares its names once, beside it, by a function found by ADL:
//   constexpr std::span<const fields::EnumName<Mode>> EnumNames(Mode) { return kModeNames; }
//
// Members may be bool, int, float, double, std::optional of a number or
// an enum (unset = none), such an enum (a closed set of names: methods, devices,
// modes), std::string (any text, or its valid values in Spec::choices when
// the set is open) or std::vector<std::string> (a list; as text,
// comma-separated). The default of a field is its value in
// a default-constructed struct (the struct's initializers and constructor).
// Describe takes a non-const struct; the derived readers visit a copy.
// Lists: a std::vector of any of these (numbers, flags, enums, optional
// numbers, strings), each item checked by the field's range or choices; as
// text comma-separated ("0,1,2"; Spec::every and Spec::spans below).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "robohop/core/error.h"

namespace robohop::fields {

// The values a number may take: [lo, hi], either end open or infinite.
// Reals must also be finite.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;

  bool Contains(double x) const {
    if (std::isnan(x)) return false;
    if (lo_open ? !(x > lo) : !(x >= lo)) return false;
    if (hi_open ? !(x < hi) : !(x <= hi)) return false;
    return true;
  }
  bool Bounded() const { return std::isfinite(lo) || std::isfinite(hi); }
  // "[-1, 1]", "(0, 1]", ">= 0", "> 0", "any".
  std::string Text() const {
    auto num = [](double x) {  // whole numbers in full: [1, 1000000], not [1, 1e+06]
      if (std::floor(x) == x && std::fabs(x) < 1e15) return std::to_string(static_cast<long long>(x));
      std::ostringstream s;
      s << x;
      return s.str();
    };
    const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
    if (has_lo && has_hi)
      return std::string(lo_open ? "(" : "[") + num(lo) + ", " + num(hi) + (hi_open ? ")" : "]");
    if (has_lo) return std::string(lo_open ? "> " : ">= ") + num(lo);
    if (has_hi) return std::string(hi_open ? "< " : "<= ") + num(hi);
    return "any";
  }
};
inline constexpr Range In(double lo, double hi) { return {lo, hi, false, false}; }          // [lo, hi]
inline constexpr Range OpenClosed(double lo, double hi) { return {lo, hi, true, false}; }   // (lo, hi]
inline constexpr Range AtLeast(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, false}; }
inline constexpr Range Above(double lo) { return {lo, std::numeric_limits<double>::infinity(), true, false}; }

// What a struct says of one field.
struct Spec {
  const char* name = "";  // snake_case, as every front end spells it
  Range range = {};       // numbers only
  const char* unit = "";  // "m/s", "rad/s", "frames", ... ("" none)
  const char* doc = "";   // one line
  // Strings only: the values it may take, "|"-separated ("off|remove|flag");
  // "" any text (a path, a label). A closed set of names is better an enum
  // (its names in EnumNames: the devices, the methods).
  const char* choices = "";
  // The name front ends knew it by before it was declared (snake_case,
  // "min_area" for segmenter.min_area_fraction): the CLI keeps the flag
  // --min-area and Python the keyword min_area beside the declared name.
  const char* alias = "";
  // Lists of enums or flags: the word that stands for every value, in
  // declaration order (false, true for flags): "all", "both"; "" none. Such
  // a list is a set when parsed from text: each value once, first given first.
  const char* every = "";
  // Lists of integers: an item "A-B" stands for A, A+1, ..., B (seeds
  // "1-10"; at most 100000 values an item).
  bool spans = false;
};

// The "|"-separated words of Spec::choices.
inline std::vector<std::string> SplitChoices(const char* choices) {
  std::vector<std::string> out;
  std::string word;
  for (const char* c = choices; *c; ++c) {
    if (*c == '|') {
      out.push_back(word);
      word.clear();
    } else {
      word += *c;
    }
  }
  if (!word.empty() || !out.empty()) out.push_back(word);
  return out;
}
// "a, b or c".
inline std::string ChoicesText(const char* choices) {
  const std::vector<std::string> words = SplitChoices(choices);
  std::string out;
  for (std::size_t i = 0; i < words.size(); ++i)
    out += (i == 0 ? "" : i + 1 == words.size() ? " or " : ", ") + words[i];
  return out;
}
inline bool IsChoice(const std::string& value, const char* choices) {
  if (!*choices) return true;
  for (const std::string& w : SplitChoices(choices))
    if (w == value) return true;
  return false;
}

template <class E>
struct EnumName {
  E value;
  const char* name;
  // false: a value records hold but no user chooses (the map's
  // "caller-masks": masks the caller gave, no segmenter). ParseEnum reads
  // it (a file's record), CheckRanges refuses it (a front end's value),
  // EnumChoices and the listings leave it out.
  bool choice = true;
};

template <class E>
concept DeclaredEnum = std::is_enum_v<E> && requires(E e) { EnumNames(e); };

// The names a user may choose, "|"-separated ("cpu|cuda").
template <DeclaredEnum E>
std::string EnumChoices() {
  std::string out;
  for (const auto& n : EnumNames(E{}))
    if (n.choice) out += (out.empty() ? "" : "|") + std::string(n.name);
  return out;
}
template <DeclaredEnum E>
const char* NameOf(E value) {
  for (const auto& n : EnumNames(E{}))
    if (n.value == value) return n.name;
  return "unknown";
}
// Whether a user may choose `value` (EnumName::choice of its first name).
template <DeclaredEnum E>
bool IsEnumChoice(E value) {
  for (const auto& n : EnumNames(E{}))
    if (n.value == value) return n.choice;
  return false;
}
// Any declared name (choices and recorded-only ones); throws Error naming
// `option` and the choices for anything else.
template <DeclaredEnum E>
E ParseEnum(const std::string& name, const std::string& option) {
  for (const auto& n : EnumNames(E{}))
    if (name == n.name) return n.value;
  throw Error(option + ": " + ChoicesText(EnumChoices<E>().c_str()) + ", got '" + name + "'");
}

template <class T>
struct IsOptional : std::false_type {};
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};
template <class T>
struct IsOptionalEnum : std::false_type {};
template <class T>
struct IsOptionalEnum<std::optional<T>> : std::is_enum<T> {};
template <class T>
inline constexpr bool kIsText = std::is_same_v<T, std::string>;
template <class T>
inline constexpr bool kIsTextList = std::is_same_v<T, std::vector<std::string>>;
// A list: std::vector<E>, E a number, bool, declared enum, optional number
// or string (a text list is one too).
template <class T>
struct ListOf : std::false_type {};
template <class E>
struct ListOf<std::vector<E>> : std::true_type {
  using element = E;
};
template <class T>
inline constexpr bool kIsList = ListOf<T>::value;

// Visits every leaf field of `options` as f(full name, member, spec), with
// nested groups' names prefixed "group.".
template <class F>
class Flatten {
 public:
  Flatten(F& f, std::string prefix) : f_(f), prefix_(std::move(prefix)) {}
  template <class T>
  void operator()(T& member, const Spec& spec) {
    f_(prefix_ + spec.name, member, spec);
  }
  template <class S>
  void Group(const char* name, S& nested) {
    Flatten sub(f_, prefix_ + name + ".");
    nested.Describe(sub);
  }

 private:
  F& f_;
  std::string prefix_;
};

template <class S, class F>
void ForEachField(S& options, F&& f) {
  Flatten<std::remove_reference_t<F>> v(f, "");
  options.Describe(v);
}

// Every field's name ("group.field" for nested ones), in declaration order.
template <class S>
std::vector<std::string> Names() {
  std::vector<std::string> names;
  S s{};
  ForEachField(s, [&](const std::string& name, auto&, const Spec&) { names.push_back(name); });
  return names;
}

// A value as text: numbers as C++ streams them, flags true/false, enums by
// name, an unset optional "none", a string as it is, a list comma-separated.
template <class T>
std::string ValueText(const T& v) {
  if constexpr (kIsText<T>) {
    return v;
  } else if constexpr (kIsTextList<T>) {
    std::string out;
    for (const std::string& x : v) out += (out.empty() ? "" : ",") + x;
    return out;
  } else if constexpr (kIsList<T>) {
    std::string out;
    bool first = true;
    for (const auto& x : v) {
      out += (first ? "" : ",") + ValueText(static_cast<typename ListOf<T>::element>(x));
      first = false;
    }
    return out;
  } else if constexpr (std::is_same_v<T, bool>) {
    return v ? "true" : "false";
  } else if constexpr (IsOptional<T>::value) {
    return v ? ValueText(*v) : "none";
  } else if constexpr (std::is_enum_v<T>) {
    return NameOf(v);
  } else {
    std::ostringstream s;
    s << v;
    return s.str();
  }
}

template <class T>
std::string TypeName() {
  if constexpr (kIsText<T>) return "text";
  else if constexpr (kIsTextList<T>) return "list";
  else if constexpr (kIsList<T>) return "list of " + TypeName<typename ListOf<T>::element>();
  else if constexpr (std::is_same_v<T, bool>) return "bool";
  else if constexpr (IsOptional<T>::value) return TypeName<typename T::value_type>() + " or none";
  else if constexpr (std::is_enum_v<T>) return EnumChoices<T>();
  else if constexpr (std::is_integral_v<T>) return "int";
  else return "real";
}

// The declared ranges (and finiteness of reals) and choices of every field;
// false with "<name> must be in [-1, 1], got 2" (or "must be > 0", "must be
// finite", "must be cpu or cuda, got 'gpu'") for the first that breaks one.
template <class S>
bool CheckRanges(const S& options, std::string* error) {
  S copy = options;
  bool ok = true;
  ForEachField(copy, [&](const std::string& name, auto& member, const Spec& spec) {
    using T = std::remove_cvref_t<decltype(member)>;
    if (!ok) return;
    auto check = [&](double x, bool real, const std::string& text) {
      if ((real && !std::isfinite(x)) || !spec.range.Contains(x)) {
        ok = false;
        const bool interval = std::isfinite(spec.range.lo) && std::isfinite(spec.range.hi);
        if (error)
          *error = name + " must be " +
                   (real && !spec.range.Bounded() ? std::string("finite")
                                                  : (interval ? "in " : "") + spec.range.Text()) +
                   ", got " + text;
      }
    };
    if constexpr (kIsText<T>) {
      if (!IsChoice(member, spec.choices)) {
        ok = false;
        if (error) *error = name + " must be " + ChoicesText(spec.choices) + ", got '" + member + "'";
      }
    } else if constexpr (kIsList<T>) {  // each item
      using E = typename ListOf<T>::element;
      for (const auto& item : member) {
        const E x = item;
        if (!ok) break;
        if constexpr (kIsText<E>) {
          if (!IsChoice(x, spec.choices)) {
            ok = false;
            if (error) *error = name + " must be " + ChoicesText(spec.choices) + ", got '" + x + "'";
          }
        } else if constexpr (IsOptional<E>::value && !IsOptionalEnum<E>::value) {
          if (x) check(static_cast<double>(*x), true, ValueText(x));
        } else if constexpr (std::is_enum_v<E>) {
          if (!IsEnumChoice(x)) {
            ok = false;
            if (error) *error = name + " must be " + ChoicesText(EnumChoices<E>().c_str()) + ", got '" + NameOf(x) + "'";
          }
        } else if constexpr (!std::is_same_v<E, bool>) {
          check(static_cast<double>(x), std::is_floating_point_v<E>, ValueText(x));
        }
      }
    } else if constexpr (IsOptionalEnum<T>::value) {
      if (member && !IsEnumChoice(*member)) {
        ok = false;
        if (error)
          *error = name + " must be " + ChoicesText(EnumChoices<typename T::value_type>().c_str()) + ", got '" + NameOf(*member) + "'";
      }
    } else if constexpr (IsOptional<T>::value) {
      if (member) check(static_cast<double>(*member), true, ValueText(member));
    } else if constexpr (std::is_enum_v<T>) {
      if (!IsEnumChoice(member)) {
        ok = false;
        if (error)
          *error = name + " must be " + ChoicesText(EnumChoices<T>().c_str()) + ", got '" + NameOf(member) + "'";
      }
    } else if constexpr (std::is_same_v<T, bool>) {
    } else {
      check(static_cast<double>(member), std::is_floating_point_v<T>, ValueText(member));
    }
  });
  return ok;
}

// One field as a struct of its own (CheckField).
template <class T>
struct OneField {
  T& member;
  const Spec& spec;
  template <class V>
  void Describe(V& v) {
    v(member, spec);
  }
};

// The declared range or choices of one field (its full name): false with
// the rule it breaks and its value, "must be in [0, 1), got 2" (no name:
// front ends prefix the flag or keyword the user gave). Throws Error for a
// name that is no field.
template <class S>
bool CheckField(const S& options, const std::string& field, std::string* error) {
  S copy = options;
  bool found = false;
  std::string message;
  ForEachField(copy, [&](const std::string& name, auto& member, const Spec& spec) {
    if (name != field) return;
    found = true;
    OneField<std::remove_reference_t<decltype(member)>> one{member, spec};
    std::string e;
    if (!CheckRanges(one, &e)) message = e.substr(std::string(spec.name).size() + 1);
  });
  Require(found, "no option '" + field + "'");
  if (!message.empty() && error) *error = message;
  return message.empty();
}

namespace detail {

template <class T>
void SetNumber(T& member, const std::string& name, double x) {
  if constexpr (!kIsText<T> && !kIsTextList<T>)
    Require(!std::isnan(x) && std::isfinite(x), name + ": not a finite number");
  if constexpr (kIsText<T> || kIsTextList<T>) {
    (void)member;
    throw Error(name + ": text is expected, not a number");
  } else if constexpr (kIsList<T>) {
    (void)member;
    throw Error(name + ": a list is expected, not a number");
  } else if constexpr (std::is_same_v<T, bool>) {
    Require(x == 0 || x == 1, name + ": 0 or 1 (false or true) is expected");
    member = x == 1;
  } else if constexpr (IsOptional<T>::value) {
    typename T::value_type v{};
    SetNumber(v, name, x);
    member = v;
  } else if constexpr (std::is_enum_v<T>) {
    throw Error(name + ": one of " + EnumChoices<T>() + " is expected, not a number");
  } else if constexpr (std::is_integral_v<T>) {
    Require(std::floor(x) == x, name + ": an integer is expected");
    constexpr auto lo = std::numeric_limits<T>::min(), hi = std::numeric_limits<T>::max();
    Require(x >= static_cast<double>(lo) && x <= static_cast<double>(hi),
            name + ": an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "] is expected");
    member = static_cast<T>(x);
  } else {
    member = static_cast<T>(x);
  }
}

template <class T>
void SetText(T& member, const std::string& name, const std::string& text, const Spec& spec = {}) {
  if constexpr (kIsText<T>) {
    member = text;
  } else if constexpr (kIsTextList<T>) {
    member.clear();
    std::string word;
    for (char c : text) {
      if (c == ',') {
        member.push_back(word);
        word.clear();
      } else {
        word += c;
      }
    }
    if (!text.empty()) member.push_back(word);
  } else if constexpr (kIsList<T>) {
    using E = typename ListOf<T>::element;
    constexpr bool kSet = std::is_enum_v<E> || std::is_same_v<E, bool>;
    T out;
    auto add = [&](const E& x) {
      if constexpr (kSet)
        if (std::find(out.begin(), out.end(), x) != out.end()) return;
      out.push_back(x);
    };
    for (std::size_t from = 0; !text.empty() && from <= text.size();) {
      const std::size_t comma = std::min(text.find(',', from), text.size());
      const std::string item = text.substr(from, comma - from);
      from = comma + 1;
      if constexpr (kSet) {
        if (*spec.every && item == spec.every) {
          if constexpr (std::is_same_v<E, bool>) {
            add(false);
            add(true);
          } else {
            for (const auto& n : EnumNames(E{}))
              if (n.choice) add(n.value);
          }
          continue;
        }
      }
      if constexpr (std::is_integral_v<E> && !std::is_same_v<E, bool>) {
        const std::size_t dash = item.find('-', 1);
        if (spec.spans && dash != std::string::npos) {
          E a{}, b{};
          SetText(a, name, item.substr(0, dash));
          SetText(b, name, item.substr(dash + 1));
          Require(a <= b && static_cast<double>(b) - static_cast<double>(a) < 100000,
                  name + ": '" + item + "' is no span A-B with A <= B (at most 100000 values)");
          for (E x = a;; ++x) {
            add(x);
            if (x == b) break;
          }
          continue;
        }
      }
      E x{};
      SetText(x, name, item);
      add(x);
    }
    member = std::move(out);
  } else if constexpr (std::is_enum_v<T>) {
    member = ParseEnum<T>(text, name);
  } else if constexpr (IsOptional<T>::value) {
    if (text == "none" || text == "off") member.reset();
    else {
      typename T::value_type v{};
      SetText(v, name, text);
      member = v;
    }
  } else {
    double x = 0;
    constexpr bool kFlag = std::is_same_v<T, bool>;
    if (text == "true" || (kFlag && text == "on")) {
      x = 1;
    } else if (text == "false" || (kFlag && text == "off")) {
      x = 0;
    } else {
      std::size_t used = 0;
      try {
        x = std::stod(text, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      Require(!text.empty() && used == text.size() && text.find_first_of("xX") == std::string::npos,  // decimal
              name + ": expected " + (std::is_same_v<T, bool> ? "true or false" : "a number") + ", got '" + text +
                  "'");
    }
    SetNumber(member, name, x);
  }
}

template <class S, class Apply>
void SetNamed(S& options, const std::string& name, const std::string& what, Apply&& apply) {
  bool found = false;
  S copy = options;  // a refused value changes nothing
  ForEachField(copy, [&](const std::string& n, auto& member, const Spec& spec) {
    if (n != name) return;
    found = true;
    apply(member, spec);
  });
  if (!found) {
    std::string names;
    for (const std::string& n : Names<S>()) names += (names.empty() ? "" : ", ") + n;
    throw Error("unknown " + what + " '" + name + "' (the names: " + names + ")");
  }
  options = copy;
}

}  // namespace detail

// One field by name from a number (flags 0 or 1, integers whole; enums
// refused) or from text (numbers, true/false, enum names, "none" for an
// optional). Throws Error naming the option (unknown, with the valid names;
// not finite, not whole, not a flag, not a name); `what` names the kind of
// option in the unknown-name message ("controller option"). The declared
// ranges stay in IsValid (CheckRanges).
template <class S>
void SetByName(S& options, const std::string& name, double value, const std::string& what = "option") {
  detail::SetNamed(options, name, what, [&](auto& member, const Spec&) { detail::SetNumber(member, name, value); });
}
template <class S>
void SetByName(S& options, const std::string& name, const std::string& text, const std::string& what = "option") {
  detail::SetNamed(options, name, what, [&](auto& member, const Spec& spec) { detail::SetText(member, name, text, spec); });
}

// What a listing (`robohop options`, Python's help) shows of a field.
struct Info {
  std::string name, type, default_value, range, unit, doc;
};
// The values a field (of a list: each item) may take, as a listing shows
// them: "[0, 8]", "finite", "cpu|cuda", "easy|hard|full|all" ("" any).
template <class T>
std::string RangeText(const Spec& spec) {
  if constexpr (kIsText<T>) {
    return spec.choices;
  } else if constexpr (kIsList<T>) {
    using E = typename ListOf<T>::element;
    std::string range = std::is_same_v<E, bool> && *spec.every ? "false|true" : RangeText<E>(spec);
    if (*spec.every) range += "|" + std::string(spec.every);
    return range;
  } else if constexpr (std::is_enum_v<T>) {
    return EnumChoices<T>();
  } else if constexpr (IsOptionalEnum<T>::value) {
    return EnumChoices<typename T::value_type>() + "|none";
  } else if constexpr (IsOptional<T>::value || std::is_floating_point_v<T>) {
    return spec.range.Bounded() ? spec.range.Text() : "finite";
  } else if constexpr (!std::is_same_v<T, bool>) {
    return spec.range.Text();
  } else {
    return "";
  }
}

template <class S>
std::vector<Info> Infos(const S& defaults = S{}) {
  std::vector<Info> out;
  S copy = defaults;
  ForEachField(copy, [&](const std::string& name, auto& member, const Spec& spec) {
    using T = std::remove_cvref_t<decltype(member)>;
    out.push_back({name, TypeName<T>(), ValueText(member), RangeText<T>(spec), spec.unit, spec.doc});
  });
  return out;
}

}  // namespace robohop::fields
