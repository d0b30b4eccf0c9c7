# The bottom of the module chain: small pieces every module may use (the bounded JSON reader, the
# folder lock). Nothing here knows about images, arms or jobs.
easel_add_module(core DEPENDS nlohmann_json::nlohmann_json)
