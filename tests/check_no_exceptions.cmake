# Fails when a product library references the exception machinery. (Heap use
# is checked at run time by dentibot_no_allocation_tests: an nm check for
# operator new would trip on Eigen's out-of-memory helper, which fixed-size
# code references but never reaches.) Run as:
#   cmake -DNM=<nm> -DLIBS="<lib1>;<lib2>" -P check_no_exceptions.cmake
set(forbidden "__cxa_throw" "__cxa_allocate_exception" "__cxa_begin_catch" "__gxx_personality_v0")
set(failed FALSE)
foreach(lib IN LISTS LIBS)
  execute_process(COMMAND ${NM} -A ${lib} OUTPUT_VARIABLE syms RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "nm failed on ${lib}")
  endif()
  foreach(sym IN LISTS forbidden)
    string(REGEX MATCHALL "[^\n]* [UTW] ${sym}\n" hits "${syms}")
    if(hits)
      message(SEND_ERROR "${lib} references ${sym}:\n${hits}")
      set(failed TRUE)
    endif()
  endforeach()
  message(STATUS "checked ${lib}")
endforeach()
if(failed)
  message(FATAL_ERROR "exception machinery found in product libraries")
endif()
message(STATUS "no exception machinery in: ${LIBS}")
