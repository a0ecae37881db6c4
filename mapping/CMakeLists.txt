# Colour octree, 2.5D colour-elevation grid, descriptors, spatial goals, grid I/O.
travex_module(mapping PUBLIC_DEPS travex::perception travex::octomap ${OpenCV_LIBS} PRIVATE_DEPS GDAL::GDAL
              SYSTEM_INCLUDES ${OpenCV_INCLUDE_DIRS})
# 1/0: the viewshed kernel's AVX2 + baseline clones, or the baseline only (CMakeLists.txt).
if(TRAVEX_TARGET_CLONES)
  target_compile_definitions(travex_mapping PRIVATE TRAVEX_TARGET_CLONES=1)
else()
  target_compile_definitions(travex_mapping PRIVATE TRAVEX_TARGET_CLONES=0)
endif()
