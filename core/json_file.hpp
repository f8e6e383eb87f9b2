// Reading and writing Duet's files (DESIGN §12): a whole file as bytes or
// parsed JSON (errors with line and column), atomic writes, and the one
// canonical serialization.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "core/file_rules.hpp"
#include "core/json_cursor.hpp"

namespace duet {

/// The whole file as bytes; InputError (file, "is a folder, not a file") for a
/// folder, (file, "cannot open the file") if it cannot be read.
std::string read_text_file(const std::string& path);
/// Parses a whole file; a syntax error or a missing file is an InputError.
nlohmann::json read_json_file(const std::string& path, FileKind kind = FileKind::scene);

/// Writes text to path atomically: a new temporary file beside it
/// (mkstemp on "<path>.tmp.XXXXXX", so never through a planted symlink), then
/// rename over path.  The temporary file is removed on every failure.
void write_file_atomic(const std::string& path, const std::string& text);

/// The JSON pointer of the first NaN or infinity in `j`, or "" (nlohmann writes them as null).
std::string non_finite_at(const nlohmann::json& j, const std::string& pointer = "");

/// Canonical serialization used for every file Duet writes; std::logic_error
/// when `j` holds a non-finite number (a bug: inputs are checked before).
std::string dump_pretty(const nlohmann::json& j);

}  // namespace duet
