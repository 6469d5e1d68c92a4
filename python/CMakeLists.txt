# The Python module: coopmanip/ (pure Python, bindings only) and its native part _coopmanip, into
# build/python/coopmanip so that PYTHONPATH=build/python imports it.
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)

pybind11_add_module(_coopmanip module.cpp)
target_link_libraries(_coopmanip PRIVATE coopmanip_io)
target_compile_definitions(_coopmanip PRIVATE COOPMANIP_DATA_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(_coopmanip PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/coopmanip)

set(COOPMANIP_PYTHON_FILES coopmanip/__init__.py coopmanip/dask.py)
foreach(f ${COOPMANIP_PYTHON_FILES})
  configure_file(${f} ${PROJECT_BINARY_DIR}/python/${f} COPYONLY)
endforeach()

# Installed next to Debian's own modules (dist-packages of the install prefix).
set(COOPMANIP_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE PATH
    "Where cmake --install puts the coopmanip Python package")
install(TARGETS _coopmanip LIBRARY DESTINATION ${COOPMANIP_PYTHON_INSTALL_DIR}/coopmanip)
install(FILES ${COOPMANIP_PYTHON_FILES} DESTINATION ${COOPMANIP_PYTHON_INSTALL_DIR}/coopmanip)
