# ctest driver for one simulation test: runs awc_simulate on a small scene
# into a fresh folder, then check_scene.py (pvbatch) on what it wrote.
# -D: SIMULATE (the program), PVBATCH, CHECK (check_scene.py), SCENE,
# RESOLUTION, FRAMES, DT (the scene's options, handed to both) and OUT (the
# output folder, emptied first).
foreach(v SIMULATE PVBATCH CHECK SCENE RESOLUTION FRAMES DT OUT)
  if(NOT DEFINED ${v} OR "${${v}}" STREQUAL "")
    message(FATAL_ERROR "RunSimulationTest.cmake: -D${v}=... missing")
  endif()
endforeach()
set(options --resolution "${RESOLUTION}" --frames "${FRAMES}" --dt "${DT}")

file(REMOVE_RECURSE "${OUT}")
execute_process(
  COMMAND "${SIMULATE}" "${SCENE}" ${options} --output "${OUT}"
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "awc_simulate ${SCENE} failed (${rc})")
endif()

execute_process(
  COMMAND "${PVBATCH}" "${CHECK}" "${SCENE}" "${OUT}/${SCENE}.pvd" ${options}
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "check_scene.py ${SCENE} failed (${rc})")
endif()
