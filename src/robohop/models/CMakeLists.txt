# Neural models through libtorch (SAM, FastSAM, DINOv2/DINO, CLIP). Torch
# headers stay in this module's *_torch.cc files; without Torch the same
# public API throws TorchDisabledMessage() (the *_stub.cc files).

# --- folders, runtime, describers, CLIP text (block A) ---
set(models_sources_a model_folder.cc)
set(models_torch_sources_a)
set(models_stub_sources_a)
set(models_tests_a)
# --- end block A ---

# --- SAM / FastSAM segmenters (block B) ---
set(models_sources_b)
set(models_torch_sources_b)
set(models_stub_sources_b)
set(models_tests_b)
# --- end block B ---

set(models_sources ${models_sources_a} ${models_sources_b})
set(models_tests ${models_tests_a} ${models_tests_b})
if(ROBOHOP_TORCH_ENABLED)
  list(APPEND models_sources ${models_torch_sources_a} ${models_torch_sources_b})
else()
  list(APPEND models_sources ${models_stub_sources_a} ${models_stub_sources_b})
endif()

robohop_module(NAME models
  SOURCES ${models_sources}
  DEPS robohop_core robohop_segmentation robohop_description robohop_text robohop_queries
       nlohmann_json::nlohmann_json
  TESTS ${models_tests})

if(ROBOHOP_TORCH_ENABLED)
  target_link_libraries(robohop_models PRIVATE ${TORCH_LIBRARIES})
  target_compile_definitions(robohop_models PUBLIC ROBOHOP_TORCH_ENABLED=1)
endif()
