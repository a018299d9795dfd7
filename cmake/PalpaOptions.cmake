# Flags are carried by interface targets so that every palpa target gets the same ones and
# third-party code (generated nanopb sources, gtest) is not held to them.
add_library(palpa_warnings INTERFACE)
# Not -Wnull-dereference: at -O2 GCC 12 reports it inside Boost.Asio's inlined scheduler
# (scheduler.ipp), a false positive in a system header that no palpa code can silence.
target_compile_options(palpa_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion -Wnon-virtual-dtor
  -Woverloaded-virtual -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
if(PALPA_WERROR)
  target_compile_options(palpa_warnings INTERFACE -Werror)
endif()

add_library(palpa_sanitizers INTERFACE)
if(PALPA_SANITIZE)
  target_compile_options(palpa_sanitizers INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(palpa_sanitizers INTERFACE -fsanitize=address,undefined)
endif()
# ThreadSanitizer (the tsan preset): for the tests that start threads (label "threads"). It cannot
# be combined with ASan. GCC 12's -Wtsan says that std::atomic_thread_fence is not instrumented;
# palpa does not use fences, but the system headers' inline code (Asio) may, and the warning must
# not be an error there.
if(PALPA_TSAN)
  if(PALPA_SANITIZE)
    message(FATAL_ERROR "PALPA_TSAN and PALPA_SANITIZE (ASan) cannot be combined")
  endif()
  target_compile_options(palpa_sanitizers INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(palpa_sanitizers INTERFACE -Wno-error=tsan)
  endif()
  target_link_options(palpa_sanitizers INTERFACE -fsanitize=thread)
endif()

# Everything palpa builds links this one.
add_library(palpa_flags INTERFACE)
target_link_libraries(palpa_flags INTERFACE palpa_warnings palpa_sanitizers)
target_compile_features(palpa_flags INTERFACE cxx_std_20)
