# Finds Debian's Python (the interpreter with Debian's numpy, pytest, matplotlib; not a
# python3 that happens to be first on PATH) and pybind11, and sets ROUGHSCAN_PYTHON: build
# the Python module (python/, docs/python.md). Default ON when both are found and the CLI is
# built; the sanitizer and fuzzing builds leave it out (an ASan-instrumented module cannot
# be loaded into an uninstrumented interpreter).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter for the roughscan module")
endif()
set(roughscan_python_default OFF)
if(ROUGHSCAN_WITH_APP AND NOT ROUGHSCAN_SANITIZE AND NOT ROUGHSCAN_FUZZ)
  find_package(Python3 COMPONENTS Interpreter Development.Module NumPy QUIET)
  if(Python3_FOUND)
    set(PYBIND11_FINDPYTHON ON)
    find_package(pybind11 CONFIG QUIET)
  endif()
  if(Python3_FOUND AND pybind11_FOUND)
    set(roughscan_python_default ON)
  endif()
endif()
option(ROUGHSCAN_PYTHON "Build the Python module roughscan (needs pybind11-dev, python3-dev)"
       ${roughscan_python_default})
if(ROUGHSCAN_PYTHON)
  if(NOT pybind11_FOUND)
    message(FATAL_ERROR "ROUGHSCAN_PYTHON needs pybind11 (scripts/bootstrap installs pybind11-dev, python3-dev) and ROUGHSCAN_WITH_APP")
  endif()
  # Where `cmake --install` puts the package, relative to the prefix: Debian's interpreter
  # reads <prefix>/lib/python3.X/dist-packages for /usr/local; other interpreters site-packages.
  execute_process(COMMAND ${Python3_EXECUTABLE} -c
    "import sysconfig; print('dist-packages' if 'deb_system' in sysconfig.get_scheme_names() else 'site-packages')"
    OUTPUT_VARIABLE roughscan_site_leaf OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(ROUGHSCAN_PYTHON_INSTALL_DIR
    "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/${roughscan_site_leaf}"
    CACHE STRING "Install folder of the Python package, relative to the prefix")
  message(STATUS "roughscan: Python module for ${Python3_EXECUTABLE} ${Python3_VERSION}, installed into <prefix>/${ROUGHSCAN_PYTHON_INSTALL_DIR}")
endif()
