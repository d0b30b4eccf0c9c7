#pragma once
// Checks of a job's inputs that must happen before the job is accepted (the server's 202, or
// before `easel run` touches the job directory), so an admitted job fails only for reasons no check
// could know. Each throws InputError naming the input.

#include <string>

namespace easel::pipeline {

/// The stereo calibration as the rectify stage reads it (perception::parse_stereo_calibration),
/// for a stereo pair of `width` x `height`: unparsable text, a missing or malformed field, or
/// another image size is refused.
void check_calibration(const std::string& yaml, int width, int height);

}  // namespace easel::pipeline
