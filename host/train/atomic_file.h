// Replacing a file so that a reader (or a run killed at any moment) sees either the old or the
// new contents, never a torn file: write a sibling temporary, flush it to disk, rename over.
#pragma once
#include <string>
#include <string_view>

namespace oanet {

// The temporary |path| is written through before the rename (same folder, so rename is atomic).
std::string temporary_path_for(const std::string& path);

// Writes |contents| to temporary_path_for(|path|), fsyncs it and renames it onto |path|.
// Throws oanet::Error naming the path on any failure (the old file is then left untouched).
void write_file_atomically(const std::string& path, std::string_view contents);

// fsync of an existing file, then rename onto |path| (for files written by other libraries,
// e.g. an HDF5 checkpoint written to temporary_path_for(path)).
void commit_temporary_file(const std::string& temporary, const std::string& path);

}  // namespace oanet
