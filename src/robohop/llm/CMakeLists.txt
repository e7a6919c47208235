# The LLM relational-query parser: an OpenAI-compatible chat-completions
# client (cpp-httplib, cmake/Httplib.cmake) that turns "the closest seat to
# the coffee shop" into a target and a reference description. Plain http
# (local servers) always works; https needs cpp-httplib with OpenSSL.
robohop_module(NAME llm
  SOURCES llm_parser.cc
  DEPS robohop_core nlohmann_json::nlohmann_json Threads::Threads robohop_httplib
  TESTS llm_parser_test.cc)
