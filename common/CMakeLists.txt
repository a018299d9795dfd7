# Header-only pieces every layer shares: the result type, the Asio include, the version.
add_library(palpa_common INTERFACE)
target_include_directories(palpa_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(palpa_common INTERFACE PALPA_VERSION="${PROJECT_VERSION}")
target_link_libraries(palpa_common INTERFACE palpa_flags)

# Asio users link this: Boost headers, threads, and the include order fix of palpa/asio.hpp.
add_library(palpa_asio INTERFACE)
target_link_libraries(palpa_asio INTERFACE palpa_common Boost::headers Threads::Threads)
target_compile_definitions(palpa_asio INTERFACE BOOST_ASIO_NO_DEPRECATED BOOST_ASIO_NO_TS_EXECUTORS)
