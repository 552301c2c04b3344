# Writes the proto seeds with GENERATOR into OUT and compares them with the
# committed CORPUS files of the same names: a proto change that alters them
# fails here (regenerate: fuzz_convert --write-proto-corpus tests/fuzz/corpus/fuzz_proto_convert).
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
execute_process(COMMAND ${GENERATOR} --write-proto-corpus ${OUT} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the generator failed (${rc})")
endif()
file(GLOB written RELATIVE ${OUT} ${OUT}/*.pb)
list(LENGTH written n)
if(n EQUAL 0)
  message(FATAL_ERROR "the generator wrote no seed")
endif()
foreach(f ${written})
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT}/${f} ${CORPUS}/${f} RESULT_VARIABLE diff)
  if(NOT diff EQUAL 0)
    message(FATAL_ERROR "${CORPUS}/${f} differs from what the generator writes; regenerate: "
                        "fuzz_convert --write-proto-corpus ${CORPUS}")
  endif()
endforeach()
message(STATUS "the ${n} proto seeds are current")
