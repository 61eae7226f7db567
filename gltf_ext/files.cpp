// Reading files named by untrusted input (files.h).

#include "files.h"

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace hdmc::files {

namespace {

struct Fd {
    int fd;
    ~Fd() {
        if (fd >= 0) close(fd);
    }
};

// Where an open descriptor really is: the kernel's answer, so a symlink swapped after open
// cannot make the check pass for a different file.
std::string real_path_of(int fd) {
    std::string link = "/proc/self/fd/" + std::to_string(fd);
    char buf[PATH_MAX];
    ssize_t n = readlink(link.c_str(), buf, sizeof buf - 1);
    if (n <= 0) return "";
    return std::string(buf, size_t(n));
}

bool is_inside(const std::string& file, const std::string& folder) {
    if (folder == "/") return !file.empty() && file[0] == '/';
    return file.size() > folder.size() && file.compare(0, folder.size(), folder) == 0 &&
           file[folder.size()] == '/';
}

} // namespace

std::string real_folder(const std::string& path) {
    char* r = realpath(path.empty() ? "." : path.c_str(), nullptr);
    if (!r) return "";
    std::string s(r);
    std::free(r);
    return s;
}

ReadResult read_regular(const std::string& path, size_t max_bytes, std::vector<uint8_t>& out,
                        const std::string& inside) {
    ReadResult r;
    out.clear();
    // O_NONBLOCK: opening a FIFO for reading would otherwise wait for a writer forever.
    Fd f{open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY)};
    if (f.fd < 0) {
        r.refusal = Refusal::cannot_open;
        r.error = errno;
        return r;
    }
    if (!inside.empty() && !is_inside(real_path_of(f.fd), inside)) {
        r.refusal = Refusal::outside_folder;
        return r;
    }
    struct stat st;
    if (fstat(f.fd, &st) != 0) {
        r.refusal = Refusal::cannot_open;
        r.error = errno;
        return r;
    }
    if (S_ISDIR(st.st_mode)) {
        r.refusal = Refusal::folder;
        return r;
    }
    if (!S_ISREG(st.st_mode)) {
        r.refusal = Refusal::not_regular;
        return r;
    }
    r.size = uint64_t(st.st_size);
    if (max_bytes && r.size > max_bytes) {
        r.refusal = Refusal::too_large;
        return r;
    }
    out.resize(size_t(r.size));
    size_t got = 0;
    while (got < out.size()) {
        ssize_t n = read(f.fd, out.data() + got, out.size() - got);
        if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
        if (n <= 0) {
            r.refusal = Refusal::read_error;
            r.error = n < 0 ? errno : 0;
            out.clear();
            return r;
        }
        got += size_t(n);
    }
    // A file that grew while being read keeps the size fstat gave: the budget was checked on it.
    return r;
}

std::string reason(const ReadResult& r) {
    switch (r.refusal) {
    case Refusal::none:
        return "";
    case Refusal::cannot_open:
        return std::string("cannot open: ") + std::strerror(r.error);
    case Refusal::folder:
        return "is a folder, not a file";
    case Refusal::not_regular:
        return "is a FIFO, device or socket, not a regular file";
    case Refusal::too_large:
        return "is too large";
    case Refusal::read_error:
        return r.error ? std::string("read error: ") + std::strerror(r.error)
                       : std::string("read error: the file shrank while it was read");
    case Refusal::outside_folder:
        return "is outside the input file's folder";
    }
    return "";
}

namespace {

// Length of the valid UTF-8 sequence at s[i] that is not a control character (C1 controls,
// U+0080..U+009F, included), or 0.
size_t printable_utf8(const std::string& s, size_t i) {
    auto b = [&](size_t k) { return k < s.size() ? uint8_t(s[k]) : 0; };
    uint8_t c = b(i);
    auto cont = [&](size_t k) { return (b(k) & 0xC0) == 0x80; };
    if (c < 0x80) return c >= 0x20 && c != 0x7F ? 1 : 0;
    if (c >= 0xC2 && c <= 0xDF && cont(i + 1)) return c == 0xC2 && b(i + 1) < 0xA0 ? 0 : 2;
    if (c >= 0xE0 && c <= 0xEF && cont(i + 1) && cont(i + 2)) {
        if (c == 0xE0 && b(i + 1) < 0xA0) return 0;  // overlong
        if (c == 0xED && b(i + 1) >= 0xA0) return 0; // surrogate
        return 3;
    }
    if (c >= 0xF0 && c <= 0xF4 && cont(i + 1) && cont(i + 2) && cont(i + 3)) {
        if (c == 0xF0 && b(i + 1) < 0x90) return 0;
        if (c == 0xF4 && b(i + 1) >= 0x90) return 0;
        return 4;
    }
    return 0;
}

std::string escaped(const std::string& s, size_t max_chars, bool quote) {
    std::string out;
    size_t chars = 0;
    for (size_t i = 0; i < s.size();) {
        if (chars == max_chars) {
            out += "\xE2\x80\xA6"; // an ellipsis: the text went on
            break;
        }
        size_t n = printable_utf8(s, i);
        if (n == 1 && quote && (s[i] == '\'' || s[i] == '\\')) {
            out += '\\';
            out += s[i];
        } else if (n) {
            out.append(s, i, n);
        } else {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\x%02X", unsigned(uint8_t(s[i])));
            out += buf;
            n = 1;
        }
        i += n;
        ++chars;
    }
    return out;
}

} // namespace

std::string quoted(const std::string& untrusted, size_t max_chars) {
    return "'" + escaped(untrusted, max_chars, true) + "'";
}

std::string one_line(const std::string& message, size_t max_chars) {
    return escaped(message, max_chars, false);
}

} // namespace hdmc::files
