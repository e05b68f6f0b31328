# The controller side: internal models (model/), controllers and estimators (control/),
# and the stickslipd daemon (app/). Each folder owns its CMakeLists.txt.
foreach(dir model control app)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
