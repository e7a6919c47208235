# Neural models through libtorch. Torch headers stay in this module's .cc
# files; without Torch the same public API throws a message saying how to
# enable it. (Skeleton: the models issue fills SOURCES and TESTS.)
set(models_sources models_placeholder.cc)
robohop_module(NAME models
  SOURCES ${models_sources}
  DEPS robohop_core robohop_segmentation robohop_description robohop_text robohop_queries
       nlohmann_json::nlohmann_json)
