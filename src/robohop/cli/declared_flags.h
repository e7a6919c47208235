// The CLI's flags of declared options (core/fields.h): one flag per field,
// derived from the struct's Describe, and the naming of fields as flags in
// the library's messages (SetsField, NameFlags).
#pragma once

#include <functional>
#include <string>
#include <type_traits>
#include <vector>

#include <CLI/CLI.hpp>

#include "robohop/core/error.h"
#include "robohop/core/fields.h"

namespace robohop::cli {

// The library names an option in its IsValid messages by the field it
// checks ("SegmenterOptions.masks_dir", "LlmOptions.url"); the CLI records
// which flag sets which field, so that the message the user reads names the
// flag they typed ("--masks"). Returns `option`.
CLI::Option* SetsField(CLI::Option* option, const std::string& field);
// `message` with each field bound (by SetsField) to an option of `app` or of
// its parsed subcommands replaced by the flag's name where the message names
// that field as the declaration layer writes it: a word of its own that is
// a rule's subject ("layers must be in [0, 8]", "a and b must ...", "url
// 'x' is ...", "shard 5/3: K must ...") or object ("needs
// keypoints.method"), and no file named before it. A word of a path or file
// name ("navigation-shard-00001-of-00003.json") is never rewritten, nor is a
// message that names a file first ("x.json: shard must be K/N": bad input,
// not usage). *named (when non-null) tells whether any was.
std::string NameFlags(const CLI::App& app, const std::string& message, bool* named = nullptr);

// Flags derived from an options struct's declaration (core/fields.h):
// one flag per declared field, --<prefix>-<field> with dots and
// underscores as dashes ("segmenter.min_area_fraction" ->
// --segmenter-min-area-fraction, "continuous.tau" -> --continuous-tau),
// plus a flag by the field's Spec::alias (--min-area) and by each of
// `aliases` (names a command knew a field by: {"continuous.tau", "--tau"})
// unless the app has that name already. --help shows the type, the range or
// choices, the default, the unit and the doc line. A value is parsed as
// fields::SetByName parses text and checked at once by fields::CheckField:
// a value out of range is a usage error naming the flag as typed and the
// rule ("--min-area: must be in [0, 1), got 2"). Bools take true|false,
// or are bare switches (set true) under today's name for the fields in
// `switches`. Lists take a comma list (or several values).
struct FlagAlias {
  std::string field = {};  // declared name: "continuous.tau"
  std::string flag = {};   // "--tau"
};
struct DeclaredFlags {
  std::string prefix = {};                 // "" or a group: "keypoints" -> --keypoints-<field>
  std::vector<FlagAlias> aliases = {};     // beside Spec::alias
  std::vector<std::string> switches = {};  // bool fields (declared names) whose today's flag is a bare switch
  std::vector<std::string> skip = {};      // fields set by hand-written flags only
  std::vector<std::string> only = {};      // when not empty: these fields alone
  // The struct's IsValid has cross-field rules (checked when the command
  // runs) whose messages name fields ("segmenter.masks_dir must be set"):
  // NameFlags names today's flag of each instead (SetsField).
  bool name_fields = false;
  // Called after each value is set (a command that keeps the value
  // elsewhere copies it: `options` may be the flags' own, captured here).
  std::function<void()> on_set = {};
};
// "--segmenter-min-area-fraction" of ("", "segmenter.min_area_fraction").
std::string DerivedFlagName(const std::string& prefix, const std::string& field);

namespace detail {
// What AddFieldFlags needs of one field.
struct FieldFlag {
  std::string field;   // declared name
  fields::Info info;   // type, default, range, unit, doc
  std::string alias;   // Spec::alias ("" none)
  bool is_bool = false, is_list = false;
};
// Adds the derived flag of `f` and its aliases; `set(flag, text)` sets and
// checks the value (throws CLI::ValidationError naming `flag`).
void AddFieldFlags(CLI::App& app, const DeclaredFlags& how, const FieldFlag& f,
                   std::function<void(const std::string&, const std::string&)> set, std::vector<CLI::Option*>* added);
// Throws CLI::ValidationError naming `flag`, with `message` less a leading
// "<field>: " (SetByName's messages name the field).
[[noreturn]] void ThrowFlagError(const std::string& flag, const std::string& field, const std::string& message);
}  // namespace detail

// Field `field` of `options` from the text given to `flag`, as a derived
// flag sets it (fields::SetByName, then fields::CheckField); a bad value is
// a CLI::ValidationError naming `flag`, and changes nothing. For hand-written flags that set
// declared fields (--match-threshold sets both controllers').
template <class S>
void SetDeclaredField(S& options, const std::string& field, const std::string& flag, const std::string& text) {
  S set = options;  // a refused value changes nothing
  try {
    fields::SetByName(set, field, text);
  } catch (const Error& e) {
    detail::ThrowFlagError(flag, field, e.what());
  }
  std::string error;
  if (!fields::CheckField(set, field, &error)) detail::ThrowFlagError(flag, field, error);
  options = set;
}

// Returns the options it added. `options` must outlive the parse.
template <class S>
std::vector<CLI::Option*> AddDeclaredFlags(CLI::App& app, S& options, const DeclaredFlags& how = {}) {
  std::vector<CLI::Option*> added;
  const std::vector<fields::Info> infos = fields::Infos(options);
  std::size_t i = 0;
  S copy = options;  // visited for the types and specs only
  fields::ForEachField(copy, [&](const std::string& name, auto& member, const fields::Spec& spec) {
    using T = std::remove_cvref_t<decltype(member)>;
    detail::FieldFlag f{name, infos[i++], spec.alias, std::is_same_v<T, bool>, fields::kIsList<T>};
    S* target = &options;
    detail::AddFieldFlags(
        app, how, f,
        [target, name, on_set = how.on_set](const std::string& flag, const std::string& text) {
          SetDeclaredField(*target, name, flag, text);
          if (on_set) on_set();
        },
        &added);
  });
  return added;
}

// --flag NAME of a declared enum (fields::EnumNames), parsed by
// fields::ParseEnum: another name is a usage error naming the flag and the
// names.
template <fields::DeclaredEnum E>
CLI::Option* AddEnumFlag(CLI::App& app, const std::string& flag, E& value, const std::string& description) {
  return app.add_option_function<std::string>(
          flag,
          [&value, flag](const std::string& text) {
            try {
              value = fields::ParseEnum<E>(text, flag);
            } catch (const Error& e) {
              detail::ThrowFlagError(flag, flag, e.what());
            }
          },
          description)
      ->type_name(fields::EnumChoices<E>())
      ->default_str(fields::NameOf(value));
}

}  // namespace robohop::cli
