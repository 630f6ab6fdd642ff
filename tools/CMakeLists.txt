# tools/: the `rover` command line and the experiment runner, the only place that wires
# sim -> perception -> nav. Every tools/*.cc except main.cc goes into rover_tools so that the
# tests can call the same library functions the subcommands call.
file(GLOB ROVER_TOOLS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(REMOVE_ITEM ROVER_TOOLS_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cc)
add_library(rover_tools STATIC ${ROVER_TOOLS_SOURCES})
target_include_directories(rover_tools PUBLIC ${ROVER_SOURCE_ROOT})
target_include_directories(rover_tools SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(rover_tools PUBLIC ROVER_DEFAULT_ASSETS_DIR="${ROVER_ASSETS_DIR}")
target_link_libraries(rover_tools PUBLIC rover_nav rover_nav_io rover_sim_terrain rover_perception
                      nlohmann_json::nlohmann_json GDAL::GDAL ${OpenCV_LIBS} Threads::Threads)
foreach(optional_target rover_sim rover_sim_render rover_perception_octomap rover_perception_vlm
                        rover_perception_cv)
  if(TARGET ${optional_target})
    target_link_libraries(rover_tools PUBLIC ${optional_target})
  endif()
endforeach()

add_executable(rover ${CMAKE_CURRENT_SOURCE_DIR}/main.cc)
target_link_libraries(rover PRIVATE rover_tools)
