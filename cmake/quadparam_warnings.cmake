# Target-scoped warning and sanitizer flags (never global CMAKE_CXX_FLAGS).
function(quadparam_set_warnings target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wno-unused-parameter)
  endif()
endfunction()

function(quadparam_set_sanitizers target)
  if(QUADPARAM_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()

function(quadparam_target_defaults target)
  quadparam_set_warnings(${target})
  quadparam_set_sanitizers(${target})
endfunction()
