robohop_module(NAME localization
  SOURCES localizer.cc verification.cc alignment.cc
  DEPS robohop_core robohop_localization_index robohop_keypoints robohop_graph robohop_mapping robohop_storage
  TESTS retrieval_test.cc localizer_test.cc verification_test.cc alignment_test.cc stored_index_test.cc
  TEST_DEPS robohop_simulation)

# The retrieval index (index.h, issue 28) and the exact GEMM retrieval it
# wraps (retrieval.h), and the indexes stored in map files (stored_index.h):
# a library of its own that needs only core, graph and storage, so that
# queries (above localization in the module order: its CLIP text ranking
# searches the index) links it too. FAISS (Debian's libfaiss-dev) is
# optional: without it the index has the exact kind alone. index.cc is the
# one file including it.
find_package(OpenMP QUIET COMPONENTS CXX)
if(OpenMP_CXX_FOUND)
  find_package(faiss CONFIG QUIET)
endif()
add_library(robohop_localization_index STATIC index.cc retrieval.cc stored_index.cc)
target_include_directories(robohop_localization_index PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(robohop_localization_index PUBLIC robohop_core robohop_graph robohop_storage PRIVATE fmt::fmt)
if(TARGET faiss)
  target_link_libraries(robohop_localization_index PRIVATE faiss)
  target_compile_definitions(robohop_localization_index PRIVATE ROBOHOP_HAVE_FAISS=1)
  message(STATUS "robohop: retrieval index with FAISS ${faiss_VERSION}")
else()
  target_compile_definitions(robohop_localization_index PRIVATE ROBOHOP_HAVE_FAISS=0)
  message(STATUS "robohop: retrieval index without FAISS (libfaiss-dev not found): exact only")
endif()
if(ROBOHOP_BUILD_TESTS)
  add_executable(robohop_localization_index_test index_test.cc)
  target_link_libraries(robohop_localization_index_test PRIVATE robohop_localization_index robohop_testing
                        GTest::gtest GTest::gtest_main)
  gtest_discover_tests(robohop_localization_index_test WORKING_DIRECTORY ${PROJECT_BINARY_DIR} DISCOVERY_TIMEOUT 300)
endif()
