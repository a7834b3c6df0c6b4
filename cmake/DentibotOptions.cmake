# Compile options shared by every target of the project.
#
# dentibot_product_target(<target>): the options of code that may run in the
# control loop (control, fsm, hal, drivers, sim, firmware): no exceptions, no
# RTTI, strict warnings as errors. Test and tool targets use
# dentibot_host_target(<target>): same warnings, exceptions allowed.

option(DENTIBOT_WERROR "Treat warnings as errors" ON)
set(DENTIBOT_WARNINGS -Wall -Wextra -Wshadow -Wdouble-promotion)
if(DENTIBOT_WERROR)
  list(APPEND DENTIBOT_WARNINGS -Werror)
endif()

function(dentibot_product_target target)
  target_compile_options(${target} PRIVATE ${DENTIBOT_WARNINGS} -fno-exceptions -fno-rtti)
endfunction()

function(dentibot_host_target target)
  target_compile_options(${target} PRIVATE ${DENTIBOT_WARNINGS})
endfunction()

# Sanitizers for the host-asan preset: applied to every target so that the
# instrumented runtime sees all code.
set(DENTIBOT_SANITIZE "" CACHE STRING "Sanitizers to enable, e.g. address,undefined")
# UBSan's vptr check needs RTTI, which the product code is built without:
# it stays off (every other undefined-behaviour check stays on).
if(DENTIBOT_SANITIZE)
  add_compile_options(-fsanitize=${DENTIBOT_SANITIZE} -fno-sanitize=vptr -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${DENTIBOT_SANITIZE} -fno-sanitize=vptr)
endif()

# The fuzz preset: every target instrumented for libFuzzer (the fuzz targets
# link its driver), with the address and undefined-behaviour sanitizers.
option(DENTIBOT_FUZZ "Build the libFuzzer targets (clang)" OFF)
if(DENTIBOT_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize=vptr -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined -fno-sanitize=vptr)
endif()
