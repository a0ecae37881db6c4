# Point clouds: readers, filters, sensor noise models. PCL stays inside src/.
travex_module(perception PUBLIC_DEPS travex::core
              PRIVATE_DEPS travex::pcl XercesC::XercesC travex::rosbag)
