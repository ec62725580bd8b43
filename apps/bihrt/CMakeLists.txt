find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

file(GLOB bihrt_app_sources CONFIGURE_DEPENDS *.cpp)
add_executable(bihrt_cli ${bihrt_app_sources})
set_target_properties(bihrt_cli PROPERTIES OUTPUT_NAME bihrt)
target_link_libraries(bihrt_cli PRIVATE bihrt bihrt_bench CLI11::CLI11 nlohmann_json::nlohmann_json
                                        bihrt_warnings bihrt_machine)
if(BIHRT_WITH_EMBREE)
  target_link_libraries(bihrt_cli PRIVATE bihrt_embree)
endif()
if(BIHRT_WITH_VIEWER)
  # The window and its panel, in viewer/: SDL2 and Dear ImGui stay out of the library.
  find_package(SDL2 REQUIRED)
  pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
  target_sources(bihrt_cli PRIVATE viewer/viewer.cpp viewer/imgui_sdl_renderer.cpp)
  # viewer/ includes the tool's own headers (cli.hpp, ...) as its neighbours do.
  target_include_directories(bihrt_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(bihrt_cli PRIVATE SDL2::SDL2 PkgConfig::IMGUI)
  target_compile_definitions(bihrt_cli PRIVATE BIHRT_WITH_VIEWER=1)
endif()
if(BIHRT_WITH_MPI)
  # The ranks of an MPI job for `bihrt render`, in mpi/: MPI stays out of the library and out of
  # every other file of the tool.
  find_package(MPI REQUIRED COMPONENTS CXX)
  target_sources(bihrt_cli PRIVATE mpi/mpi_ranks.cpp)
  target_include_directories(bihrt_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(bihrt_cli PRIVATE MPI::MPI_CXX)
  target_compile_definitions(bihrt_cli PRIVATE BIHRT_WITH_MPI=1)
endif()
install(TARGETS bihrt_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
