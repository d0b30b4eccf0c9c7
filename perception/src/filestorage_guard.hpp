#pragma once
// Checks on FileStorage text before cv::FileStorage sees it. OpenCV's parsers (4.6, Debian) are not
// safe on hostile input: the YAML parser spins forever on a stray '-' where it expects a second
// document ("---" or "..."), and the YAML and XML parsers recurse once per nesting level, so a
// few hundred kilobytes of '[' or '<a>' overflow the stack (fuzz/calibration_fuzz.cpp; see
// docs/reliability.md). These checks refuse, with a reason, everything that can reach those
// paths; every calibration file OpenCV itself writes passes them.

#include <cstddef>
#include <string_view>

namespace easel::perception::detail {

struct FileStorageTextLimits {
  std::size_t max_bytes = 1U << 20;  ///< a calibration file is a few kilobytes
  /// Deepest '[' / '{' / XML-element nesting. Calibration files nest two levels.
  int max_nesting = 16;
};

/// Throws std::invalid_argument ("calibration: ...", naming the line where it applies) when `text`
/// is too large, contains control characters (a NUL would also end OpenCV's view of the text
/// early), nests deeper than the limit, or — for YAML (text starting with "%YAML") — is not a
/// single document whose top-level map starts at column 0 (no "---" after the header, no "...").
void check_filestorage_text(std::string_view text, const FileStorageTextLimits& limits = {});

}  // namespace easel::perception::detail
