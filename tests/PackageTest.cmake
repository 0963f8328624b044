# The installed package as a consumer sees it: cmake --install into a fresh prefix, configure
# and build examples/consumer against it with find_package(deepimage), and run its programs.
#   cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=... -DLIBDIR=lib -DGENERATOR=...
#         -DCXX_COMPILER=... -P PackageTest.cmake
# (cmake --install also rewrites BUILD_DIR/install_manifest.txt to list the scratch prefix.)
foreach(var BUILD_DIR SOURCE_DIR WORK_DIR LIBDIR GENERATOR CXX_COMPILER)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "PackageTest.cmake needs -D${var}=...")
  endif()
endforeach()
file(REMOVE_RECURSE ${WORK_DIR})

function(step name)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${name} failed (${rc}):\n${out}\n${err}")
  endif()
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

step("cmake --install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK_DIR}/prefix)
foreach(file ${LIBDIR}/cmake/deepimage/deepimageConfig.cmake
             ${LIBDIR}/cmake/deepimage/deepimageConfigVersion.cmake include/deepimage/Lfb.h
             bin/deepimage)
  if(NOT EXISTS ${WORK_DIR}/prefix/${file})
    message(FATAL_ERROR "the install lacks ${file}")
  endif()
endforeach()
# The consumer sets no C++ standard: the package's targets require C++20 themselves.
step("configuring the consumer" ${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples/consumer
     -B ${WORK_DIR}/build -G ${GENERATOR} -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
     -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release)
step("building the consumer" ${CMAKE_COMMAND} --build ${WORK_DIR}/build)
step("oit_tori" ${WORK_DIR}/build/oit_tori ${WORK_DIR}/tori.png)
message(STATUS "${step_output}")
if(NOT step_output MATCHES "equals the reference" OR NOT EXISTS ${WORK_DIR}/tori.png)
  message(FATAL_ERROR "oit_tori did not write an exact image:\n${step_output}")
endif()
step("oit_tori_gl" ${WORK_DIR}/build/oit_tori_gl)
message(STATUS "${step_output}")
