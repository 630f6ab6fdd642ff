# librover_perception: builds on nav's core types; never includes Bullet or OSMesa. Each heavy
# library sits behind its own target.

# rover_perception: terrain assessment, elevation map + costmap, geometric and oracle classifiers.
file(GLOB ROVER_PERCEPTION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(ROVER_PERCEPTION_SOURCES)
  add_library(rover_perception STATIC ${ROVER_PERCEPTION_SOURCES})
  set(ROVER_PERCEPTION_USAGE PUBLIC)
else()
  add_library(rover_perception INTERFACE)
  set(ROVER_PERCEPTION_USAGE INTERFACE)
endif()
target_include_directories(rover_perception ${ROVER_PERCEPTION_USAGE} ${ROVER_SOURCE_ROOT})
target_link_libraries(rover_perception ${ROVER_PERCEPTION_USAGE} rover_nav)

# rover_perception_octomap: the safe mode's obstacle map.
file(GLOB ROVER_PERCEPTION_OCTOMAP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/octomap/*.cc)
if(ROVER_PERCEPTION_OCTOMAP_SOURCES)
  add_library(rover_perception_octomap STATIC ${ROVER_PERCEPTION_OCTOMAP_SOURCES})
  target_include_directories(rover_perception_octomap SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(rover_perception_octomap PUBLIC rover_perception PRIVATE ${OCTOMAP_LIBRARIES})
endif()

# rover_perception_vlm: the VLM client (libcurl) and the parsing of model answers (JSON).
file(GLOB ROVER_PERCEPTION_VLM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/vlm/*.cc)
list(FILTER ROVER_PERCEPTION_VLM_SOURCES EXCLUDE REGEX ".*/(curl_|no_curl).*\\.cc$")
if(ROVER_WITH_CURL)
  file(GLOB ROVER_PERCEPTION_VLM_BACKEND CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/vlm/curl_*.cc)
else()
  file(GLOB ROVER_PERCEPTION_VLM_BACKEND CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/vlm/no_curl*.cc)
endif()
if(ROVER_PERCEPTION_VLM_SOURCES OR ROVER_PERCEPTION_VLM_BACKEND)
  add_library(rover_perception_vlm STATIC ${ROVER_PERCEPTION_VLM_SOURCES} ${ROVER_PERCEPTION_VLM_BACKEND})
  target_link_libraries(rover_perception_vlm PUBLIC rover_perception rover_nav_io nlohmann_json::nlohmann_json)
  if(ROVER_WITH_CURL)
    target_link_libraries(rover_perception_vlm PRIVATE CURL::libcurl)
  endif()
  # OpenCV only to shrink and JPEG-encode the image sent to the model.
  target_include_directories(rover_perception_vlm SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(rover_perception_vlm PRIVATE ${OpenCV_LIBS})
endif()

# rover_perception_cv: the onboard image classifier (OpenCV features + cv::ml).
file(GLOB ROVER_PERCEPTION_CV_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/image/*.cc)
if(ROVER_PERCEPTION_CV_SOURCES)
  add_library(rover_perception_cv STATIC ${ROVER_PERCEPTION_CV_SOURCES})
  target_include_directories(rover_perception_cv SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(rover_perception_cv PUBLIC rover_perception PRIVATE ${OpenCV_LIBS})
endif()
