# The live page: our files from web/src and the parts of three.js and uPlot it imports, copied from
# web/node_modules (npm ci, run by scripts/setup.sh) into build/web. Nothing is downloaded here.
set(page_dir ${PROJECT_BINARY_DIR}/web)
set(modules ${CMAKE_CURRENT_SOURCE_DIR}/node_modules)
set(vendor_files
  three/build/three.module.js=vendor/three/three.module.js
  three/build/three.core.js=vendor/three/three.core.js
  three/examples/jsm/controls/OrbitControls.js=vendor/three/addons/controls/OrbitControls.js
  three/LICENSE=vendor/three/LICENSE
  uplot/dist/uPlot.esm.js=vendor/uplot/uPlot.esm.js
  uplot/dist/uPlot.min.css=vendor/uplot/uPlot.min.css
  uplot/LICENSE=vendor/uplot/LICENSE)

set(outputs)
foreach(pair IN LISTS vendor_files)
  string(REPLACE "=" ";" parts ${pair})
  list(GET parts 0 from)
  list(GET parts 1 to)
  if(NOT EXISTS ${modules}/${from})
    message(FATAL_ERROR "web/node_modules/${from} is missing: run `npm ci` in web/ (scripts/setup.sh does)")
  endif()
  add_custom_command(OUTPUT ${page_dir}/${to}
    COMMAND ${CMAKE_COMMAND} -E copy ${modules}/${from} ${page_dir}/${to}
    DEPENDS ${modules}/${from} VERBATIM)
  list(APPEND outputs ${page_dir}/${to})
endforeach()

file(GLOB page_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*)
foreach(file IN LISTS page_files)
  get_filename_component(name ${file} NAME)
  add_custom_command(OUTPUT ${page_dir}/${name}
    COMMAND ${CMAKE_COMMAND} -E copy ${file} ${page_dir}/${name}
    DEPENDS ${file} VERBATIM)
  list(APPEND outputs ${page_dir}/${name})
endforeach()

add_custom_target(coopmanip_page ALL DEPENDS ${outputs})
