# Included by ./arm setup right after project() of each interface package it builds
# (-DCMAKE_PROJECT_INCLUDE): rosidl generates only what rclpy uses, the C message code, its
# Fast DDS and introspection type supports and the Python bindings. The C++ headers and the three
# C++ type supports (no C++ node of the suite uses them) are more than half of a package's build.
# Colcon, or ./arm setup with ARM_INTERFACES_CPP=1, builds the packages whole.
#
# rosidl_generate_interfaces() runs every generator registered on the extension point
# rosidl_generate_idl_interfaces; rosidl_default_generators registers them all when it is found.
# Found here first, its include guard keeps the package's own find_package() from registering
# them again, so the C++ ones dropped from the list stay dropped.
find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
list(FILTER AMENT_EXTENSIONS_rosidl_generate_idl_interfaces EXCLUDE REGEX
     "^rosidl_(generator_cpp|typesupport_cpp|typesupport_fastrtps_cpp|typesupport_introspection_cpp):")
message(STATUS "arm_suite: rosidl generators for Python only: ${AMENT_EXTENSIONS_rosidl_generate_idl_interfaces}")
