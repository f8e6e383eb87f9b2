// What Duet reads and writes (DESIGN §12; docs/decisions.md "Input validity
// and files"): one input rule and one output rule, for every subcommand.
//
// Input: only regular files are read (a folder, a device such as /dev/zero,
// a FIFO or a socket is refused before a byte is read), each kind of file up
// to a stated size, and JSON nested at most kMaxJsonDepth deep.
//
// Output, checked before any work: an output may not be one of the command's
// inputs (the same file after symlinks, or the same device and inode), nor a
// device, FIFO, socket or folder where a file goes (a file where a folder
// goes); and an existing results file (duet.results/1) is never replaced by
// another kind of output.  Writes stay atomic (core/json_io.hpp,
// write_file_atomic).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace duet {

/// The kinds of file Duet reads, each with its size bound.
enum class FileKind { instances, results, plan, trajectory, model, scene, index };

/// The largest file of a kind that is read (bytes).
std::uintmax_t max_file_bytes(FileKind kind);
/// Its name in messages ("instances file", ...).
const char* file_kind_name(FileKind kind);

/// JSON deeper than this is refused before it is parsed (Duet's files nest 6 deep at most).
inline constexpr int kMaxJsonDepth = 64;

/// The input rule: the text of `path`, a regular file (after symlinks) of at
/// most max_file_bytes(kind).  InputError naming the file otherwise.
std::string read_input_file(const std::string& path, FileKind kind);

/// InputError when `text` (of `path`) nests arrays and objects deeper than kMaxJsonDepth.
void check_json_depth(const std::string& text, const std::string& path);

/// InputError (naming `flag` and `pointer`) when an instance set of `count`
/// instances of `objects` objects would exceed the instances bound, and so
/// could not be read back: a file's size is about count x (100 x objects + 200) bytes.
void check_instance_set_size(long long count, int objects, const std::string& file, const std::string& pointer);

/// What an output is.
enum class OutputKind {
  file,           // a file of another kind than results (instances, scene, model, SVG, HTML)
  results,        // a results file (duet run, duet merge): may be an existing results file (--resume)
  folder,         // a folder that is created or filled (report, reproduce, study, --trajectories)
};

/// The output rule, for the output `path` (named by `flag` in messages) of a
/// command whose inputs are `inputs` (paths; empty ones and presets that are
/// no files are skipped).  InputError on the first breach.
void check_output(const std::string& flag, const std::string& path, OutputKind kind,
                  const std::vector<std::string>& inputs);

/// InputError unless the folder `out` exists and is writable, or can be
/// created: its nearest existing ancestor is a writable folder.
void check_writable_folder(const std::string& out);

/// Whether `path` holds a Duet results file (its first line names duet.results/1).
bool is_results_file(const std::string& path);

}  // namespace duet
