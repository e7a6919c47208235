# The LLM relational-query parser: an OpenAI-compatible chat-completions
# client (cpp-httplib) that turns "the closest seat to the coffee shop" into a
# target and a reference description. Plain http (local servers) always
# works; https needs cpp-httplib with OpenSSL.
robohop_module(NAME llm
  SOURCES llm_parser.cc
  DEPS robohop_core nlohmann_json::nlohmann_json Threads::Threads
  TESTS llm_parser_test.cc)

# Debian's libcpp-httplib-dev is a compiled library (libcpp-httplib.so) whose
# pkg-config file carries the CPPHTTPLIB_*_SUPPORT defines it was built with;
# they are PUBLIC so every translation unit including httplib.h (the tests'
# server too) sees the same class layout. Without the .pc file, httplib.h is
# taken to be the upstream header-only single file.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(CPP_HTTPLIB QUIET IMPORTED_TARGET cpp-httplib)
endif()
if(CPP_HTTPLIB_FOUND)
  target_link_libraries(robohop_llm PUBLIC PkgConfig::CPP_HTTPLIB)
else()
  find_path(HTTPLIB_INCLUDE_DIR httplib.h REQUIRED)
  target_include_directories(robohop_llm PUBLIC ${HTTPLIB_INCLUDE_DIR})
  find_package(OpenSSL 1.1.1 QUIET)
  if(OpenSSL_FOUND)
    target_compile_definitions(robohop_llm PUBLIC CPPHTTPLIB_OPENSSL_SUPPORT)
    target_link_libraries(robohop_llm PUBLIC OpenSSL::SSL OpenSSL::Crypto)
  endif()
endif()
