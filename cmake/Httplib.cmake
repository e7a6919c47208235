# cpp-httplib as one interface target, robohop_httplib, for every module
# that includes httplib.h (llm's client, server's viewer).
# Debian's libcpp-httplib-dev is a compiled library (libcpp-httplib.so) whose
# pkg-config file carries the CPPHTTPLIB_*_SUPPORT defines it was built with;
# they are INTERFACE so every translation unit including httplib.h (the tests'
# server too) sees the same class layout. Without the .pc file, httplib.h is
# taken to be the upstream header-only single file.
add_library(robohop_httplib INTERFACE)
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(CPP_HTTPLIB QUIET IMPORTED_TARGET cpp-httplib)
endif()
if(CPP_HTTPLIB_FOUND)
  target_link_libraries(robohop_httplib INTERFACE PkgConfig::CPP_HTTPLIB)
else()
  find_path(HTTPLIB_INCLUDE_DIR httplib.h REQUIRED)
  target_include_directories(robohop_httplib INTERFACE ${HTTPLIB_INCLUDE_DIR})
  find_package(OpenSSL 1.1.1 QUIET)
  if(OpenSSL_FOUND)
    target_compile_definitions(robohop_httplib INTERFACE CPPHTTPLIB_OPENSSL_SUPPORT)
    target_link_libraries(robohop_httplib INTERFACE OpenSSL::SSL OpenSSL::Crypto)
  endif()
endif()
target_link_libraries(robohop_httplib INTERFACE Threads::Threads)
