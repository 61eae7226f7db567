// What untrusted input reaches on this machine: files whose names it gives (a command line run
// on uploads, a glTF buffer or image URI), read without ever blocking on a FIFO or device,
// within a budget, and confined to one folder when asked; and the terminal, where its text
// (names, URIs, JSON strings) appears only escaped and cut short. Shared by the CLI and the glTF
// layer, which turn a refusal into their own one-line errors.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace hdmc::files {

enum class Refusal {
    none,
    cannot_open,    // open(2) failed; ReadResult::error holds errno
    folder,         // a folder, not a file
    not_regular,    // a FIFO, device or socket
    too_large,      // over max_bytes; ReadResult::size holds the size
    read_error,     // read(2) failed, or the file shrank while being read
    outside_folder, // the file (after symlinks) is not inside the required folder
};

struct ReadResult {
    Refusal refusal = Refusal::none;
    int error = 0;     // errno for cannot_open and read_error
    uint64_t size = 0; // the file's size when known
};

// Reads the regular file at path whole into out. It is opened with O_NONBLOCK and checked with
// fstat before anything is read, so FIFOs, devices, sockets and folders are refused at once, and
// a file over max_bytes (0: no limit) is refused before it is read. When inside is not empty it
// is a folder's real path (real_folder) and the opened file, symlinks resolved, must lie in it;
// otherwise it is refused as outside_folder without its size or type being reported.
ReadResult read_regular(const std::string& path, size_t max_bytes, std::vector<uint8_t>& out,
                        const std::string& inside = "");

// The real path of a folder (symlinks resolved), or empty when it cannot be resolved.
std::string real_folder(const std::string& path);

// A short reason for a refusal ("is a FIFO, device or socket, not a file"), without the path.
std::string reason(const ReadResult& r);

// Text from untrusted input (a name, a URI, a JSON string) as a message may show it: in single
// quotes, control characters and bytes that are not UTF-8 escaped as \xNN, a quote or backslash
// escaped, and cut to max_chars characters with an ellipsis; so it can neither forge a second
// line, nor drive the terminal, nor make a message long.
std::string quoted(const std::string& untrusted, size_t max_chars = 60);

// A whole message made printable the same way, for the last line of defence where errors are
// printed: one line of at most max_chars characters.
std::string one_line(const std::string& message, size_t max_chars = 400);

} // namespace hdmc::files
