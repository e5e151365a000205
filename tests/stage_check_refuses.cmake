# Runs the stage check on a tree with a deliberate upward include and passes only when the
# check fails and names the file, the line and both stages.
execute_process(COMMAND ${CMAKE_COMMAND} -DROOT=${ROOT} -P ${CHECK}
                RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(status EQUAL 0)
  message(FATAL_ERROR "the stage check passed a tree with an upward include:\n${out}${err}")
endif()
set(expected "include/kincal/model/robot.hpp:5: stage 'model' includes the higher stage 'identify'")
string(FIND "${err}" "${expected}" found)
if(found EQUAL -1)
  message(FATAL_ERROR "the stage check failed without naming the include:\n${err}")
endif()
message(STATUS "the stage check refused the upward include:\n${err}")
