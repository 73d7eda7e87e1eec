# The reference pose.v1 client (also the load generator of bench/load.sh).
add_executable(stride-client ${CMAKE_CURRENT_SOURCE_DIR}/stride_client.c)
target_link_libraries(stride-client PRIVATE stride_protocol PkgConfig::LWS Threads::Threads m
                      stride_warnings)
