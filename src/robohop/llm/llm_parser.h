// Parses a relational navigation query ("the closest seat to the coffee
// shop") into a target and a reference object description with an LLM behind
// an OpenAI-compatible chat-completions endpoint (the paper uses GPT-4). Plain
// http (a local server) always works; https needs the OpenSSL build.
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "robohop/core/fields.h"

namespace robohop {

// The parsed query: both fields trimmed, lower-case, non-empty, <= 200 chars.
struct LlmRelationalParse {
  std::string target, reference;
};

struct LlmOptions {
  // A base like http://127.0.0.1:8080/v1 ("/chat/completions" is appended)
  // or the full .../chat/completions endpoint.
  std::string url;
  std::string model = "gpt-4o-mini";
  double timeout_s = 20;  // connection, read and write timeouts
  // Environment variable holding the API key, sent as "Authorization: Bearer"
  // when set and non-empty. Empty name: never send a key.
  std::string api_key_env = "ROBOHOP_LLM_API_KEY";

  // The fields, once (core/fields.h); `query` takes them as the group llm
  // of QueryRequest (--llm-url, --llm-model, ...).
  template <class V>
  void Describe(V& v) {
    v(url, {.name = "url", .doc = "OpenAI-compatible endpoint parsing relational queries (\"\": built-in)"});
    v(model, {.name = "model", .doc = "the LLM's model name"});
    v(timeout_s, {.name = "timeout_s", .range = fields::OpenClosed(0, 3600), .unit = "s",
                  .doc = "LLM request timeout (connection, read and write)"});
    v(api_key_env, {.name = "api_key_env",
                    .doc = "environment variable holding the API key (sent as a bearer token; \"\": none)"});
  }
  // The declared range (CheckRanges: "LlmOptions.timeout_s must be in (0,
  // 3600], got 0"), then a url that parses and a model that is not blank;
  // false with *error naming the field at fault (url, model, timeout_s).
  bool IsValid(std::string* error) const;
};

class LlmRelationalParser {
 public:
  // Throws robohop::Error when the options (the url above all) are invalid.
  explicit LlmRelationalParser(LlmOptions options);

  // One chat-completions request. Throws robohop::Error naming the endpoint
  // on a transport error, a timeout, an HTTP error status, a non-JSON reply or
  // a reply without a valid {"target", "reference"} object.
  LlmRelationalParse Parse(const std::string& sentence) const;

  const LlmOptions& options() const { return options_; }
  // The endpoint requests go to, e.g. http://127.0.0.1:8080/v1/chat/completions.
  std::string Endpoint() const;

 private:
  LlmOptions options_;
  std::string scheme_, host_, path_;
  int port_ = 0;
};

// The system prompt sent with every request.
const std::string& RelationalSystemPrompt();

// Extracts and validates the {"target", "reference"} object from a model's
// message content (bare JSON, ```-fenced JSON or JSON inside prose). Throws
// robohop::Error when there is none or it fails validation.
LlmRelationalParse ParseRelationalContent(const std::string& content);

// Parses an OpenAI-compatible chat-completions reply body: JSON with a string
// choices[0].message.content, then ParseRelationalContent. Throws
// robohop::Error prefixed with `where` (e.g. the endpoint) otherwise.
LlmRelationalParse ParseChatReply(const std::string& body, const std::string& where);

// parser.Parse(sentence); on robohop::Error calls `fallback` (e.g. the
// built-in rule parser) and sets *warning (when non-null) to
// "LLM parse failed (<why>); used the built-in parser". Clears *warning on
// success. Throws robohop::Error when the fallback is empty or gives nothing.
LlmRelationalParse ParseWithFallback(
    const LlmRelationalParser& parser, const std::string& sentence,
    const std::function<std::optional<LlmRelationalParse>(const std::string&)>& fallback,
    std::string* warning);

}  // namespace robohop
