# Colour octree, 2.5D colour-elevation grid, descriptors, spatial goals, grid I/O.
travex_module(mapping PUBLIC_DEPS travex::perception travex::octomap ${OpenCV_LIBS} PRIVATE_DEPS GDAL::GDAL
              SYSTEM_INCLUDES ${OpenCV_INCLUDE_DIRS})
