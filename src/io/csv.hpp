#pragma once
// Writing files that a reader never sees half-written: content goes to a temporary file in the
// same folder, which is then renamed over the target (atomic on POSIX). Their numbers are written
// by format_number (core/format.hpp).
#include <string>

#include "core/format.hpp"

namespace stemdem {

// Writes text to path atomically; throws std::runtime_error naming the path on failure.
void write_file_atomically(const std::string& path, const std::string& text);

// Overwrites the existing file at path in place (no temporary file: it needs no new disk
// space while the text fits the file's blocks; not atomic). For a last word on a full disk.
void write_file_in_place(const std::string& path, const std::string& text);

// A text cell of a CSV file (RFC 4180): a field with a comma or a quote is quoted, its quotes
// doubled; line breaks inside become spaces, so that a row stays one line for line-based tools.
std::string csv_field(std::string text);

// Removes the temporary files that writers killed before their rename left in `folder`
// (NAME.tmp.PID); returns how many. Errors are ignored (nothing depends on them).
int remove_interrupted_writes(const std::string& folder);

}  // namespace stemdem
