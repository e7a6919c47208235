// Fuzzes the LLM reply parser: the chat-completions body and, through it,
// the {"target", "reference"} extraction from the model's content.
#include <cstdint>
#include <string>

#include "fuzz_input.h"
#include "robohop/llm/llm_parser.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  robohop::fuzz::ExpectOnlyRobohopErrors([&] {
    const robohop::LlmRelationalParse parsed = robohop::ParseChatReply(text, "fuzz");
    if (parsed.target.empty()) __builtin_trap();
  });
  robohop::fuzz::ExpectOnlyRobohopErrors([&] { robohop::ParseRelationalContent(text); });
  return 0;
}
