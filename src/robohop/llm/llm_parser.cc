#include "robohop/llm/llm_parser.h"

#include <httplib.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "robohop/core/error.h"

namespace robohop {
namespace {

constexpr size_t kMaxFieldChars = 200;
constexpr const char* kChatPath = "/chat/completions";

struct ParsedUrl {
  std::string scheme, host, path;
  int port = 0;
};

// Parses scheme://host[:port][/path]; returns "" or the reason it is bad.
std::string ParseUrl(const std::string& url, ParsedUrl* out) {
  const size_t sep = url.find("://");
  if (sep == std::string::npos) return "must start with http:// or https://";
  std::string scheme = url.substr(0, sep);
  std::transform(scheme.begin(), scheme.end(), scheme.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (scheme != "http" && scheme != "https") {
    return "scheme '" + scheme + "' is not http or https";
  }
#ifndef CPPHTTPLIB_OPENSSL_SUPPORT
  if (scheme == "https") return "https needs robohop built with OpenSSL; use http";
#endif
  const std::string rest = url.substr(sep + 3);
  const size_t slash = rest.find('/');
  const std::string authority = rest.substr(0, slash);
  std::string path = slash == std::string::npos ? "" : rest.substr(slash);
  if (path.find_first_of("?#") != std::string::npos) return "must not have a query or fragment";
  std::string host = authority, port_text;
  if (!authority.empty() && authority[0] == '[') {  // [IPv6]:port
    const size_t close = authority.find(']');
    if (close == std::string::npos) return "has an unclosed '[' in the host";
    host = authority.substr(1, close - 1);
    if (close + 1 < authority.size()) {
      if (authority[close + 1] != ':') return "has junk after the IPv6 host";
      port_text = authority.substr(close + 2);
    }
  } else if (const size_t colon = authority.rfind(':'); colon != std::string::npos) {
    host = authority.substr(0, colon);
    port_text = authority.substr(colon + 1);
  }
  if (host.empty()) return "has no host";
  if (host.find_first_of(" @") != std::string::npos) return "has a bad host '" + host + "'";
  int port = scheme == "https" ? 443 : 80;
  if (!port_text.empty() || authority.find(':') != std::string::npos) {
    if (port_text.empty() || port_text.size() > 5 ||
        !std::all_of(port_text.begin(), port_text.end(),
                     [](unsigned char c) { return std::isdigit(c); })) {
      return "has a bad port '" + port_text + "'";
    }
    port = std::stoi(port_text);
    if (port < 1 || port > 65535) return "has a port out of range";
  }
  while (!path.empty() && path.back() == '/') path.pop_back();
  const std::string chat = kChatPath;
  if (path.size() < chat.size() || path.compare(path.size() - chat.size(), chat.size(), chat) != 0) {
    path += chat;
  }
  *out = {scheme, host, path, port};
  return "";
}

std::string Trim(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string Excerpt(const std::string& s, size_t n = 200) {
  std::string out = s.size() > n ? s.substr(0, n) + "..." : s;
  std::replace(out.begin(), out.end(), '\n', ' ');
  return out;
}

// End (one past the closing brace) of the balanced {...} starting at `begin`,
// skipping braces inside JSON strings; npos when unbalanced.
size_t MatchBrace(const std::string& s, size_t begin) {
  int depth = 0;
  bool in_string = false, escaped = false;
  for (size_t i = begin; i < s.size(); ++i) {
    const char c = s[i];
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '{') {
      ++depth;
    } else if (c == '}' && --depth == 0) {
      return i + 1;
    }
  }
  return std::string::npos;
}

std::string Field(const nlohmann::json& j, const char* name) {
  Require(j.contains(name), std::string("LLM reply has no \"") + name + "\" field");
  Require(j[name].is_string(), std::string("LLM reply field \"") + name + "\" is not a string");
  const std::string value = Lower(Trim(j[name].get<std::string>()));
  Require(!value.empty(), std::string("LLM reply field \"") + name + "\" is empty");
  Require(value.size() <= kMaxFieldChars, std::string("LLM reply field \"") + name +
                                              "\" is longer than " +
                                              std::to_string(kMaxFieldChars) + " characters");
  return value;
}

// scheme://host:port, with an IPv6 host in brackets.
std::string Origin(const std::string& scheme, const std::string& host, int port) {
  const bool v6 = host.find(':') != std::string::npos;
  return scheme + "://" + (v6 ? "[" + host + "]" : host) + ":" + std::to_string(port);
}

}  // namespace

bool LlmOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (url.empty()) return fail("LlmOptions.url is empty (want e.g. http://127.0.0.1:8080/v1)");
  ParsedUrl parsed;
  if (const std::string why = ParseUrl(url, &parsed); !why.empty()) {
    return fail("LlmOptions.url '" + url + "' " + why);
  }
  if (Trim(model).empty()) return fail("LlmOptions.model is empty");
  std::string range;
  if (!fields::CheckRanges(*this, &range)) return fail("LlmOptions." + range);
  return true;
}

const std::string& RelationalSystemPrompt() {
  static const std::string prompt =
      "You parse a robot navigation instruction that names a goal object relative to "
      "another object, such as \"the closest seat to the coffee shop\". Identify the "
      "target (the object the robot must reach) and the reference (the object it is "
      "described relative to). Write each as a short visual description of a physical "
      "object (a few words, e.g. \"chair\", \"coffee shop counter\") suitable for "
      "matching with CLIP image features; drop spatial words such as closest, nearest, "
      "next to. Reply with strict JSON only, exactly {\"target\": \"...\", "
      "\"reference\": \"...\"}, with no prose, no markdown and no other keys.";
  return prompt;
}

LlmRelationalParse ParseRelationalContent(const std::string& content) {
  for (size_t begin = content.find('{'); begin != std::string::npos;
       begin = content.find('{', begin + 1)) {
    const size_t end = MatchBrace(content, begin);
    if (end == std::string::npos) break;
    nlohmann::json j = nlohmann::json::parse(content.begin() + static_cast<std::ptrdiff_t>(begin),
                                             content.begin() + static_cast<std::ptrdiff_t>(end),
                                             nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded() || !j.is_object()) continue;
    return {Field(j, "target"), Field(j, "reference")};
  }
  throw Error("LLM reply content has no JSON object: '" + Excerpt(content) + "'");
}

LlmRelationalParser::LlmRelationalParser(LlmOptions options) : options_(std::move(options)) {
  std::string error;
  Require(options_.IsValid(&error), error);
  ParsedUrl parsed;
  ParseUrl(options_.url, &parsed);
  scheme_ = parsed.scheme;
  host_ = parsed.host;
  port_ = parsed.port;
  path_ = parsed.path;
}

std::string LlmRelationalParser::Endpoint() const {
  return Origin(scheme_, host_, port_) + path_;
}

LlmRelationalParse LlmRelationalParser::Parse(const std::string& sentence) const {
  Require(!Trim(sentence).empty(), "LLM parse: the query sentence is empty");
  const std::string where = "LLM endpoint " + Endpoint();

  nlohmann::json body = {
      {"model", options_.model},
      {"messages",
       nlohmann::json::array({{{"role", "system"}, {"content", RelationalSystemPrompt()}},
                              {{"role", "user"}, {"content", sentence}}})},
      {"temperature", 0},
      {"response_format", {{"type", "json_object"}}},
  };

  httplib::Client client(Origin(scheme_, host_, port_));
  Require(client.is_valid(), where + ": cannot create an HTTP client");
  const auto timeout = std::chrono::duration_cast<std::chrono::microseconds>(
      std::chrono::duration<double>(options_.timeout_s));
  client.set_connection_timeout(timeout);
  client.set_read_timeout(timeout);
  client.set_write_timeout(timeout);
  client.set_keep_alive(false);

  httplib::Headers headers = {{"Accept", "application/json"}};
  if (!options_.api_key_env.empty()) {
    if (const char* key = std::getenv(options_.api_key_env.c_str()); key && *key) {
      headers.emplace("Authorization", std::string("Bearer ") + key);  // never logged
    }
  }

  const auto start = std::chrono::steady_clock::now();
  httplib::Result result = client.Post(path_, headers, body.dump(), "application/json");
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!result) {
    const httplib::Error err = result.error();
    const bool timed_out = err == httplib::Error::ConnectionTimeout ||
                           ((err == httplib::Error::Read || err == httplib::Error::Write) &&
                            elapsed >= 0.9 * options_.timeout_s);
    if (timed_out) {
      throw Error(where + ": timed out after " + std::to_string(options_.timeout_s) +
                  " s (LlmOptions.timeout_s)");
    }
    throw Error(where + ": request failed (" + httplib::to_string(err) + ")");
  }
  if (result->status < 200 || result->status >= 300) {
    throw Error(where + ": HTTP status " + std::to_string(result->status) + ": " +
                Excerpt(result->body));
  }
  return ParseChatReply(result->body, where);
}

LlmRelationalParse ParseChatReply(const std::string& body, const std::string& where) {
  const nlohmann::json reply = nlohmann::json::parse(body, nullptr, false);
  Require(!reply.is_discarded(), where + ": reply is not JSON: '" + Excerpt(body) + "'");
  const nlohmann::json* content = nullptr;
  if (reply.is_object() && reply.contains("choices") && reply["choices"].is_array() &&
      !reply["choices"].empty() && reply["choices"][0].is_object() &&
      reply["choices"][0].contains("message") && reply["choices"][0]["message"].is_object() &&
      reply["choices"][0]["message"].contains("content")) {
    content = &reply["choices"][0]["message"]["content"];
  }
  Require(content && content->is_string(),
          where + ": reply has no string choices[0].message.content: '" + Excerpt(body) + "'");
  try {
    return ParseRelationalContent(content->get<std::string>());
  } catch (const Error& e) {
    throw Error(where + ": " + e.what());
  }
}

LlmRelationalParse ParseWithFallback(
    const LlmRelationalParser& parser, const std::string& sentence,
    const std::function<std::optional<LlmRelationalParse>(const std::string&)>& fallback,
    std::string* warning) {
  if (warning) warning->clear();
  std::string why;
  try {
    return parser.Parse(sentence);
  } catch (const Error& e) {
    why = e.what();
  }
  std::optional<LlmRelationalParse> parsed;
  if (fallback) parsed = fallback(sentence);
  if (!parsed) {
    throw Error("LLM parse failed (" + why + ") and the built-in parser could not parse '" +
                sentence + "'");
  }
  if (warning) *warning = "LLM parse failed (" + why + "); used the built-in parser";
  return *parsed;
}

}  // namespace robohop
