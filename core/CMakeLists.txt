# duet::core — the model (DESIGN §1).  Never includes OMPL, FCL or Ceres.
set(DUET_CORE_HEADERS geometry.hpp random.hpp scene.hpp object_set.hpp instance.hpp tgraph.hpp
    sampler.hpp json_io.hpp json_cursor.hpp json_file.hpp scene_json.hpp instance_json.hpp file_rules.hpp versions.hpp panda.hpp panda_ik.hpp robots.hpp task.hpp)
add_library(duet_core random.cpp scene.cpp tgraph.cpp sampler.cpp json_cursor.cpp json_file.cpp scene_json.cpp instance_json.cpp file_rules.cpp versions.cpp panda.cpp panda_ik.cpp)
add_library(duet::core ALIAS duet_core)
set_target_properties(duet_core PROPERTIES EXPORT_NAME core)
target_include_directories(duet_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/duet>)
target_link_libraries(duet_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE CGAL::CGAL)
target_compile_options(duet_core PRIVATE ${DUET_WARNINGS})
install(TARGETS duet_core EXPORT duetTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${DUET_CORE_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/duet/core)
