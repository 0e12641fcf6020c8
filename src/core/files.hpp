// Writing a file so that a reader sees the old content or the new one, never
// a part: the text goes to PATH.tmp-PID beside it, is flushed to disk (fsync), and is renamed
// over PATH. Every failure (a folder at PATH, no space, no permission) is an
// IoError naming PATH, and no temporary file is left behind.
#pragma once

#include <string>

namespace boms::core {

void write_file_atomic(const std::string& path, const std::string& text);

}  // namespace boms::core
