# World, simulator (Embree camera, FCL collisions), controller, explorer, tours.
travex_module(robot PUBLIC_DEPS travex::perception travex::mapping travex::learning travex::planning
              PRIVATE_DEPS embree fcl ZLIB::ZLIB)
