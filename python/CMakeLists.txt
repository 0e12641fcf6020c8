# The Python module boms_select (pybind11 over select/ and session/), built
# when Debian's pybind11-dev and python3-dev are present; the rest of the build
# does not need them. The module goes to build/python/ (PYTHONPATH or
# `make python`, which installs it for /usr/bin/python3's user site).
if(EXISTS /usr/bin/python3 AND NOT Python_EXECUTABLE)
  set(Python_EXECUTABLE /usr/bin/python3)  # Debian's, with numpy; not a pyenv python first on PATH
endif()
find_package(Python 3 COMPONENTS Interpreter Development.Module QUIET)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG QUIET)
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "boms_select (Python module): not built (needs pybind11-dev and python3-dev)")
  return()
endif()
# (The target is boms_python: boms_select is the select layer's library.)
pybind11_add_module(boms_python boms_select.cpp)
target_link_libraries(boms_python PRIVATE boms_session boms_select boms_core)
# pybind11 links with -flto; =auto runs its LTRANS jobs in parallel (plain -flto
# prints "lto-wrapper: warning: using serial compilation").
target_link_options(boms_python PRIVATE -flto=auto)
set_target_properties(boms_python PROPERTIES OUTPUT_NAME boms_select LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
message(STATUS "boms_select (Python module): ${Python_EXECUTABLE}, into ${PROJECT_BINARY_DIR}/python")
set(BOMS_PYTHON_MODULE ON PARENT_SCOPE)
