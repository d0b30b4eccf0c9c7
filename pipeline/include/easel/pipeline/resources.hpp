#pragma once
// Where the files Easel ships with live at run time: the bundled sample scenes (assets/samples),
// the default studio (assets/studio) and the dashboard (clients/web). Every front end finds them
// the same way, so `easel run`, `easel serve` and the tests need no configuration.

#include <filesystem>
#include <string>
#include <vector>

namespace easel::pipeline {

/// The folders searched for a resource, in order:
///   1. $EASEL_RESOURCE_DIR, when set (a folder laid out like the repository: assets/,
///   clients/web/);
///   2. <folder of the running executable>/../share/easel (an installed layout);
///   3. the source tree the binary was built from (a developer's checkout).
[[nodiscard]] std::vector<std::filesystem::path> resource_search_path();

/// The first existing `<root>/<relative>` over resource_search_path(). Throws std::runtime_error
/// listing every place it looked when none exists.
[[nodiscard]] std::filesystem::path find_resource(const std::filesystem::path& relative);

}  // namespace easel::pipeline
