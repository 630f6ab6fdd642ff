# One doctest binary per library target, registered with CTest. Test sources are globbed from the
# folder that mirrors the library: tests/nav/*_test.cc -> rover_nav_tests, and so on.
# Slow scenario tests carry the CTest label "scenario" and are excluded from the default run
# (ctest -LE scenario); run them with ctest -L scenario.
add_library(rover_doctest_main OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/doctest_main.cc)
target_link_libraries(rover_doctest_main PUBLIC doctest::doctest)

# rover_add_tests(NAME <binary> DIR <folder> LIBS <targets...>)
function(rover_add_tests)
  cmake_parse_arguments(T "" "NAME;DIR" "LIBS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${T_DIR}/*_test.cc)
  if(NOT sources)
    return()
  endif()
  foreach(lib ${T_LIBS})
    if(NOT TARGET ${lib})
      message(STATUS "tests: ${T_NAME} skipped (${lib} not built)")
      return()
    endif()
  endforeach()
  add_executable(${T_NAME} ${sources} $<TARGET_OBJECTS:rover_doctest_main>)
  target_include_directories(${T_NAME} PRIVATE ${ROVER_SOURCE_ROOT})
  target_link_libraries(${T_NAME} PRIVATE doctest::doctest ${T_LIBS})
  target_compile_definitions(${T_NAME} PRIVATE
    ROVER_SOURCE_DIR="${ROVER_SOURCE_ROOT}"
    ROVER_REAL_DATA_DIR="${ROVER_SOURCE_ROOT}/../shared/data/real"
    ROVER_BIN="$<TARGET_FILE:rover>")
  add_test(NAME ${T_NAME} COMMAND ${T_NAME} --no-intro=true)
  set_tests_properties(${T_NAME} PROPERTIES TIMEOUT 300)
endfunction()

rover_add_tests(NAME rover_nav_tests DIR nav LIBS rover_nav rover_nav_io)
rover_add_tests(NAME rover_sim_terrain_tests DIR sim/terrain LIBS rover_sim_terrain)
rover_add_tests(NAME rover_sim_tests DIR sim LIBS rover_sim)
rover_add_tests(NAME rover_sim_render_tests DIR sim/render LIBS rover_sim_render)
rover_add_tests(NAME rover_perception_tests DIR perception LIBS rover_perception)
rover_add_tests(NAME rover_perception_octomap_tests DIR perception/octomap LIBS rover_perception_octomap)
rover_add_tests(NAME rover_perception_vlm_tests DIR perception/vlm LIBS rover_perception_vlm)
if(TARGET rover_perception_vlm_tests)
  # the loopback HTTP server the VLM client is tested against (Debian's libcpp-httplib-dev)
  find_library(ROVER_CPP_HTTPLIB cpp-httplib REQUIRED)
  target_link_libraries(rover_perception_vlm_tests PRIVATE ${ROVER_CPP_HTTPLIB} Threads::Threads)
endif()
rover_add_tests(NAME rover_perception_cv_tests DIR perception/image LIBS rover_perception_cv)
rover_add_tests(NAME rover_tools_tests DIR tools LIBS rover_tools)
if(TARGET rover_tools_tests)
  add_dependencies(rover_tools_tests rover)
endif()

# Slow end-to-end scenario runs (closed-loop traversals): label "scenario", not run by CI.
file(GLOB scenario_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenario/*_test.cc)
if(scenario_sources AND TARGET rover_tools)
  add_executable(rover_scenario_tests ${scenario_sources} $<TARGET_OBJECTS:rover_doctest_main>)
  target_include_directories(rover_scenario_tests PRIVATE ${ROVER_SOURCE_ROOT})
  target_link_libraries(rover_scenario_tests PRIVATE doctest::doctest rover_tools)
  target_compile_definitions(rover_scenario_tests PRIVATE ROVER_SOURCE_DIR="${ROVER_SOURCE_ROOT}"
    ROVER_BIN="$<TARGET_FILE:rover>")
  add_test(NAME rover_scenario_tests COMMAND rover_scenario_tests --no-intro=true)
  set_tests_properties(rover_scenario_tests PROPERTIES LABELS scenario TIMEOUT 3600)
endif()
