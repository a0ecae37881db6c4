# Cost maps, grid paths and the GTSP solver.
travex_module(planning PUBLIC_DEPS travex::core ${OpenCV_LIBS}
              SYSTEM_INCLUDES ${OpenCV_INCLUDE_DIRS})
