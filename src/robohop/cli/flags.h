// Flags shared by several subcommands.
#pragma once

#include <functional>
#include <string>
#include <type_traits>
#include <vector>

#include <CLI/CLI.hpp>

#include "robohop/cli/commands.h"
#include "robohop/core/fields.h"

namespace robohop::navigation {
struct NavigationMapOptions;
struct NavigatorOptions;
}

namespace robohop::cli {

// The library names an option in its IsValid messages by the field it
// checks ("SegmenterOptions.masks_dir", "LlmOptions.url"); the CLI records
// which flag sets which field, so that the message the user reads names the
// flag they typed ("--masks"). Returns `option`.
CLI::Option* SetsField(CLI::Option* option, const std::string& field);
// `message` with each field bound (by SetsField) to an option of `app` or of
// its parsed subcommands replaced by the flag's name; *named (when non-null)
// tells whether any was.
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
  std::string field;  // declared name: "continuous.tau"
  std::string flag;   // "--tau"
};
struct DeclaredFlags {
  std::string prefix;                 // "" or a group: "keypoints" -> --keypoints-<field>
  std::vector<FlagAlias> aliases;     // beside Spec::alias
  std::vector<std::string> switches;  // bool fields (declared names) whose today's flag is a bare switch
  std::vector<std::string> skip;      // fields set by hand-written flags only
  std::vector<std::string> only;      // when not empty: these fields alone
  // The struct's IsValid has cross-field rules (checked when the command
  // runs) whose messages name fields ("segmenter.masks_dir must be set"):
  // NameFlags names today's flag of each instead (SetsField).
  bool name_fields = false;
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
    detail::FieldFlag f{name, infos[i++], spec.alias, std::is_same_v<T, bool>, fields::kIsTextList<T>};
    S* target = &options;
    detail::AddFieldFlags(
        app, how, f,
        [target, name](const std::string& flag, const std::string& text) {
          SetDeclaredField(*target, name, flag, text);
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

// A check that each value is a name of the declared enum E, or one of
// `also` ("both"): "must be continuous, discrete or both, got 'x'".
template <fields::DeclaredEnum E>
CLI::Validator EnumNameCheck(const std::vector<std::string>& also = {}) {
  std::string choices = fields::EnumChoices<E>();
  for (const std::string& a : also) choices += "|" + a;
  return CLI::Validator(
      [choices](std::string& v) {
        return fields::IsChoice(v, choices.c_str())
                   ? std::string()
                   : "must be " + fields::ChoicesText(choices.c_str()) + ", got '" + v + "'";
      },
      choices);
}

// --device NAME: the devices models run on (cpu or cuda, the choices of the
// declared device fields); `set` receives it (map: all three models').
CLI::Option* AddDeviceFlag(CLI::App& app, std::function<void(const std::string&)> set, const std::string& description,
                           const std::string& default_device = "cpu");
CLI::Option* AddDeviceFlag(CLI::App& app, std::string& device, const std::string& description);

// Returns the options it added (map --append checks which were given).
std::vector<CLI::Option*> AddBuildFlags(CLI::App& app, MapBuildOptions& build);
// The keypoint flags of MapBuildOptions (--keypoints, --max-keypoints, ...,
// --association); part of AddBuildFlags, and alone where a command sets its
// own image size (eval yaw).
void AddKeypointFlags(CLI::App& app, MapBuildOptions& build);
// The options among `options` the user gave, as typed: "--width 64".
std::vector<std::string> GivenOptions(const std::vector<CLI::Option*>& options);
void AddThreadsFlag(CLI::App& app, int& threads);
// The navigation map's flags, derived from NavigationMapOptions (--layers,
// --stuff-area-fraction, --stuff-width-fraction, --retriangulate; navigate,
// eval navigation, eval yaw).
void AddNavigationMapFlags(CLI::App& app, navigation::NavigationMapOptions& options);
// The controller's flags, derived from NavigatorOptions (--continuous-tau,
// --discrete-lookahead, --navigator-replan-lost-steps, ...; `aliases`: the
// names the command knew some by), then --controller (AddControllerFlag).
void AddNavigatorFlags(CLI::App& app, navigation::NavigatorOptions& options, const std::vector<FlagAlias>& aliases = {});
// --controller NAME=VALUE (repeatable, or a comma list): any controller
// option by name (navigation::SetNavigatorOption: "continuous.tau=6",
// "discrete.done_frames=2", "continuous.goal_lock=false"), applied after
// the command's own flags. An unknown name, a bad value or one out of the
// option's range (its IsValid) is a usage error naming --controller.
void AddControllerFlag(CLI::App& app, navigation::NavigatorOptions& options);
void AddEndpointFlags(CLI::App& app, PlanEndpoints& ends);
void AddModeFlag(CLI::App& app, PlanMode& mode);

// Numbers as a user means them, on every numeric option of `app` and its
// subcommands (by CLI11's type name): integers decimal only (CLI11 would
// read "010" as octal 8 and accept hex and binary), floats finite, and no
// empty values. A violation is a usage error naming the flag and the value.
void MakeNumbersStrict(CLI::App& app);

}  // namespace robohop::cli
