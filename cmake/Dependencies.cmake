# All dependencies are Debian 12 packages (tools/install-deps.sh installs them). REQUIRED: fail loudly.
# An installed travex finds again, in cmake/travexConfig.cmake.in, those its libraries link.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(octomap REQUIRED)
find_package(PCL 1.12 REQUIRED COMPONENTS common io filters kdtree)
find_package(GDAL REQUIRED)
find_package(fcl REQUIRED)
find_package(embree 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)  # crc32 for the world PNGs' chunk check
find_package(benchmark REQUIRED)

# The wrappers below go into the installed travexTargets.cmake as travex::<name>, with the
# values of these variables on this machine: absolute Debian paths (/usr/include,
# /usr/lib/x86_64-linux-gnu/lib*.so, -l flags) and imported targets (pcl_common, VTK::…,
# console_bridge::console_bridge) that the installed config's find_dependency calls create again.
# The modules link PCL and rosbag privately, so an installed consumer sees only their libraries.
function(travex_install_helper target name)
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  if(TRAVEX_INSTALL)
    install(TARGETS ${target} EXPORT travexTargets)
  endif()
endfunction()

# OctoMap exports variables only: wrap them in an imported target.
if(NOT TARGET travex_octomap)
  add_library(travex_octomap INTERFACE)
  target_include_directories(travex_octomap SYSTEM INTERFACE ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(travex_octomap INTERFACE ${OCTOMAP_LIBRARIES})
  add_library(travex::octomap ALIAS travex_octomap)
  travex_install_helper(travex_octomap octomap)
endif()

# PCL exports variables too; keep its include paths and definitions on one interface target that
# only perception's PCL translation units see.
if(NOT TARGET travex_pcl)
  add_library(travex_pcl INTERFACE)
  target_include_directories(travex_pcl SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
  target_link_libraries(travex_pcl INTERFACE ${PCL_LIBRARIES})
  add_library(travex::pcl ALIAS travex_pcl)
  travex_install_helper(travex_pcl pcl)
endif()

if(TARGET yaml-cpp::yaml-cpp)
  set(TRAVEX_YAML yaml-cpp::yaml-cpp)
else()
  set(TRAVEX_YAML yaml-cpp)
endif()

# Recorded-data formats (perception's E57, RealSense/ROS 1 .bag readers). Xerces-C parses the
# E57 XML section; Debian's ROS 1 rosbag_storage, roslz4 and message headers read .bag files.
find_package(XercesC 3.2 REQUIRED)
# rosbag_storage's pluginlib dependency runs ament's Python templates with the first python3 on
# PATH; a non-Debian python3 (pyenv, conda) lacks ament_package and fails the configure.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(rosbag_storage REQUIRED)
find_package(roslz4 REQUIRED)
find_package(sensor_msgs REQUIRED)
# rosbag's own logger; the bag reader turns it off because its errors reach the user as the
# exception text of one line instead.
find_package(console_bridge REQUIRED)
if(NOT TARGET travex_rosbag)
  add_library(travex_rosbag INTERFACE)
  target_include_directories(travex_rosbag SYSTEM INTERFACE ${rosbag_storage_INCLUDE_DIRS}
                             ${roslz4_INCLUDE_DIRS} ${sensor_msgs_INCLUDE_DIRS})
  target_link_libraries(travex_rosbag INTERFACE ${rosbag_storage_LIBRARIES} ${roslz4_LIBRARIES}
                        ${sensor_msgs_LIBRARIES} console_bridge::console_bridge)
  add_library(travex::rosbag ALIAS travex_rosbag)
  travex_install_helper(travex_rosbag rosbag)
endif()
