# librover_sim. Only sim/ includes Bullet or OSMesa; it knows nothing of perception or nav.

# rover_sim_terrain: scene specification and deterministic terrain generation (Eigen only).
file(GLOB ROVER_SIM_TERRAIN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/terrain/*.cc)
add_library(rover_sim_terrain STATIC ${ROVER_SIM_TERRAIN_SOURCES})
target_include_directories(rover_sim_terrain PUBLIC ${ROVER_SOURCE_ROOT})
target_link_libraries(rover_sim_terrain PUBLIC Eigen3::Eigen)

# rover_sim: Bullet world, rover, ray-cast sensors, safety monitor, energy meter.
file(GLOB ROVER_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(ROVER_SIM_SOURCES)
  add_library(rover_sim STATIC ${ROVER_SIM_SOURCES})
  target_include_directories(rover_sim PUBLIC ${ROVER_SOURCE_ROOT})
  target_include_directories(rover_sim SYSTEM PRIVATE ${BULLET_INCLUDE_DIRS})
  target_link_libraries(rover_sim PUBLIC rover_sim_terrain Threads::Threads PRIVATE ${BULLET_LIBRARIES})
endif()

# rover_sim_render: the camera. OSMesa when built with it, else a stub that throws (kHasOsmesa).
file(GLOB ROVER_SIM_RENDER_COMMON CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/render/*.cc)
list(FILTER ROVER_SIM_RENDER_COMMON EXCLUDE REGEX ".*/(osmesa_|no_osmesa).*\\.cc$")
if(ROVER_WITH_OSMESA)
  file(GLOB ROVER_SIM_RENDER_BACKEND CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/render/osmesa_*.cc)
else()
  file(GLOB ROVER_SIM_RENDER_BACKEND CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/render/no_osmesa*.cc)
endif()
if(ROVER_SIM_RENDER_COMMON OR ROVER_SIM_RENDER_BACKEND)
  add_library(rover_sim_render STATIC ${ROVER_SIM_RENDER_COMMON} ${ROVER_SIM_RENDER_BACKEND})
  target_include_directories(rover_sim_render PUBLIC ${ROVER_SOURCE_ROOT})
  target_link_libraries(rover_sim_render PUBLIC rover_sim_terrain)
  if(ROVER_WITH_OSMESA)
    target_link_libraries(rover_sim_render PRIVATE PkgConfig::OSMESA)
  endif()
endif()
