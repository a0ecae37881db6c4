# Per-gait traversal-cost models: cost measurement, GP, IGNG, terrain classes, goals.
travex_module(learning PUBLIC_DEPS travex::core ${OpenCV_LIBS}
              SYSTEM_INCLUDES ${OpenCV_INCLUDE_DIRS})
