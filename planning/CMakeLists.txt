easel_add_module(planning DEPENDS easel::perception nlohmann_json::nlohmann_json)
