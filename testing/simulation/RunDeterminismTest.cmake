# ctest driver: the same small cloth run twice gives byte-identical .vtp and
# .pvd files (fixed steps, no randomness), the first time with one writer
# thread, the second with three.  -D: SIMULATE, OUT.
foreach(v SIMULATE OUT)
  if(NOT DEFINED ${v} OR "${${v}}" STREQUAL "")
    message(FATAL_ERROR "RunDeterminismTest.cmake: -D${v}=... missing")
  endif()
endforeach()

file(REMOVE_RECURSE "${OUT}")
foreach(run a b)
  if(run STREQUAL "a")
    set(writers 1)
  else()
    set(writers 3)
  endif()
  execute_process(
    COMMAND "${SIMULATE}" cloth --resolution 16 --frames 12 --writers ${writers} --quiet
            --output "${OUT}/${run}"
    RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "awc_simulate run ${run} failed (${rc})")
  endif()
endforeach()

file(GLOB files RELATIVE "${OUT}/a" "${OUT}/a/*.vtp" "${OUT}/a/*.pvd")
list(LENGTH files count)
if(NOT count EQUAL 13)
  message(FATAL_ERROR "expected 12 .vtp and 1 .pvd, found ${count} files")
endif()
foreach(f IN LISTS files)
  file(SHA256 "${OUT}/a/${f}" ha)
  if(NOT EXISTS "${OUT}/b/${f}")
    message(FATAL_ERROR "second run lacks ${f}")
  endif()
  file(SHA256 "${OUT}/b/${f}" hb)
  if(NOT ha STREQUAL hb)
    message(FATAL_ERROR "${f} differs between two identical runs")
  endif()
endforeach()
message(STATUS "${count} files identical across two runs")
