robohop_module(NAME core
  SOURCES rle.cc types.cc map.cc matrix.cc image_io.cc progress.cc atomic_file.cc plugin.cc video.cc bag.cc fault_point.cc
          limits.cc
  DEPS opencv_core opencv_imgproc Eigen3::Eigen PNG::PNG JPEG::JPEG TIFF::TIFF PkgConfig::WEBP ${CMAKE_DL_LIBS}
  TESTS error_test.cc rle_test.cc types_test.cc map_test.cc image_io_test.cc matrix_test.cc fields_test.cc
  TEST_DEPS ZLIB::ZLIB nlohmann_json::nlohmann_json)
# Only plugin.cc carries the (absolute) plugin folders, so that the other
# files compile the same in every clone (ccache).
set_source_files_properties(plugin.cc PROPERTIES COMPILE_DEFINITIONS
  "ROBOHOP_PLUGIN_BUILD_DIR=\"${ROBOHOP_PLUGIN_OUTPUT_DIR}\";ROBOHOP_PLUGIN_INSTALL_DIR=\"${CMAKE_INSTALL_FULL_LIBDIR}/robohop\"")

# librobohop_opencv_io.so: OpenCV's videoio and imgcodecs, loaded by
# video.cc and image_io.cc only when a video, a camera or an image format
# we do not decode ourselves is opened (opencv_io_plugin.h).
add_library(robohop_opencv_io MODULE opencv_io_plugin.cc)
target_include_directories(robohop_opencv_io PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(robohop_opencv_io PRIVATE opencv_core opencv_imgcodecs opencv_videoio)
set_target_properties(robohop_opencv_io PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${ROBOHOP_PLUGIN_OUTPUT_DIR})
install(TARGETS robohop_opencv_io LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/robohop)
if(TARGET robohop_core_test)
  add_dependencies(robohop_core_test robohop_opencv_io)
endif()
