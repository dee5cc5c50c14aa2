# Target-scoped warning and sanitizer flags (never global CMAKE_CXX_FLAGS).
# Every target of the project (library, exporters, command line, tests, samples, benchmarks, fuzz
# targets) calls quadparam_target_defaults(), so QUADPARAM_SANITIZE / QUADPARAM_FUZZ instrument all
# of the project's own code; the Debian libraries it links stay uninstrumented.
function(quadparam_set_warnings target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wno-unused-parameter)
  endif()
endfunction()

# QUADPARAM_SANITIZE: AddressSanitizer + UndefinedBehaviorSanitizer, any UB report is fatal.
# QUADPARAM_FUZZ (clang): the same plus libFuzzer coverage instrumentation (fuzzer-no-link); the
# fuzz executables add -fsanitize=fuzzer at link time themselves. QUADPARAM_SANITIZED=1 lets tests
# relax what ASan cannot honour (an address-space limit, tight RSS bounds).
set(QUADPARAM_SANITIZE_FLAGS -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
function(quadparam_set_sanitizers target)
  if(QUADPARAM_FUZZ)
    target_compile_options(${target} PRIVATE ${QUADPARAM_SANITIZE_FLAGS} -fsanitize=fuzzer-no-link)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
    target_compile_definitions(${target} PRIVATE QUADPARAM_SANITIZED=1)
  elseif(QUADPARAM_SANITIZE)
    target_compile_options(${target} PRIVATE ${QUADPARAM_SANITIZE_FLAGS})
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
    target_compile_definitions(${target} PRIVATE QUADPARAM_SANITIZED=1)
  endif()
endfunction()

function(quadparam_target_defaults target)
  quadparam_set_warnings(${target})
  quadparam_set_sanitizers(${target})
endfunction()
