// vedem::io::write_file_atomic: every file vedem writes goes through here.
// The content is written to a temporary file in the target's own directory, flushed to disk
// (fsync), then renamed over the target: a reader sees the old file or the new one, never a part.
// (rename(2) is atomic only within one file system, hence the same directory.) No units.
#pragma once

#include <string>
#include <string_view>

namespace vedem::io {

// Writes `content` to `path` atomically. The directory must exist. Throws vedem::Error naming the
// path and the system's reason on any failure; the temporary file is then removed.
void write_file_atomic(const std::string& path, std::string_view content);

// Reads a whole text file as UTF-8 (core/text_encoding.hpp: a leading byte-order mark is dropped,
// other encodings are refused with line and column); throws vedem::Error naming the path when it
// is a directory or cannot be opened or read.
std::string read_text_file(const std::string& path);

// Reads a whole file as bytes, undecoded (checkpoints: a text header followed by raw doubles);
// throws vedem::Error naming the path when it is a directory or cannot be opened or read.
std::string read_binary_file(const std::string& path);

}  // namespace vedem::io
