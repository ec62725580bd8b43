find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

file(GLOB bihrt_app_sources CONFIGURE_DEPENDS *.cpp)
add_executable(bihrt_cli ${bihrt_app_sources})
set_target_properties(bihrt_cli PROPERTIES OUTPUT_NAME bihrt)
target_link_libraries(bihrt_cli PRIVATE bihrt CLI11::CLI11 nlohmann_json::nlohmann_json
                                        bihrt_warnings bihrt_machine)
if(BIHRT_WITH_EMBREE)
  target_link_libraries(bihrt_cli PRIVATE bihrt_embree)
endif()
install(TARGETS bihrt_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
