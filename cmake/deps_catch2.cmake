# Catch2 v2 (catch2): #include <catch2/catch.hpp>, catch_discover_tests.
if(TARGET Catch2::Catch2)
  return()
endif()
find_package(Catch2 2 REQUIRED)
include(Catch)
