#include "robohop/cli/declared_flags.h"

#include <algorithm>

namespace robohop::cli {

namespace {
struct FieldBinding {
  const CLI::Option* option;
  std::string field;
};
std::vector<FieldBinding>& FieldBindings() {
  static std::vector<FieldBinding> bindings;
  return bindings;
}
bool IsFieldChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '.';
}
}  // namespace

CLI::Option* SetsField(CLI::Option* option, const std::string& field) {
  FieldBindings().push_back({option, field});
  return option;
}

namespace {
// The options of `app` and of the subcommands parsed under it.
void ParsedOptions(const CLI::App& app, std::vector<const CLI::Option*>* options) {
  for (const CLI::Option* o : app.get_options()) options->push_back(o);
  for (const CLI::App* sub : app.get_subcommands()) ParsedOptions(*sub, options);
}
}  // namespace

std::string NameFlags(const CLI::App& app, const std::string& message, bool* named) {
  if (named) *named = false;
  std::vector<const CLI::Option*> parsed;
  ParsedOptions(app, &parsed);
  std::string out = message;
  for (const FieldBinding& b : FieldBindings()) {
    if (std::find(parsed.begin(), parsed.end(), b.option) == parsed.end()) continue;
    // Whole tokens only: "layers" must not rewrite "max_layers".
    for (std::size_t at = out.find(b.field); at != std::string::npos;
         at = out.find(b.field, at + 1)) {
      const std::size_t end = at + b.field.size();
      const bool starts = at == 0 || !IsFieldChar(out[at - 1]);
      const bool ends = end == out.size() || !IsFieldChar(out[end]) ||
                        (out[end] == '.' && (end + 1 == out.size() || out[end + 1] == ' '));
      if (!starts || !ends) continue;
      const std::string flag = b.option->get_name();
      out.replace(at, b.field.size(), flag);
      if (named) *named = true;
      at += flag.size() - 1;
    }
  }
  return out;
}

std::string DerivedFlagName(const std::string& prefix, const std::string& field) {
  std::string name = "--" + (prefix.empty() ? "" : prefix + "-") + field;
  std::replace(name.begin(), name.end(), '.', '-');
  std::replace(name.begin(), name.end(), '_', '-');
  return name;
}

namespace detail {

void ThrowFlagError(const std::string& flag, const std::string& field, const std::string& message) {
  const std::string named = field + ": ";
  throw CLI::ValidationError(flag, message.rfind(named, 0) == 0 ? message.substr(named.size()) : message);
}

namespace {

bool Contains(const std::vector<std::string>& v, const std::string& x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

// CLI11's type names (MakeNumbersStrict reads INT and FLOAT: a list is
// LIST, its items parsed by fields::SetByName), or the choices: "INT",
// "FLOAT", "FLOAT|none", "BOOL", "TEXT", "LIST", "cpu|cuda".
bool IsListType(const fields::Info& info) { return info.type.rfind("list", 0) == 0; }  // "list", "list of int"

std::string FlagType(const fields::Info& info) {
  if (IsListType(info)) return "LIST";
  std::string type = info.type;
  const std::string none = " or none";
  const bool optional = type.size() > none.size() && type.compare(type.size() - none.size(), none.size(), none) == 0;
  if (optional) type.resize(type.size() - none.size());
  if (type == "int") type = "INT";
  else if (type == "real") type = "FLOAT";
  else if (type == "bool") type = "BOOL";
  else if (type == "text") type = info.range.empty() ? "TEXT" : info.range;
  return optional ? type + "|none" : type;
}

// The doc line with the range (numbers) and unit: "nodes covering more are
// stuff ((0, 1] of the image)".
std::string FlagDoc(const fields::Info& info) {
  std::string rule = info.range == FlagType(info) || info.range == "any" ? "" : info.range;
  if (IsListType(info)) rule = "comma list" + (rule.empty() ? "" : ", each " + rule);
  if (!info.unit.empty()) rule += (rule.empty() ? "" : " ") + info.unit;
  return info.doc + (rule.empty() ? "" : " (" + rule + ")");
}

}  // namespace

void AddFieldFlags(CLI::App& app, const DeclaredFlags& how, const FieldFlag& f,
                   std::function<void(const std::string&, const std::string&)> set,
                   std::vector<CLI::Option*>* added) {
  if (Contains(how.skip, f.field) || (!how.only.empty() && !Contains(how.only, f.field))) return;
  const std::string derived = DerivedFlagName(how.prefix, f.field);
  std::vector<std::string> aliases;
  if (!f.alias.empty()) aliases.push_back(DerivedFlagName("", f.alias));
  for (const FlagAlias& a : how.aliases)
    if (a.field == f.field && !Contains(aliases, a.flag)) aliases.push_back(a.flag);
  // A bare switch keeps today's name: the first alias, else the derived one.
  const std::string bare = f.is_bool && Contains(how.switches, f.field) ? (aliases.empty() ? derived : aliases[0]) : "";
  const std::string type = FlagType(f.info);
  // --help lists a nested struct's flags under a heading of their own
  // ("segmenter options", "continuous options"), the rest under Options.
  const std::string full = how.prefix.empty() ? f.field : how.prefix + "." + f.field;
  const std::size_t dot = full.find('.');
  const std::string group = dot == std::string::npos ? "" : full.substr(0, dot) + " options";
  auto add = [&](const std::string& flag, const std::string& description) {
    CLI::Option* o = nullptr;
    if (flag == bare) {
      o = app.add_flag_function(flag, [set, flag](std::int64_t n) { set(flag, n > 0 ? "true" : "false"); },
                                description);
    } else if (f.is_list) {
      o = app.add_option_function<std::vector<std::string>>(
                 flag,
                 [set, flag](const std::vector<std::string>& items) {
                   std::string text;
                   for (const std::string& item : items) text += (text.empty() ? "" : ",") + item;
                   set(flag, text);
                 },
                 description)
              ->delimiter(',');
    } else {
      o = app.add_option_function<std::string>(flag, [set, flag](const std::string& text) { set(flag, text); },
                                               description);
    }
    if (flag != bare) o->type_name(type)->default_str(f.info.default_value);
    if (!group.empty()) o->group(group);
    added->push_back(o);
  };
  add(derived, FlagDoc(f.info));
  CLI::Option* named = added->back();
  for (const std::string& alias : aliases) {
    if (app.get_option_no_throw(alias) != nullptr) continue;
    add(alias, "Alias of " + derived + (alias == bare ? " true" : "") + ": " + f.info.doc);
    if (alias == aliases[0]) named = added->back();
  }
  if (how.name_fields) SetsField(named, how.prefix.empty() ? f.field : how.prefix + "." + f.field);
}

}  // namespace detail

}  // namespace robohop::cli
