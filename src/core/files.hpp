// Writing a file so that a reader sees the old content or the new one, never
// a part: the text goes to PATH.tmp-PID beside it, is flushed to disk (fsync),
// is renamed over PATH, and the folder is fsynced so that the rename survives
// a power cut too. Every failure (a folder at PATH, no space, no permission)
// is an IoError naming PATH, and no temporary file is left behind.
#pragma once

#include <string>

namespace boms::core {

void write_file_atomic(const std::string& path, const std::string& text);

// The same for a file another library wrote to TMP (a torch archive, an HDF5
// file): TMP fsynced, renamed over PATH, the folder fsynced. TMP is removed
// when that fails (an IoError naming PATH).
void commit_file(const std::string& tmp, const std::string& path);

// A folder filled at TMP (a checkpoint, a cached policy) made DIR: every file
// in it fsynced, the folder itself, any older DIR removed, TMP renamed to
// DIR, the parent fsynced. A reader sees the old DIR, none, or the new one.
void commit_folder(const std::string& tmp, const std::string& dir);

// The folder holding PATH fsynced, so that a rename or a new file in it
// survives a power cut (best effort: some file systems refuse it).
void fsync_parent(const std::string& path);

// PATH as a record that another machine can read: a relative path stays as
// given; an absolute one under the working folder becomes relative to it,
// one under $HOME becomes "~/..."; any other absolute path is kept. For the
// provenance that banks and run summaries store (never to open a file).
std::string readable_path(const std::string& path);

}  // namespace boms::core
