# Controllers that turn observations into (v, omega) (issue 5). Skeleton.
robohop_module(NAME navigation
  SOURCES navigation_placeholder.cc
  DEPS robohop_core robohop_planning robohop_localization robohop_mapping)
