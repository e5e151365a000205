# Example programs that use the kincal library (the Python examples are in python/).
add_executable(mukca_protocol cpp/mukca_protocol.cpp)
target_link_libraries(mukca_protocol PRIVATE kincal::kincal fmt::fmt kincal_warnings)
