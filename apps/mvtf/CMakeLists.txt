# Subcommands are cmd_*.cpp files that register themselves (see cli.hpp).
file(GLOB cli_commands CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
# `mvtf serve` exists only with the server (MVTF_WITH_SERVER).
if(NOT TARGET mvtf_server)
  list(REMOVE_ITEM cli_commands ${CMAKE_CURRENT_SOURCE_DIR}/cmd_serve.cpp)
endif()
add_executable(mvtf_cli main.cpp registry.cpp progress_bar.cpp load.cpp bounded_new.cpp ${cli_commands})
set_target_properties(mvtf_cli PROPERTIES OUTPUT_NAME mvtf)
target_link_libraries(mvtf_cli PRIVATE mvtf)
if(TARGET mvtf_server)
  target_link_libraries(mvtf_cli PRIVATE mvtf_server)
endif()
