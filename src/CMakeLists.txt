# Listed bottom to top: a folder includes only from folders above it (DESIGN.md).
foreach(folder util geometry histogram config dataset render perturb preprocess descriptors match pose metrics stats runner report cli)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/CMakeLists.txt)
    add_subdirectory(${folder})
  endif()
endforeach()
