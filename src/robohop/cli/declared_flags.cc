#include "robohop/cli/declared_flags.h"

#include <algorithm>
#include <iterator>
#include <string>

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

namespace {

bool StartsWith(const std::string& text, std::size_t at, const char* word) {
  return text.compare(at, std::char_traits<char>::length(word), word) == 0;
}

// A word of a message that names a file: a path ("out/x", "C:\\x") or a
// file name with its extension ("navigation-shard-00001-of-00003.json"),
// quoted or not (a quoted value, 'keypoints', is no file).
bool IsFileWord(std::string word) {
  auto punctuation = [](char c) {
    return c == ':' || c == ',' || c == ')' || c == '(' || c == ';' || c == '\'' || c == '"';
  };
  while (!word.empty() && punctuation(word.back())) word.pop_back();
  while (!word.empty() && punctuation(word.front())) word.erase(0, 1);
  if (word.size() > 1 && word.find_first_of("/\\") != std::string::npos) return true;  // not " / "
  const std::size_t dot = word.rfind('.');
  if (dot == std::string::npos || dot == 0) return false;
  static const char* const kExtensions[] = {"json", "jsonl", "db", "sqlite", "csv", "txt", "png", "jpg", "jpeg",
                                            "ppm", "pgm", "npy", "npz", "yaml", "yml", "bin", "bag", "mp4",
                                            "onnx", "pt", "h5", "tmp"};
  const std::string ext = word.substr(dot + 1);
  return std::find(std::begin(kExtensions), std::end(kExtensions), ext) != std::end(kExtensions);
}

// Whether the field that ends at `end` of `text` is the subject of a rule,
// as the declaration layer writes them: CheckRanges' "<field> must be in
// [0, 1], got 2", IsValid's "<field> needs ...", "<field> is empty",
// "<field> has an unknown value", "<a> and <b> must ...", "<a> / <b>: ...",
// "<field> '<value>' ...", "<field> <value>: ...".
bool RuleFollows(const std::string& text, std::size_t end) {
  std::size_t at = end;
  for (bool more = true; more;) {  // "low_percentile and high_percentile", "gain_b, gain_g and gain_r"
    more = false;
    for (const char* join : {" and ", ", ", " / ", " or ", " * "}) {
      if (!StartsWith(text, at, join)) continue;
      std::size_t next = at + std::char_traits<char>::length(join);
      const std::size_t word = next;
      while (next < text.size() && (IsFieldChar(text[next]) || text[next] == '-')) ++next;  // or a flag named
      if (next == word) continue;
      at = next;
      more = true;
      break;
    }
  }
  auto rule = [&](std::size_t from) {
    for (const char* r : {" must ", " need ", " needs ", " is ", " has ", " should ", " cannot ", ": ", " '"})
      if (StartsWith(text, from, r)) return true;
    return false;
  };
  if (rule(at)) return true;
  // "<field> <value>: <rule>", "<field> <value> needs ..." ("shard 5/3: K
  // must be in [0, 3)", "shard 0/3 needs output_dir").
  if (at >= text.size() || text[at] != ' ') return false;
  std::size_t value_end = text.find(' ', at + 1);
  if (value_end == std::string::npos || value_end == at + 1) return false;
  if (text[value_end - 1] == ':') return true;
  return rule(value_end);
}

// Or its object: "graph.association 'keypoints' needs keypoints.method
// sift, rootsift or orb", "vmin must be below vmax".
bool RuleBefore(const std::string& text, std::size_t at) {
  for (const char* rule : {" needs ", " need ", " than ", " below ", " above ", " without "}) {
    const std::size_t n = std::char_traits<char>::length(rule);
    if (at >= n && text.compare(at - n, n, rule) == 0) return true;
  }
  return false;
}

// Whether text[0, at) names a file as a context, the way messages name the
// file at fault: "<file>: ...", "npy: 'a b/c.npy': ..." (a quoted span is
// one word). A path that is a value ("shard 0/3 needs ...") is no context.
bool NamesAFileBefore(const std::string& text, std::size_t at) {
  for (std::size_t w = 0; w < at;) {
    std::size_t stop = text.find(' ', w);
    if ((text[w] == '\'' || text[w] == '"')) {  // to the closing quote
      const std::size_t close = text.find(text[w], w + 1);
      if (close != std::string::npos && close < at) stop = text.find(' ', close);
    }
    if (stop == std::string::npos || stop > at) stop = at;
    const std::string word = text.substr(w, stop - w);
    if (!word.empty() && word.back() == ':' && IsFileWord(word)) return true;
    w = stop + 1;
  }
  return false;
}

}  // namespace

std::string NameFlags(const CLI::App& app, const std::string& message, bool* named) {
  if (named) *named = false;
  std::vector<const CLI::Option*> parsed;
  ParsedOptions(app, &parsed);
  std::string out = message;
  for (const FieldBinding& b : FieldBindings()) {
    if (std::find(parsed.begin(), parsed.end(), b.option) == parsed.end()) continue;
    for (std::size_t at = out.find(b.field); at != std::string::npos; at = out.find(b.field, at + 1)) {
      const std::size_t end = at + b.field.size();
      // A word of its own ("layers", not "max_layers" nor the "shard" of
      // "navigation-shard-00001-of-00003.json"), the subject of a rule.
      const bool starts = at == 0 || out[at - 1] == ' ' || out[at - 1] == '(';
      const bool ends = end == out.size() || (!IsFieldChar(out[end]) && out[end] != '-') ||
                        (out[end] == '.' && (end + 1 == out.size() || out[end + 1] == ' '));
      if (!starts || !ends || !(RuleFollows(out, end) || RuleBefore(out, at))) continue;
      // Not a message about a file: one that names a file first ("x.json:
      // shard must be K/N", "npy: 'a.npy': ...") is bad input, whatever
      // fields it names next.
      if (NamesAFileBefore(out, at)) break;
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
