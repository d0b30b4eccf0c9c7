#pragma once
// Job inputs that are not the user's own images: a bundled sample folder (assets/samples/<name>)
// or an object scene rendered in-process by the simulator (sim/object_scene.hpp).

#include <filesystem>
#include <string>

#include "easel/pipeline/job.hpp"
#include "easel/sim/object_scene.hpp"

namespace easel::cli {

/// The files of bundled sample `name` as job inputs (left, right and, when present, the
/// empty-scene pair and stereo.yml). Throws std::invalid_argument when there is no such sample.
[[nodiscard]] pipeline::JobInputs sample_inputs(const std::string& name);

/// `--scene` names: "sample" (the bundled sample's object, the vase) or an object's name.
[[nodiscard]] sim::SceneObject scene_from_name(const std::string& name);
/// Help text listing the names scene_from_name accepts.
[[nodiscard]] std::string scene_names_help();

/// What a rendered scene gives a job: the inputs (files in `dir`, as write_object_scene writes
/// them) and the ground-truth mask.
struct RenderedScene {
  pipeline::JobInputs inputs;
  cv::Mat mask_gt;  ///< CV_8UC1 0/255
};

/// Renders the scene with `renderer`, writes its files to `dir` (created) and returns them as job
/// inputs. Throws sim::RendererUnavailable or std::invalid_argument for bad options.
[[nodiscard]] RenderedScene render_scene_inputs(sim::Renderer& renderer,
                                                const sim::ObjectSceneOptions& options,
                                                const std::filesystem::path& dir);

/// The message for a machine without the renderer: what is missing and what works instead.
[[nodiscard]] std::string renderer_unavailable_message(const std::string& reason);

/// A folder under the system's temporary directory that is removed with the object.
class TemporaryFolder {
 public:
  explicit TemporaryFolder(const std::string& prefix);
  ~TemporaryFolder();
  TemporaryFolder(const TemporaryFolder&) = delete;
  TemporaryFolder& operator=(const TemporaryFolder&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace easel::cli
