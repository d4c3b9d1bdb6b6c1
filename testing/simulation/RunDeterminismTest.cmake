# ctest driver: the same small scene run twice gives byte-identical .vtp and
# .pvd files (fixed steps, no randomness), the first time with one writer
# thread, the second with three.  -D: SIMULATE, OUT, SCENE, RESOLUTION,
# FRAMES, and DT (seconds between frames, or "default").
foreach(v SIMULATE OUT SCENE RESOLUTION FRAMES DT)
  if(NOT DEFINED ${v} OR "${${v}}" STREQUAL "")
    message(FATAL_ERROR "RunDeterminismTest.cmake: -D${v}=... missing")
  endif()
endforeach()
set(options --resolution "${RESOLUTION}" --frames "${FRAMES}")
if(NOT DT STREQUAL "default")
  list(APPEND options --dt "${DT}")
endif()

file(REMOVE_RECURSE "${OUT}")
foreach(run a b)
  if(run STREQUAL "a")
    set(writers 1)
  else()
    set(writers 3)
  endif()
  execute_process(
    COMMAND "${SIMULATE}" "${SCENE}" ${options} --writers ${writers} --quiet
            --output "${OUT}/${run}"
    RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "awc_simulate run ${run} failed (${rc})")
  endif()
endforeach()

file(GLOB files RELATIVE "${OUT}/a" "${OUT}/a/*.vtp" "${OUT}/a/*.pvd")
list(LENGTH files count)
math(EXPR expected "${FRAMES} + 1")
if(NOT count EQUAL expected)
  message(FATAL_ERROR "expected ${FRAMES} .vtp and 1 .pvd, found ${count} files")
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
