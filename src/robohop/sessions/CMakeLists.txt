# Multi-session maps (issue 26): links across sessions (links.h), stale marks (stale.h), merging maps (merge.h);
# the join of a sharded build's shards (shards.h, issue 27).
robohop_module(NAME sessions
  SOURCES links.cc merge.cc stale.cc shards.cc
  DEPS robohop_core robohop_graph robohop_keypoints robohop_localization robohop_mapping robohop_storage fmt::fmt
  TESTS links_test.cc merge_test.cc stale_test.cc shards_test.cc
  TEST_DEPS robohop_simulation)

# The two-session demo map the planning and navigation tests drive (merged_demo.h); tests only.
add_library(robohop_sessions_testing STATIC merged_demo.cc)
target_link_libraries(robohop_sessions_testing PUBLIC robohop_sessions robohop_mapping PRIVATE robohop_simulation)
