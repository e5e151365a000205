# The Python module's build switch and interpreter.
#
# KINCAL_BUILD_PYTHON defaults to ON when an interpreter with its headers (Python3 Development)
# and pybind11 are found. The interpreter is Python3_EXECUTABLE when given; otherwise the first of
# `python3` on PATH and /usr/bin/python3 that can import numpy (the module takes and returns numpy
# arrays), so that a pyenv or other interpreter without numpy does not shadow Debian's, which has
# python3-numpy. The sanitizer and fuzzing builds turn the module off (-DKINCAL_BUILD_PYTHON=OFF):
# an extension built with ASan cannot be loaded by an interpreter built without it.
if(NOT DEFINED Python3_EXECUTABLE)
  find_program(KINCAL_PATH_PYTHON3 NAMES python3 NO_CACHE)
  foreach(candidate IN ITEMS /usr/bin/python3 ${KINCAL_PATH_PYTHON3})
    if(EXISTS "${candidate}")
      execute_process(COMMAND "${candidate}" -c "import numpy" RESULT_VARIABLE numpy_missing
                      OUTPUT_QUIET ERROR_QUIET)
      if(numpy_missing EQUAL 0)
        set(Python3_EXECUTABLE "${candidate}" CACHE FILEPATH
            "Interpreter the kincal Python module is built for (one with numpy)")
        break()
      endif()
    endif()
  endforeach()
endif()

set(kincal_python_found OFF)
if(NOT DEFINED KINCAL_BUILD_PYTHON OR KINCAL_BUILD_PYTHON)
  find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
  if(Python3_FOUND)
    find_package(pybind11 2.6 CONFIG QUIET)
  endif()
  if(Python3_FOUND AND pybind11_FOUND)
    set(kincal_python_found ON)
  endif()
endif()
option(KINCAL_BUILD_PYTHON "Build the kincal Python module (needs Python 3 headers and pybind11)"
       ${kincal_python_found})
if(KINCAL_BUILD_PYTHON AND NOT kincal_python_found)
  message(FATAL_ERROR "KINCAL_BUILD_PYTHON is ON but Python 3 (Development.Module) or pybind11 "
                      "was not found; install python3-dev pybind11-dev python3-numpy "
                      "(scripts/install-deps.sh) or configure with -DKINCAL_BUILD_PYTHON=OFF")
endif()
if(KINCAL_BUILD_PYTHON)
  message(STATUS "kincal: Python module for ${Python3_EXECUTABLE} (${Python3_VERSION}), "
                 "pybind11 ${pybind11_VERSION}")
else()
  message(STATUS "kincal: Python module not built")
endif()
