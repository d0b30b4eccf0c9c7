#pragma once
// POST /v1/jobs/{id}/canvas: a photo of the canvas for a job that awaits one (its arm's canvas
// source is `posted`). The photo is checked before anything is decoded (PNG/JPEG header, size
// limits, the minimum size), decoded, and located by the ArUco markers on the I/O thread, so a
// photo the feedback loop cannot use is refused to its sender with the reason; a usable one goes
// to the waiting job (pipeline::CanvasInbox).

#include <string>

#include "easel/server/options.hpp"
#include "job_manager.hpp"
#include "reply.hpp"
#include "router.hpp"

namespace easel::server {

/// `job` exists (the router answered 404 otherwise).
[[nodiscard]] Reply post_canvas_photo(const Request& req, const protocol::Job& job,
                                      const ServerOptions& options);

}  // namespace easel::server
