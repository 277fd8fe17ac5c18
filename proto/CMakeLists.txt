# The parameter contract: C++ model + JSON I/O, validated by the embedded JSON Schema.
sss_embed_text(${CMAKE_CURRENT_BINARY_DIR}/render_params_schema.cpp
               ${CMAKE_CURRENT_SOURCE_DIR}/render_params.schema.json render_params_schema)
add_library(sss_proto STATIC params.cpp ${CMAKE_CURRENT_BINARY_DIR}/render_params_schema.cpp)
target_include_directories(sss_proto PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sss_proto PUBLIC nlohmann_json::nlohmann_json)
