# Installs the build tree into a scratch prefix, then configures, builds and runs the consumer
# projects against it, with the same compiler flags (e.g. the sanitizers of an asan build): the
# full package (find_package(ntrailer)), and the core component alone with yaml-cpp,
# nlohmann_json, Threads and pkg-config (Ipopt's way in) made unfindable
# (find_package(ntrailer COMPONENTS core) needs Eigen only).
file(REMOVE_RECURSE "${WORK_DIR}")
execute_process(COMMAND ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${WORK_DIR}/prefix"
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(rc)
  message(FATAL_ERROR "install failed: ${rc}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S "${SOURCE_DIR}" -B "${WORK_DIR}/build" -G "${GENERATOR}"
                        -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release
                        "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}"
                RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "configure failed: ${rc}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build "${WORK_DIR}/build" RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "build failed: ${rc}")
endif()
foreach(exe consumer consumer_core)
  execute_process(COMMAND "${WORK_DIR}/build/${exe}" RESULT_VARIABLE rc)
  if(rc)
    message(FATAL_ERROR "${exe} failed: ${rc}")
  endif()
endforeach()

execute_process(COMMAND ${CMAKE_COMMAND} -S "${SOURCE_DIR}/core" -B "${WORK_DIR}/build-core"
                        -G "${GENERATOR}" -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix
                        -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}"
                        -DCMAKE_DISABLE_FIND_PACKAGE_yaml-cpp=ON
                        -DCMAKE_DISABLE_FIND_PACKAGE_nlohmann_json=ON
                        -DCMAKE_DISABLE_FIND_PACKAGE_Threads=ON
                        -DCMAKE_DISABLE_FIND_PACKAGE_PkgConfig=ON
                RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "configure of the core-only consumer failed: ${rc}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build "${WORK_DIR}/build-core" RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "build of the core-only consumer failed: ${rc}")
endif()
execute_process(COMMAND "${WORK_DIR}/build-core/consumer_core_only" RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "consumer_core_only failed: ${rc}")
endif()
