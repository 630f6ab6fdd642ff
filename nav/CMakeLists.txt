# librover_nav: the pure core (C++ and Eigen only). Grids, poses, planners, controllers, map
# server, waypoints, modes and the mode manager.
file(GLOB ROVER_NAV_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(rover_nav STATIC ${ROVER_NAV_SOURCES})
target_include_directories(rover_nav PUBLIC ${ROVER_SOURCE_ROOT})
target_link_libraries(rover_nav PUBLIC Eigen3::Eigen)

# rover_nav_io: JSON binding of nav parameters (and the generic JSON archive every module uses).
file(GLOB ROVER_NAV_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cc)
if(ROVER_NAV_IO_SOURCES)
  add_library(rover_nav_io STATIC ${ROVER_NAV_IO_SOURCES})
  target_link_libraries(rover_nav_io PUBLIC rover_nav nlohmann_json::nlohmann_json)
else()
  add_library(rover_nav_io INTERFACE)
  target_link_libraries(rover_nav_io INTERFACE rover_nav nlohmann_json::nlohmann_json)
endif()
