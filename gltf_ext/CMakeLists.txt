find_package(nlohmann_json REQUIRED)

# Reading files named by untrusted input, for the CLI and the glTF layer alike.
add_library(hdmc_files STATIC files.cpp)
target_include_directories(hdmc_files PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# Plumbing shared by the CLI and its tests.
add_library(hdmc_cli_common STATIC cli/cli.cpp cli/output_files.cpp)
target_include_directories(hdmc_cli_common PUBLIC cli)
target_link_libraries(hdmc_cli_common PUBLIC hdmc hdmc_files nlohmann_json::nlohmann_json)

add_executable(hdmc_tool
  cli/main.cpp
  cli/cmd_stream.cpp
  cli/cmd_rd.cpp
  cli/cmd_loss.cpp
  cli/cmd_peers.cpp
  cli/cmd_gltf.cpp
  cli/cmd_conformance.cpp
  cli/sha256.cpp)
set_target_properties(hdmc_tool PROPERTIES OUTPUT_NAME hdmc RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(hdmc_tool PRIVATE hdmc_cli_common Threads::Threads)

# hdmc_gltf: EXT_hdmc_morph_compression (tinygltf + libdraco); no UI code.
find_package(TinyGLTF REQUIRED)
find_package(draco REQUIRED)
find_package(meshoptimizer REQUIRED)
add_library(hdmc_gltf STATIC gltf_codec.cpp gltf_morph.cpp gltf_mesh_cache.cpp gltf_attributes.cpp gltf_doc.cpp gltf_prim.cpp gltf_meshopt.cpp gltf_scene.cpp gltf_json.cpp gltf_assemble.cpp gltf_validate.cpp gltf_resources.cpp draco_io.cpp draco_compare.cpp)
target_include_directories(hdmc_gltf PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hdmc_gltf PUBLIC hdmc nlohmann_json::nlohmann_json PRIVATE hdmc_files TinyGLTF::TinyGLTF draco::draco meshoptimizer::meshoptimizer)
target_link_libraries(hdmc_tool PRIVATE hdmc_gltf)
