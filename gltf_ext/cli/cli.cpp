#include "cli.h"

#include "files.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <dirent.h>
#include <fcntl.h>
#include <limits>
#include <sys/stat.h>
#include <unistd.h>

namespace hdmc::cli {

// ------------------------------------------------------------------------------------------------
// Arguments

std::string Args::get(const std::string& name, const std::string& fallback) const {
    auto it = values.find(name);
    return it == values.end() ? fallback : it->second;
}

double Args::number(const std::string& name, double fallback) const {
    auto it = values.find(name);
    if (it == values.end()) return fallback;
    char* end = nullptr;
    errno = 0;
    double v = std::strtod(it->second.c_str(), &end);
    if (it->second.empty() || *end || errno || !std::isfinite(v))
        throw Error("--" + name + ": not a number: '" + it->second + "'", 2);
    return v;
}

uint32_t Args::count(const std::string& name, uint32_t fallback, uint32_t min, uint32_t max) const {
    auto it = values.find(name);
    if (it == values.end()) return fallback;
    char* end = nullptr;
    errno = 0;
    unsigned long long v = std::strtoull(it->second.c_str(), &end, 10);
    if (it->second.empty() || *end || errno || it->second[0] == '-' || v < min || v > max)
        throw Error("--" + name + ": expected an integer in [" + std::to_string(min) + ", " +
                        std::to_string(max) + "], got '" + it->second + "'",
                    2);
    return uint32_t(v);
}

void print_usage(const CommandSpec& spec) {
    std::printf("usage: hdmc %s %s\n\n%s\n\noptions:\n", spec.name, spec.usage, spec.description);
    auto line = [](const std::string& left, const char* help) {
        std::printf("  %-26s %s\n", left.c_str(), help);
    };
    for (const OptionSpec& o : spec.options)
        line(std::string("--") + o.name + (o.value ? std::string(" ") + o.value : ""), o.help);
    line("--json", "print the result as JSON on stdout");
    line("--help", "show this help");
}

bool parse_args(const CommandSpec& spec, int argc, char** argv, Args& args) {
    for (int i = 0; i < argc; ++i) {
        std::string a = argv[i];
        if (a.size() > 2 && a.compare(0, 2, "--") == 0) {
            std::string name = a.substr(2), value;
            bool has_value = false;
            size_t eq = name.find('=');
            if (eq != std::string::npos) {
                value = name.substr(eq + 1);
                name = name.substr(0, eq);
                has_value = true;
            }
            if (name == "help") {
                print_usage(spec);
                return false;
            }
            if (name == "json") {
                args.json = true;
                continue;
            }
            const OptionSpec* o = nullptr;
            for (const OptionSpec& s : spec.options)
                if (name == s.name) o = &s;
            if (!o)
                throw Error("unknown option --" + name + " (see hdmc " + spec.name + " --help)", 2);
            if (o->value) {
                if (!has_value) {
                    if (i + 1 >= argc) throw Error("--" + name + " needs a value " + o->value, 2);
                    value = argv[++i];
                }
                args.values[name] = value;
            } else {
                if (has_value) throw Error("--" + name + " takes no value", 2);
                args.flags[name] = true;
            }
        } else {
            args.positional.push_back(a);
        }
    }
    if (args.positional.size() < spec.min_positional ||
        args.positional.size() > spec.max_positional)
        throw Error(std::string("usage: hdmc ") + spec.name + " " + spec.usage, 2);
    return true;
}

// ------------------------------------------------------------------------------------------------
// Files

std::vector<uint8_t> read_file(const std::string& path, size_t max_bytes) {
    std::vector<uint8_t> data;
    files::ReadResult r = files::read_regular(path, max_bytes, data);
    if (r.refusal == files::Refusal::too_large)
        throw Error(path + ": the file has " + bytes_text(double(r.size)) + ", " +
                    over_budget(max_bytes));
    if (r.refusal != files::Refusal::none) throw Error(path + ": " + files::reason(r));
    return data;
}

const OptionSpec kMaxMemoryOption = {
    "max-memory", "BYTES",
    "memory budget for the data read (e.g. 512M, 2G; default 1G, 0 = no limit): inputs that "
    "would need more are refused before they are loaded"};

const OptionSpec kOutsideFolderOption = {
    "allow-outside-folder", nullptr,
    "let a glTF file's buffer and image URIs name files outside its folder (absolute paths, "
    "'..', symlinks out of it): for trusted input only"};

size_t max_memory_from(const Args& args) {
    auto it = args.values.find("max-memory");
    if (it == args.values.end()) return kDefaultMaxMemory;
    const std::string& t = it->second;
    auto bad = [&]() {
        return Error("--max-memory: expected bytes with an optional K, M, G or T suffix (512M, "
                     "2G; 0 = no limit), got '" +
                         t + "'",
                     2);
    };
    size_t i = 0;
    uint64_t v = 0;
    while (i < t.size() && std::isdigit((unsigned char)t[i])) {
        if (v > (UINT64_MAX - 9) / 10) throw bad();
        v = v * 10 + uint64_t(t[i++] - '0');
    }
    if (i == 0) throw bad();
    int shift = 0;
    if (i < t.size()) {
        const char* units = "KMGT";
        const char* u = std::strchr(units, std::toupper((unsigned char)t[i]));
        if (!u || !*u) throw bad();
        shift = 10 * int(u - units + 1);
        ++i;
        // Accept 2G, 2GB and 2GiB alike: all mean 2^31 bytes.
        if (i < t.size() && (t[i] == 'i' || t[i] == 'I')) ++i;
        if (i < t.size() && (t[i] == 'b' || t[i] == 'B')) ++i;
    }
    if (i != t.size() || (shift && v > (UINT64_MAX >> shift))) throw bad();
    v <<= shift;
    return v > SIZE_MAX ? SIZE_MAX : size_t(v);
}

std::string bytes_text(double bytes) {
    const char* units[] = {"bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
    int u = 0;
    while (bytes >= 1024 && u < 6)
        bytes /= 1024, ++u;
    char buf[48];
    std::snprintf(buf, sizeof buf, u ? "%.3g %s" : "%.0f %s", bytes, units[u]);
    return buf;
}

std::string over_budget(size_t max_memory) {
    return "more than the memory budget (--max-memory " + bytes_text(double(max_memory)) +
           "; raise it to accept this input)";
}

bool is_directory(const std::string& path) {
    struct stat st;
    return stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

std::string extension_lower(const std::string& path) {
    size_t dot = path.find_last_of('.');
    size_t slash = path.find_last_of('/');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
    std::string e = path.substr(dot);
    std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
    return e;
}

// Digit runs compare by value, so frame 2 sorts before frame 10 whatever the padding.
bool natural_less(const std::string& a, const std::string& b) {
    size_t i = 0, j = 0;
    while (i < a.size() && j < b.size()) {
        if (std::isdigit((unsigned char)a[i]) && std::isdigit((unsigned char)b[j])) {
            size_t i0 = i, j0 = j;
            while (i < a.size() && a[i] == '0')
                ++i;
            while (j < b.size() && b[j] == '0')
                ++j;
            size_t is = i, js = j;
            while (i < a.size() && std::isdigit((unsigned char)a[i]))
                ++i;
            while (j < b.size() && std::isdigit((unsigned char)b[j]))
                ++j;
            if (i - is != j - js) return i - is < j - js;
            int c = a.compare(is, i - is, b, js, j - js);
            if (c) return c < 0;
            if (i - i0 != j - j0) return i - i0 < j - j0; // fewer leading zeros first
        } else {
            if (a[i] != b[j]) return a[i] < b[j];
            ++i, ++j;
        }
    }
    return a.size() - i < b.size() - j;
}

// ------------------------------------------------------------------------------------------------
// Progress

namespace {
std::string& progress_log() {
    static std::string log;
    return log;
}
} // namespace

double now_seconds() {
    using namespace std::chrono;
    return duration<double>(steady_clock::now().time_since_epoch()).count();
}

Progress::Progress(const char* label, size_t total, bool quiet)
    : label_(label), total_(total), quiet_(quiet), tty_(isatty(2)), start_(now_seconds()) {}

Progress::~Progress() {
    finish();
}

void Progress::update(size_t done) {
    done_ = done;
    if (quiet_ || !tty_) return;
    double t = now_seconds();
    if (done < total_ && t - last_ < 0.1) return;
    last_ = t;
    // Erase to the end of the line: the text can shrink when set_total lowers the total.
    std::fprintf(stderr, "\r%s %zu/%zu\033[K", label_, done, total_);
    std::fflush(stderr);
}

void Progress::finish() {
    if (quiet_ || finished_) return;
    finished_ = true;
    if (tty_) {
        if (last_ >= 0) std::fprintf(stderr, "\n");
    } else if (done_ == total_) {
        // Logs and pipes get one line when the work is done instead of redraws, held back so
        // that a later stage's error stays the only line.
        char buf[160];
        std::snprintf(buf, sizeof buf, "%s %zu/%zu in %.2f s\n", label_, done_, total_,
                      now_seconds() - start_);
        progress_log() += buf;
    }
}

void flush_progress_log() {
    std::fputs(progress_log().c_str(), stderr);
    progress_log().clear();
}

int Progress::callback(void* self, size_t done, size_t) {
    static_cast<Progress*>(self)->update(done);
    return 1;
}

// ------------------------------------------------------------------------------------------------
// OBJ sequences

namespace {

struct ObjMesh {
    std::vector<float> positions;
    std::vector<uint32_t> indices;
};

// A small, strict OBJ reader: v and f records, everything else ignored. One pass over the
// bytes: each line is scanned once, so a face line of any length costs linear time.
// max_memory bounds the file and what it decodes to (positions and fan triangles).
ObjMesh parse_obj(const std::string& path, size_t max_memory) {
    std::vector<uint8_t> bytes = read_file(path, max_memory);
    bytes.push_back('\n');
    ObjMesh m;
    char* p = reinterpret_cast<char*>(bytes.data());
    char* end = p + bytes.size();
    // Editors on Windows write a UTF-8 byte order mark; unskipped, it hides the first record.
    if (end - p >= 3 && std::memcmp(p, "\xEF\xBB\xBF", 3) == 0) p += 3;
    size_t line_no = 0;
    std::vector<uint32_t> face;
    auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
    while (p < end) {
        // Lines are parsed in place, terminated where their newline was: no copy of a long line.
        char* eol = static_cast<char*>(std::memchr(p, '\n', size_t(end - p)));
        *eol = '\0';
        const char* line = p;
        const size_t length = size_t(eol - p);
        p = eol + 1;
        ++line_no;
        auto where = [&]() { return path + ":" + std::to_string(line_no) + ": "; };
        auto quoted = [&]() {
            std::string t(line, strnlen(line, std::min<size_t>(length, 41)));
            t.erase(t.find_last_not_of(" \t\r") + 1);
            return "'" + (t.size() > 40 ? t.substr(0, 37) + "..." : t) + "'";
        };
        if (length >= 2 && line[0] == 'v' && (line[1] == ' ' || line[1] == '\t')) {
            const char* q = line + 2;
            for (int a = 0; a < 3; ++a) {
                char* next = nullptr;
                float v = std::strtof(q, &next);
                // Each coordinate ends at a blank or the line's end: "1,2,3" is not three.
                if (next == q || (*next && !blank(*next)))
                    throw Error(where() + "a vertex needs three numbers x y z, got " + quoted());
                if (!std::isfinite(v))
                    throw Error(where() + "vertex coordinate out of float range in " + quoted());
                m.positions.push_back(v);
                q = next;
            }
        } else if (length >= 2 && line[0] == 'f' && (line[1] == ' ' || line[1] == '\t')) {
            face.clear();
            const char* q = line + 2;
            const long count = long(m.positions.size() / 3);
            for (;;) {
                while (blank(*q))
                    ++q;
                if (!*q) break;
                char* next = nullptr;
                errno = 0;
                long idx = std::strtol(q, &next, 10);
                if (next == q || idx == 0 || (*next && *next != '/' && !blank(*next)))
                    throw Error(where() + "bad face index in " + quoted());
                long zero_based = idx > 0 ? idx - 1 : count + idx;
                if (errno || zero_based < 0 || zero_based >= count)
                    throw Error(where() + "face index " +
                                std::string(q, static_cast<const char*>(next)) + " out of range (" +
                                std::to_string(count) + " vertices defined so far)");
                face.push_back(uint32_t(zero_based));
                q = next;
                while (*q && !blank(*q))
                    ++q; // skip /vt/vn
            }
            if (face.size() < 3) throw Error(where() + "face with fewer than 3 vertices");
            if (max_memory &&
                double(m.indices.size() + 3 * (face.size() - 2) + m.positions.size()) * 4 >
                    double(max_memory))
                throw Error(where() + "the triangles so far need " +
                            bytes_text(double(m.indices.size() + 3 * (face.size() - 2)) * 4) +
                            ", " + over_budget(max_memory));
            for (size_t i = 1; i + 1 < face.size(); ++i) {
                m.indices.push_back(face[0]);
                m.indices.push_back(face[i]);
                m.indices.push_back(face[i + 1]);
            }
        }
    }
    return m;
}

} // namespace

Sequence read_obj_sequence(const std::string& dir, bool quiet, size_t max_memory) {
    DIR* d = opendir(dir.c_str());
    if (!d) throw Error(dir + ": cannot open folder: " + std::strerror(errno));
    std::vector<std::string> names;
    while (dirent* e = readdir(d)) {
        std::string n = e->d_name;
        if (extension_lower(n) == ".obj") names.push_back(n);
    }
    closedir(d);
    if (names.empty()) throw Error(dir + ": no .obj files");
    std::sort(names.begin(), names.end(), natural_less);

    Sequence s;
    Progress progress("reading", names.size(), quiet);
    for (size_t f = 0; f < names.size(); ++f) {
        std::string path = dir + "/" + names[f];
        ObjMesh m = parse_obj(path, max_memory);
        if (f == 0) {
            if (m.positions.empty()) throw Error(path + ": no vertices");
            s.vertex_count = m.positions.size() / 3;
            // Refused before the frames are reserved: the count of files and the first frame
            // say what the whole sequence will hold.
            double need =
                double(s.vertex_count) * 12 * double(names.size()) + double(m.indices.size()) * 4;
            if (max_memory && need > double(max_memory))
                throw Error(dir + ": " + std::to_string(names.size()) + " frames x " +
                            std::to_string(s.vertex_count) + " vertices need " + bytes_text(need) +
                            ", " + over_budget(max_memory));
            s.indices = std::move(m.indices);
            s.positions.reserve(s.vertex_count * 3 * names.size());
        } else {
            if (m.positions.size() / 3 != s.vertex_count)
                throw Error(path + ": " + std::to_string(m.positions.size() / 3) +
                            " vertices, but the first frame has " + std::to_string(s.vertex_count));
            if (m.indices != s.indices)
                throw Error(path + ": faces differ from the first frame's (" + names[0] +
                            "); the connectivity must be constant");
        }
        s.positions.insert(s.positions.end(), m.positions.begin(), m.positions.end());
        s.files.push_back(path);
        progress.update(f + 1);
    }
    s.frame_count = names.size();
    return s;
}

namespace {

// "N.obj" with N as std::to_string writes it: the names write_obj_sequence gives its frames.
bool frame_number(const std::string& name, std::string& digits) {
    if (name.size() < 5 || name.compare(name.size() - 4, 4, ".obj") != 0) return false;
    digits = name.substr(0, name.size() - 4);
    if (digits.empty() || digits[0] == '0') return false;
    return std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; });
}

std::string printable(const std::string& name) {
    std::string p = name;
    for (char& c : p)
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
    return p;
}

// What of an existing folder the new frames would mix with: frames beyond the last one are
// returned (to remove at the commit); another .obj file, or a folder named like a frame,
// refuses the run, since reading the folder back would not give the decoded sequence.
std::vector<std::string> stale_frames(const std::string& dir, int dir_fd, size_t frame_count) {
    std::vector<std::string> stale;
    int fd = dup(dir_fd);
    DIR* d = fd < 0 ? nullptr : fdopendir(fd);
    if (!d) {
        if (fd >= 0) close(fd);
        throw Error(dir + ": cannot list the folder: " + std::strerror(errno));
    }
    const std::string last = std::to_string(frame_count);
    std::string bad, digits;
    while (dirent* e = readdir(d)) {
        std::string n = e->d_name;
        if (extension_lower(n) != ".obj") continue;
        struct stat st;
        if (!frame_number(n, digits)) {
            bad = printable(n) + ", which is not a frame hdmc writes";
            break;
        }
        if (fstatat(dir_fd, n.c_str(), &st, AT_SYMLINK_NOFOLLOW) == 0 && S_ISDIR(st.st_mode)) {
            bad = "a folder named " + printable(n);
            break;
        }
        if (digits.size() > last.size() || (digits.size() == last.size() && digits > last))
            stale.push_back(n);
    }
    closedir(d);
    if (!bad.empty())
        throw Error(dir + ": holds " + bad + "; move it away or choose another folder");
    return stale;
}

} // namespace

void write_obj_sequence(const std::string& dir, const Sequence& s, bool quiet) {
    OutputFiles out;
    out.make_folder(dir);
    for (const std::string& n : stale_frames(dir, out.folder_fd(dir), s.frame_count))
        out.remove_on_commit(dir + "/" + n);
    Progress progress("writing", s.frame_count, quiet);
    std::string text;
    char buf[96];
    for (size_t f = 0; f < s.frame_count; ++f) {
        text.clear();
        const float* p = s.positions.data() + f * s.vertex_count * 3;
        for (size_t v = 0; v < s.vertex_count; ++v) {
            // %.9g round-trips every float exactly.
            int n = std::snprintf(buf, sizeof buf, "v %.9g %.9g %.9g\n", p[v * 3], p[v * 3 + 1],
                                  p[v * 3 + 2]);
            text.append(buf, size_t(n));
        }
        for (size_t t = 0; t + 2 < s.indices.size(); t += 3) {
            int n = std::snprintf(buf, sizeof buf, "f %u %u %u\n", s.indices[t] + 1,
                                  s.indices[t + 1] + 1, s.indices[t + 2] + 1);
            text.append(buf, size_t(n));
        }
        out.add(dir + "/" + std::to_string(f + 1) + ".obj", text.data(), text.size());
        progress.update(f + 1);
    }
    out.commit();
}

double bounding_box_diagonal(const Sequence& s) {
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < s.positions.size(); ++i) {
        lo[i % 3] = std::min(lo[i % 3], double(s.positions[i]));
        hi[i % 3] = std::max(hi[i % 3], double(s.positions[i]));
    }
    double d = 0;
    for (int a = 0; a < 3; ++a)
        d += (hi[a] - lo[a]) * (hi[a] - lo[a]);
    return std::sqrt(d);
}

double max_abs_coordinate(const std::vector<float>& positions) {
    double m = 0;
    for (float v : positions)
        m = std::max(m, std::fabs(double(v)));
    return m;
}

size_t raw_bytes(const Sequence& s) {
    return s.positions.size() * 4 + s.indices.size() * 4;
}

// ------------------------------------------------------------------------------------------------
// Encoding options

const std::vector<OptionSpec> kEncodeOptions = {
    {"step", "S", "quantizer step size (default: bounding-box diagonal / 1000)"},
    {"structure", "NAME",
     "prediction structure: ibp (default), ipp (zero delay), ltr, hmocc, base"},
    {"b", "N", "ibp: consecutive B frames (default 1)"},
    {"ltr-period", "N", "ltr: distance between LTR frames (default 8)"},
    {"mode", "NAME",
     "coding mode: best (default: neighbour prediction along the mesh, needs triangles) or "
     "paper (exactly the paper's tools, 1D DCT)"},
    {"paper-version", "N",
     "paper mode: format version 4 (default: prediction on DCT coefficients, decoded alike by "
     "every conforming decoder) or 1 (prediction on positions, as earlier releases wrote)"},
    {"predictor", "NAME", "P/STR predictor: zero (default, the paper's) or first"},
    {"k-source", "NAME", "eq. (2) average over: values (default, literal) or indices"},
    {"bipred", "NAME", "B-frame prediction: average (default) or distance"},
    {"separate-remainder", nullptr, "code Golomb remainder bits with their own 0/1 model"},
    {"b-step-code", "C", "best mode: B frames quantize with step * 2^(C/4) (default 2, 0..63)"},
    {"deadzone", "T",
     "best mode: the quantizer rounds |x|/step - T to nearest, 0 (plain rounding) to 0.5 "
     "(default 0.3: cheaper indices, measured to pay)"},
    {"no-traversal", nullptr, "best mode: code triangles as index deltas (for ablation)"},
    {"no-contexts", nullptr, "best mode: paper entropy coding of the residual (for ablation)"},
    {"no-parallelograms", nullptr, "best mode: neighbour-mean spatial prediction only (ablation)"},
};

hdmc_structure parse_structure(const std::string& name) {
    if (name == "ipp") return HDMC_STRUCTURE_IPP;
    if (name == "ibp") return HDMC_STRUCTURE_IBP;
    if (name == "ltr") return HDMC_STRUCTURE_LTR;
    if (name == "hmocc") return HDMC_STRUCTURE_HMOCC;
    if (name == "base") return HDMC_STRUCTURE_BASE;
    throw Error("unknown structure '" + name + "' (ipp, ibp, ltr, hmocc, base)", 2);
}

hdmc_encode_options encode_options_from(const Args& args, double default_step) {
    hdmc_encode_options o;
    hdmc_encode_options_default(&o);
    o.step = args.number("step", default_step);
    if (!(o.step > 0)) throw Error("--step must be > 0", 2);
    o.structure = parse_structure(args.get("structure", hdmc_structure_name(o.structure)));
    o.b_frames = args.count("b", 1, 1, 0xffff);
    o.ltr_period = args.count("ltr-period", 8, 1, 0xffff);
    std::string mode = args.get("mode", "best");
    if (mode == "paper")
        o.mode = HDMC_MODE_PAPER;
    else if (mode == "best")
        o.mode = HDMC_MODE_BEST;
    else
        throw Error("unknown mode '" + mode + "' (paper, best)", 2);
    o.paper_version = args.count("paper-version", 4, 1, 4);
    if (o.paper_version != 1 && o.paper_version != 4)
        throw Error("--paper-version must be 1 or 4", 2);
    std::string pred = args.get("predictor", "zero");
    if (pred == "zero")
        o.predictor = HDMC_PREDICTOR_ZERO_ORDER;
    else if (pred == "first")
        o.predictor = HDMC_PREDICTOR_FIRST_ORDER;
    else
        throw Error("unknown predictor '" + pred + "' (zero, first)", 2);
    std::string ks = args.get("k-source", "values");
    if (ks == "indices")
        o.k_source = HDMC_K_FROM_INDICES;
    else if (ks == "values")
        o.k_source = HDMC_K_FROM_VALUES;
    else
        throw Error("unknown k-source '" + ks + "' (indices, values)", 2);
    std::string bp = args.get("bipred", "average");
    if (bp == "average")
        o.bipred = HDMC_BIPRED_AVERAGE;
    else if (bp == "distance")
        o.bipred = HDMC_BIPRED_DISTANCE;
    else
        throw Error("unknown bipred '" + bp + "' (average, distance)", 2);
    o.separate_remainder_model = args.flags.count("separate-remainder") ? 1 : 0;
    o.b_step_code = args.count("b-step-code", o.b_step_code, 0, 63);
    o.deadzone = args.number("deadzone", o.deadzone);
    if (!(o.deadzone >= 0 && o.deadzone <= 0.5)) throw Error("--deadzone must be in [0, 0.5]", 2);
    if (args.flags.count("no-traversal"))
        o.best_tools &= ~uint32_t(HDMC_TOOL_TRAVERSAL_CONNECTIVITY);
    if (args.flags.count("no-contexts")) o.best_tools &= ~uint32_t(HDMC_TOOL_CONTEXTS);
    if (args.flags.count("no-parallelograms")) o.best_tools &= ~uint32_t(HDMC_TOOL_PARALLELOGRAMS);
    return o;
}

StepRange step_range(double max_abs, size_t vertex_count) {
    const double scale = max_abs > 0 ? max_abs : 1;
    return StepRange{std::ldexp(scale, -32),
                     8 * std::sqrt(3.0 * double(std::max<size_t>(vertex_count, 1))) * scale};
}

void check_step(double step, double max_abs, size_t vertex_count, const std::string& source) {
    StepRange r = step_range(max_abs, vertex_count);
    if (step >= r.lo && step <= r.hi) return;
    // Three digits, rounded inwards, so that both ends as printed are accepted.
    auto digits3 = [](double v, bool up) {
        double unit = std::pow(10.0, std::floor(std::log10(v)) - 2);
        return (up ? std::ceil(v / unit) : std::floor(v / unit)) * unit;
    };
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "--step %g is too %s for this data (largest |coordinate| %.6g, %zu vertices "
                  "per frame): use a step in [%.3g, %.3g]",
                  step, step < r.lo ? "small" : "large", max_abs, vertex_count, digits3(r.lo, true),
                  digits3(r.hi, false));
    throw Error(source + ": " + buf);
}

void check_encodable(const Sequence& s, const hdmc_encode_options& o, bool user_step,
                     const std::string& source) {
    if (o.mode == HDMC_MODE_BEST && s.indices.empty())
        throw Error(source + ": no faces ('f' lines): best mode (the default) predicts along "
                             "the triangles; use --mode paper for points");
    if (user_step) check_step(o.step, max_abs_coordinate(s.positions), s.vertex_count, source);
}

void check_decoder_memory(const hdmc_stream_info& info, size_t output_bytes, size_t max_memory,
                          const std::string& name) {
    if (!max_memory) return;
    const double decoder = double(hdmc_decoder_memory(&info));
    if (decoder + double(output_bytes) <= double(max_memory)) return;
    std::string what = std::to_string(info.frame_count) + " frames x " +
                       std::to_string(info.vertex_count) + " vertices need ";
    if (output_bytes)
        what += bytes_text(double(output_bytes)) + " decoded and " + bytes_text(decoder) +
                " for the decoder";
    else
        what += bytes_text(decoder) + " for the decoder";
    throw Error(name + ": " + what + ", " + over_budget(max_memory));
}

hdmc_decoder_options decoder_options(size_t max_memory) {
    hdmc_decoder_options o;
    hdmc_decoder_options_default(&o);
    o.max_memory = max_memory;
    return o;
}

hdmc_stream_info open_stream(const std::vector<uint8_t>& stream, const std::string& name,
                             size_t max_memory, std::vector<uint32_t>* triangles) {
    hdmc_stream_info info;
    hdmc_result r = hdmc_read_info(&info, stream.data(), stream.size());
    if (r != HDMC_OK) throw Error(name + ": " + hdmc_result_message(r));
    // The header's counts are refused before the frames are sized on them. V*F*12 saturates
    // as a double, never wraps.
    const double output = double(info.vertex_count) * 12 * double(info.frame_count) +
                          double(info.triangle_count) * 12;
    if (max_memory && output > double(max_memory))
        throw Error(name + ": " + std::to_string(info.frame_count) + " frames x " +
                    std::to_string(info.vertex_count) + " vertices need " + bytes_text(output) +
                    " decoded, " + over_budget(max_memory));
    check_decoder_memory(info, size_t(output), max_memory, name);
    // Nothing bounds T by the connectivity block's size (zeros decode as repeated indices), so
    // the indices go first into memory that is not touched in advance: a block that claims
    // more than it codes fails at its first impossible index, long before the claim is paid.
    // Decoded in paper mode too, whose frames never read it: a block that does not decode makes
    // the stream corrupt (docs/FORMAT.md 3).
    const size_t index_count = size_t(info.triangle_count) * 3;
    std::unique_ptr<uint32_t[]> indices(new uint32_t[index_count ? index_count : 1]);
    r = hdmc_decode_connectivity(indices.get(), index_count, stream.data(), stream.size());
    if (r != HDMC_OK) throw Error(name + ": " + hdmc_result_message(r));
    if (triangles) triangles->assign(indices.get(), indices.get() + index_count);
    return info;
}

std::vector<hdmc_frame_info> decode_frames(const std::vector<uint8_t>& stream,
                                           const std::string& name, size_t max_memory, float* out) {
    hdmc_decoder* d = nullptr;
    hdmc_decoder_options o = decoder_options(max_memory);
    hdmc_result r = hdmc_decoder_create_with_options(&d, stream.data(), stream.size(), &o);
    if (r != HDMC_OK) throw Error(name + ": " + hdmc_result_message(r));
    std::unique_ptr<hdmc_decoder, void (*)(hdmc_decoder*)> owned(d, hdmc_decoder_destroy);
    const hdmc_stream_info info = *hdmc_decoder_info(d);
    const size_t n = size_t(info.vertex_count) * 3;
    std::vector<hdmc_frame_info> frames(info.frame_count);
    std::vector<uint32_t> decode_order(info.frame_count);
    for (uint32_t f = 0; f < info.frame_count; ++f) {
        hdmc_decoder_frame_info(d, f, &frames[f]);
        decode_order[frames[f].coding_order] = f;
    }
    // In decode order every frame is decoded once, its references still held.
    std::vector<float> scratch(out ? 0 : n);
    for (uint32_t f : decode_order) {
        r = hdmc_decoder_decode_frame(d, f, out ? out + size_t(f) * n : scratch.data(), n);
        if (r != HDMC_OK) throw Error(name + ": " + hdmc_result_message(r));
        hdmc_decoder_frame_info(d, f, &frames[f]);
    }
    return frames;
}

Sequence decode_stream(const std::vector<uint8_t>& stream, const std::string& name,
                       size_t max_memory) {
    Sequence s;
    hdmc_stream_info info = open_stream(stream, name, max_memory, &s.indices);
    s.vertex_count = info.vertex_count;
    s.frame_count = info.frame_count;
    s.positions.resize(size_t(info.vertex_count) * 3 * info.frame_count);
    decode_frames(stream, name, max_memory, s.positions.data());
    return s;
}

// ------------------------------------------------------------------------------------------------
// Rate control

const std::vector<OptionSpec> kRateOptions = {
    {"rms", "R", "rate control: the largest step whose RMS error is <= R"},
    {"bitrate", "B", "rate control: the smallest step whose stream is <= B bits/vertex/frame"},
    {"size", "BYTES", "rate control: the smallest step whose stream is <= BYTES"},
};

const char* RateTarget::option() const {
    switch (kind) {
    case kRms:
        return "rms";
    case kBitrate:
        return "bitrate";
    case kSize:
        return "size";
    default:
        return "";
    }
}

RateTarget rate_target_from(const Args& args) {
    RateTarget t;
    const std::pair<const char*, RateTarget::Kind> kinds[] = {
        {"rms", RateTarget::kRms}, {"bitrate", RateTarget::kBitrate}, {"size", RateTarget::kSize}};
    for (const auto& k : kinds) {
        if (!args.has(k.first)) continue;
        if (t)
            throw Error(std::string("--") + t.option() + " and --" + k.first +
                            " are mutually exclusive",
                        2);
        t.kind = k.second;
        t.value = args.number(k.first, 0);
        if (!(t.value > 0)) throw Error(std::string("--") + k.first + " must be > 0", 2);
    }
    if (t && args.has("step"))
        throw Error(std::string("--") + t.option() +
                        " and --step are mutually exclusive (rate control chooses the step)",
                    2);
    return t;
}

namespace {

bool meets(const RateTarget& t, const RateTrial& r) {
    switch (t.kind) {
    case RateTarget::kRms:
        return r.rms <= t.value;
    case RateTarget::kBitrate:
        return r.bpvf <= t.value;
    default:
        return double(r.bytes) <= t.value;
    }
}

} // namespace

RateResult search_step(const RateSearch& s) {
    // Factor 8 while bracketing: the whole range below is bracketed in at most 15 encodes, and
    // bisecting a factor of 8 down to 0.5 % takes 9 more, the same as a factor of 4 would.
    const double kFactor = 8, kTolerance = 1.005;
    const size_t kMaxTrials = 30;
    // Below 2^-26 of the largest coordinate the step is finer than float32 resolves there, so
    // the error hardly falls any more; above 8 sqrt(3V) times it every quantization index is
    // zero (an orthonormal transform of 3V residuals, each at most a few times the largest
    // coordinate, stays below step / 2), so the stream is as small as it gets.
    const double scale = s.max_abs > 0 ? s.max_abs : 1;
    const double lo = std::ldexp(scale, -26);
    const double hi = 8 * std::sqrt(3.0 * double(std::max<size_t>(s.vertex_count, 1))) * scale;
    const bool rms = s.target.kind == RateTarget::kRms;
    // The midtread quantizer's error is step^2 / 12 per coordinate, so RMS ~ step / 2.
    double guess = rms ? 2 * s.target.value : s.default_step;
    if (!(guess > 0)) guess = std::sqrt(lo * hi);
    guess = std::min(std::max(guess, lo), hi);

    RateResult r;
    double t0 = now_seconds();
    Progress progress("rate control", kMaxTrials, s.quiet);
    double good = 0, bad = 0; // steps that meet / miss the target, closest to each other
    RateTrial last_bad;
    auto trial = [&](double step) {
        RateTrial t = s.encode(step);
        progress.update(++r.trials);
        bool ok = meets(s.target, t);
        if (ok) {
            good = step;
            r.chosen = t;
            s.keep();
        } else {
            bad = step;
            last_bad = t;
        }
        return ok;
    };

    // Bracket: walk from the guess toward the side not seen yet until the outcome flips. A step
    // that meets an RMS target lies on the fine side; one that meets a size target, coarse.
    bool coarser = trial(guess) == rms;
    double step = guess;
    while (!(good > 0 && bad > 0) && r.trials < kMaxTrials) {
        double end = coarser ? hi : lo;
        if (step == end) break;
        step = coarser ? std::min(step * kFactor, hi) : std::max(step / kFactor, lo);
        trial(step);
    }
    if (!(good > 0)) {
        char buf[256];
        if (rms)
            std::snprintf(buf, sizeof buf,
                          "--rms %g cannot be met: the finest step searched (%.6g) gives RMS %.6g",
                          s.target.value, last_bad.step, last_bad.rms);
        else if (s.target.kind == RateTarget::kBitrate)
            std::snprintf(buf, sizeof buf,
                          "--bitrate %g cannot be met: the smallest stream (step %.6g) takes "
                          "%.6g bits per vertex per frame",
                          s.target.value, last_bad.step, last_bad.bpvf);
        else
            std::snprintf(buf, sizeof buf,
                          "--size %.0f cannot be met: the smallest output (step %.6g) is %zu bytes",
                          s.target.value, last_bad.step, last_bad.bytes);
        throw Error(buf);
    }
    // Bisection assumes RMS and size are monotone in the step. They are only nearly so: the
    // chosen step meets the target and missed_step (0.5 % away) does not, but a coarser step
    // (for --rms) or a finer one (for a size) elsewhere may meet it too.
    while (bad > 0 && std::max(good, bad) / std::min(good, bad) > kTolerance &&
           r.trials < kMaxTrials)
        trial(std::sqrt(good * bad));
    r.missed_step = bad;
    r.seconds = now_seconds() - t0;
    progress.set_total(r.trials);
    progress.update(r.trials);
    return r;
}

json rate_json(const RateTarget& target, const RateResult& r) {
    return json{{"target", target.option()},
                {"value", target.value},
                {"step", r.chosen.step},
                {"rms", r.chosen.rms},
                {"bytes", r.chosen.bytes},
                {"bpvf", r.chosen.bpvf},
                {"trials", r.trials},
                {"missed_step", r.missed_step > 0 ? json(r.missed_step) : json(nullptr)},
                {"seconds", r.seconds}};
}

void print_rate_summary(const RateTarget& target, const RateResult& r) {
    std::printf("rate control: --%s %g met at step %.6g (RMS %.6g, %zu bytes, %.3f bpvf); ",
                target.option(), target.value, r.chosen.step, r.chosen.rms, r.chosen.bytes,
                r.chosen.bpvf);
    if (r.missed_step > 0)
        std::printf("step %.6g misses it", r.missed_step);
    else
        std::printf("end of the step range searched");
    std::printf("; %zu encodes in %.2f s\n", r.trials, r.seconds);
}

} // namespace hdmc::cli
