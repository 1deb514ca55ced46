foreach(name test_leaves test_realtime test_api)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE swmr_internal)
  target_compile_options(${name} PRIVATE ${SWMR_OPT_FLAGS})
  add_test(NAME ${name} COMMAND ${name})
endforeach()

add_test(NAME find_package_consumer
         COMMAND "${CMAKE_COMMAND}" -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.cmake)
