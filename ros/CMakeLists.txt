# robohop on ROS 1 (Debian 12's roscpp, rosbag_storage, tf2_ros): the nodes
# robohop_navigator and robohop_sim, the teach-run bag writer, the bag
# plugin for `robohop map --bag`, messages/services, launch files and the
# ROS tests. Plain CMake, no catkin workspace: the messages are generated
# with gencpp/genpy's own scripts, and build/ros/robohop_ros is a ROS
# package (package.xml, bin/, launch/) for rospack and roslaunch.
# Only the nodes and rosbag_plugin.cc include ROS headers, and they are
# C++17 (ROS 1's generated messages are not C++20); the bridge library
# (bridge/*.h, ROS-free) holds the rest, in robohop's C++20.

set(ROBOHOP_WITH_ROS AUTO CACHE STRING "ROS 1 nodes: AUTO, ON or OFF")
set_property(CACHE ROBOHOP_WITH_ROS PROPERTY STRINGS AUTO ON OFF)
set(ROBOHOP_ROS_ENABLED OFF)
set(ros_missing "")
if(NOT ROBOHOP_WITH_ROS STREQUAL "OFF")
  pkg_check_modules(ROS1 QUIET IMPORTED_TARGET roscpp tf2_ros)
  find_library(ROSBAG_STORAGE_LIBRARY rosbag_storage)
  find_library(ROSLZ4_LIBRARY roslz4)
  find_path(ROSBAG_INCLUDE_DIR rosbag/bag.h)
  # Debian's rosbag/bag.h includes pluginlib's ROS 2 headers (pluginlib-dev).
  find_path(PLUGINLIB_INCLUDE_DIR pluginlib/class_loader.hpp PATH_SUFFIXES pluginlib)
  find_path(CLASS_LOADER_INCLUDE_DIR class_loader/multi_library_class_loader.hpp PATH_SUFFIXES class_loader)
  find_path(RCPPUTILS_INCLUDE_DIR rcpputils/shared_library.hpp PATH_SUFFIXES rcpputils)
  find_path(RCUTILS_INCLUDE_DIR rcutils/types.h PATH_SUFFIXES rcutils)
  find_path(AMENT_INDEX_INCLUDE_DIR ament_index_cpp/get_package_prefix.hpp PATH_SUFFIXES ament_index_cpp)
  find_program(ROS_PYTHON /usr/bin/python3)
  foreach(v ROS1_FOUND ROSBAG_STORAGE_LIBRARY ROSLZ4_LIBRARY ROSBAG_INCLUDE_DIR PLUGINLIB_INCLUDE_DIR
            CLASS_LOADER_INCLUDE_DIR RCPPUTILS_INCLUDE_DIR RCUTILS_INCLUDE_DIR AMENT_INDEX_INCLUDE_DIR ROS_PYTHON)
    if(NOT ${v})
      list(APPEND ros_missing ${v})
    endif()
  endforeach()
  if(NOT EXISTS /usr/lib/gencpp/gen_cpp.py OR NOT EXISTS /usr/lib/genpy/genmsg_py.py)
    list(APPEND ros_missing gencpp/genpy)
  endif()
  if(ros_missing STREQUAL "")
    set(ROBOHOP_ROS_ENABLED ON)
  elseif(ROBOHOP_WITH_ROS STREQUAL "ON")
    message(FATAL_ERROR "robohop: ROBOHOP_WITH_ROS=ON but ROS 1 is incomplete (${ros_missing}); run scripts/install_deps.sh")
  endif()
endif()
if(NOT ROBOHOP_ROS_ENABLED)
  if(ROBOHOP_WITH_ROS STREQUAL "OFF")
    message(STATUS "robohop: ROS 1 nodes OFF (ROBOHOP_WITH_ROS=OFF)")
  else()
    message(STATUS "robohop: ROS 1 nodes OFF: not found (${ros_missing}); scripts/install_deps.sh installs Debian's ROS 1")
  endif()
  return()
endif()
message(STATUS "robohop: ROS 1 nodes ON (roscpp ${ROS1_roscpp_VERSION})")

# --- messages and services (gencpp headers, genpy modules) ---
set(ros_pkg robohop_ros)
set(ros_gen ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(ros_pkg_dir ${CMAKE_CURRENT_BINARY_DIR}/${ros_pkg})   # the ROS package rospack finds
set(ros_py_dir ${CMAKE_CURRENT_BINARY_DIR}/python)        # PYTHONPATH for robohop_ros.msg / .srv
set(ros_msgs msg/NavigatorStatus.msg)
set(ros_srvs srv/LoadMap.srv srv/SetGoal.srv srv/ResetPose.srv)
set(ros_includes -I ${ros_pkg}:${CMAKE_CURRENT_SOURCE_DIR}/msg -I std_msgs:/usr/share/std_msgs/msg
                 -I geometry_msgs:/usr/share/geometry_msgs/msg -I sensor_msgs:/usr/share/sensor_msgs/msg)
set(ros_gen_outputs "")
set(ros_py_msg_outputs "")
set(ros_py_srv_outputs "")
foreach(f ${ros_msgs} ${ros_srvs})
  get_filename_component(name ${f} NAME_WE)
  get_filename_component(kind ${f} DIRECTORY)
  set(headers ${ros_gen}/${ros_pkg}/${name}.h)
  if(kind STREQUAL "srv")
    list(APPEND headers ${ros_gen}/${ros_pkg}/${name}Request.h ${ros_gen}/${ros_pkg}/${name}Response.h)
    set(py_script /usr/lib/genpy/gensrv_py.py)
    set(py_out ${ros_py_dir}/${ros_pkg}/srv/_${name}.py)
    list(APPEND ros_py_srv_outputs ${py_out})
  else()
    set(py_script /usr/lib/genpy/genmsg_py.py)
    set(py_out ${ros_py_dir}/${ros_pkg}/msg/_${name}.py)
    list(APPEND ros_py_msg_outputs ${py_out})
  endif()
  add_custom_command(OUTPUT ${headers}
    COMMAND ${ROS_PYTHON} /usr/lib/gencpp/gen_cpp.py ${CMAKE_CURRENT_SOURCE_DIR}/${f} -p ${ros_pkg}
            -o ${ros_gen}/${ros_pkg} -e /usr/share/gencpp ${ros_includes}
    DEPENDS ${f} COMMENT "gencpp ${ros_pkg}/${name}")
  add_custom_command(OUTPUT ${py_out}
    COMMAND ${ROS_PYTHON} ${py_script} ${CMAKE_CURRENT_SOURCE_DIR}/${f} -p ${ros_pkg}
            -o ${ros_py_dir}/${ros_pkg}/${kind} ${ros_includes}
    DEPENDS ${f} COMMENT "genpy ${ros_pkg}/${name}")
  list(APPEND ros_gen_outputs ${headers})
endforeach()
add_custom_command(OUTPUT ${ros_py_dir}/${ros_pkg}/__init__.py ${ros_py_dir}/${ros_pkg}/msg/__init__.py
                          ${ros_py_dir}/${ros_pkg}/srv/__init__.py
  COMMAND ${CMAKE_COMMAND} -E touch ${ros_py_dir}/${ros_pkg}/__init__.py
  COMMAND ${ROS_PYTHON} /usr/lib/genpy/genmsg_py.py --initpy -p ${ros_pkg} -o ${ros_py_dir}/${ros_pkg}/msg
  COMMAND ${ROS_PYTHON} /usr/lib/genpy/gensrv_py.py --initpy -p ${ros_pkg} -o ${ros_py_dir}/${ros_pkg}/srv
  DEPENDS ${ros_py_msg_outputs} ${ros_py_srv_outputs} COMMENT "genpy ${ros_pkg} __init__")
add_custom_target(robohop_ros_messages ALL DEPENDS ${ros_gen_outputs} ${ros_py_dir}/${ros_pkg}/__init__.py
                  ${ros_py_dir}/${ros_pkg}/msg/__init__.py ${ros_py_dir}/${ros_pkg}/srv/__init__.py)

# --- the ROS package folder: package.xml, msg/, srv/, launch files, node executables ---
# rosmsg / rossrv show robohop_ros/... read msg/ and srv/ of the package
# folder that ROS_PACKAGE_PATH (build/ros) finds.
configure_file(package.xml ${ros_pkg_dir}/package.xml COPYONLY)
foreach(f ${ros_msgs} ${ros_srvs} launch/sim_navigator.launch launch/robot.launch)
  configure_file(${f} ${ros_pkg_dir}/${f} COPYONLY)
endforeach()
install(FILES package.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/${ros_pkg})
install(FILES ${ros_msgs} DESTINATION ${CMAKE_INSTALL_DATADIR}/${ros_pkg}/msg)
install(FILES ${ros_srvs} DESTINATION ${CMAKE_INSTALL_DATADIR}/${ros_pkg}/srv)

# --- the ROS-free bridge (robohop C++20) ---
add_library(robohop_ros_bridge STATIC bridge/navigator_bridge.cc bridge/sim_bridge.cc)
target_include_directories(robohop_ros_bridge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(robohop_ros_bridge PUBLIC opencv_core
  PRIVATE robohop_navigation robohop_report robohop_simulation robohop_storage robohop_visualization robohop_mapping
          fmt::fmt)

# --- ROS translation units (C++17) ---
set(ros_extra_includes ${ROSBAG_INCLUDE_DIR} ${PLUGINLIB_INCLUDE_DIR} ${CLASS_LOADER_INCLUDE_DIR}
                       ${RCPPUTILS_INCLUDE_DIR} ${RCUTILS_INCLUDE_DIR} ${AMENT_INDEX_INCLUDE_DIR})
function(robohop_ros_target target)
  set_target_properties(${target} PROPERTIES CXX_STANDARD 17)
  target_include_directories(${target} PRIVATE ${ros_gen} ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
  target_include_directories(${target} SYSTEM PRIVATE ${ros_extra_includes})
  # Boost/ROS headers are not warning-clean.
  target_compile_options(${target} PRIVATE -Wno-deprecated-declarations -Wno-unused-parameter)
  add_dependencies(${target} robohop_ros_messages)
endfunction()

foreach(node navigator sim)
  add_executable(robohop_${node} nodes/${node}_node.cc)
  robohop_ros_target(robohop_${node})
  target_link_libraries(robohop_${node} PRIVATE robohop_ros_bridge PkgConfig::ROS1)
  set_target_properties(robohop_${node} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${ros_pkg_dir}/bin)
endforeach()
add_executable(robohop_teach_bag nodes/teach_bag.cc)
robohop_ros_target(robohop_teach_bag)
target_link_libraries(robohop_teach_bag PRIVATE robohop_ros_bridge PkgConfig::ROS1 ${ROSBAG_STORAGE_LIBRARY}
                      ${ROSLZ4_LIBRARY})
set_target_properties(robohop_teach_bag PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${ros_pkg_dir}/bin)

# librobohop_rosbag.so: `robohop map --bag` loads it (core/bag.h).
add_library(robohop_rosbag MODULE bridge/rosbag_plugin.cc)
robohop_ros_target(robohop_rosbag)
target_link_libraries(robohop_rosbag PRIVATE PkgConfig::ROS1 ${ROSBAG_STORAGE_LIBRARY} ${ROSLZ4_LIBRARY})
set_target_properties(robohop_rosbag PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${ROBOHOP_PLUGIN_OUTPUT_DIR})
install(TARGETS robohop_rosbag LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/robohop)
install(TARGETS robohop_navigator robohop_sim robohop_teach_bag RUNTIME DESTINATION ${CMAKE_INSTALL_LIBDIR}/robohop_ros)
add_dependencies(robohop robohop_rosbag)

# --- tests: the bridges without ROS; then each ROS test starts its own roscore ---
if(ROBOHOP_BUILD_TESTS)
  add_executable(robohop_ros_bridge_test bridge/bridges_test.cc)
  target_link_libraries(robohop_ros_bridge_test PRIVATE robohop_ros_bridge robohop_mapping robohop_storage robohop_report
                        robohop_sessions robohop_testing GTest::gtest GTest::gtest_main)
  target_compile_definitions(robohop_ros_bridge_test PRIVATE ROBOHOP_TEST_MODELS_DIR="${PROJECT_BINARY_DIR}/test_models")
  add_dependencies(robohop_ros_bridge_test robohop_test_models)
  gtest_discover_tests(robohop_ros_bridge_test WORKING_DIRECTORY ${PROJECT_BINARY_DIR} DISCOVERY_TIMEOUT 300)
  add_custom_target(robohop_ros_all ALL DEPENDS robohop_navigator robohop_sim robohop_teach_bag robohop_rosbag)
  foreach(t closed_loop merged_map safety bag_import launch_files messages)
    add_test(NAME ros_${t}
             COMMAND ${ROS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test/test_ros.py ${t}
                     --build ${PROJECT_BINARY_DIR} --robohop $<TARGET_FILE:robohop>)
    # Skipped only on the one line test_ros.py prints, first, when a ROS
    # tool is missing (a log line that merely contains "SKIPPED" is no skip).
    set_tests_properties(ros_${t} PROPERTIES RUN_SERIAL TRUE TIMEOUT 300 SKIP_REGULAR_EXPRESSION
                         "^SKIPPED: ros[a-z]+ not found \\(scripts/install_deps.sh installs Debian's ROS 1\\)\n")
  endforeach()
endif()
