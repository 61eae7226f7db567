#include "cli.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <dirent.h>
#include <fstream>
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

std::vector<uint8_t> read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path + ": cannot open: " + std::strerror(errno));
    std::vector<uint8_t> data((std::istreambuf_iterator<char>(in)),
                              std::istreambuf_iterator<char>());
    if (in.bad()) throw Error(path + ": read error");
    return data;
}

void write_file_atomic(const std::string& path, const void* data, size_t size) {
    std::string tmp = path + ".tmp-" + std::to_string(getpid());
    FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw Error(path + ": cannot write: " + std::strerror(errno));
    bool ok = std::fwrite(data, 1, size, f) == size;
    ok = std::fflush(f) == 0 && ok;
    ok = std::fclose(f) == 0 && ok;
    if (!ok || std::rename(tmp.c_str(), path.c_str()) != 0) {
        int e = errno;
        std::remove(tmp.c_str());
        throw Error(path + ": cannot write: " + std::strerror(e));
    }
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
    std::fprintf(stderr, "\r%s %zu/%zu", label_, done, total_);
    std::fflush(stderr);
}

void Progress::finish() {
    if (quiet_ || finished_) return;
    finished_ = true;
    if (tty_) {
        if (last_ >= 0) std::fprintf(stderr, "\n");
    } else if (done_ == total_) {
        // Logs and pipes get one line when the work is done instead of redraws.
        std::fprintf(stderr, "%s %zu/%zu in %.2f s\n", label_, done_, total_,
                     now_seconds() - start_);
    }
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

// A small, strict OBJ reader: v and f records, everything else ignored.
ObjMesh parse_obj(const std::string& path) {
    std::vector<uint8_t> bytes = read_file(path);
    bytes.push_back('\n');
    ObjMesh m;
    const char* p = reinterpret_cast<const char*>(bytes.data());
    const char* end = p + bytes.size();
    size_t line_no = 0;
    std::vector<long> face;
    while (p < end) {
        const char* eol = static_cast<const char*>(std::memchr(p, '\n', size_t(end - p)));
        std::string line(p, eol);
        p = eol + 1;
        ++line_no;
        auto where = [&]() { return path + ":" + std::to_string(line_no) + ": "; };
        if (line.size() >= 2 && line[0] == 'v' && (line[1] == ' ' || line[1] == '\t')) {
            char* q = &line[2];
            for (int a = 0; a < 3; ++a) {
                char* next = nullptr;
                float v = std::strtof(q, &next);
                if (next == q || !std::isfinite(v)) throw Error(where() + "bad vertex");
                m.positions.push_back(v);
                q = next;
            }
        } else if (line.size() >= 2 && line[0] == 'f' && (line[1] == ' ' || line[1] == '\t')) {
            face.clear();
            char* q = &line[2];
            for (;;) {
                while (*q == ' ' || *q == '\t' || *q == '\r')
                    ++q;
                if (!*q) break;
                char* next = nullptr;
                long idx = std::strtol(q, &next, 10);
                if (next == q || idx == 0) throw Error(where() + "bad face index");
                long count = long(m.positions.size() / 3);
                long zero_based = idx > 0 ? idx - 1 : count + idx;
                if (zero_based < 0 || zero_based >= count)
                    throw Error(where() + "face index " + std::to_string(idx) + " out of range");
                face.push_back(zero_based);
                q = next;
                while (*q && *q != ' ' && *q != '\t' && *q != '\r')
                    ++q; // skip /vt/vn
            }
            if (face.size() < 3) throw Error(where() + "face with fewer than 3 vertices");
            for (size_t i = 1; i + 1 < face.size(); ++i) {
                m.indices.push_back(uint32_t(face[0]));
                m.indices.push_back(uint32_t(face[i]));
                m.indices.push_back(uint32_t(face[i + 1]));
            }
        }
    }
    return m;
}

} // namespace

Sequence read_obj_sequence(const std::string& dir, bool quiet) {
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
        ObjMesh m = parse_obj(path);
        if (f == 0) {
            if (m.positions.empty()) throw Error(path + ": no vertices");
            s.vertex_count = m.positions.size() / 3;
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

void make_directories(const std::string& dir) {
    for (size_t i = 1; i <= dir.size(); ++i) {
        if (i < dir.size() && dir[i] != '/') continue;
        std::string prefix = dir.substr(0, i);
        if (!is_directory(prefix) && mkdir(prefix.c_str(), 0777) != 0 && errno != EEXIST)
            throw Error(prefix + ": cannot create folder: " + std::strerror(errno));
    }
}

void write_obj_sequence(const std::string& dir, const Sequence& s, bool quiet) {
    make_directories(dir);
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
        write_file_atomic(dir + "/" + std::to_string(f + 1) + ".obj", text.data(), text.size());
        progress.update(f + 1);
    }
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

size_t raw_bytes(const Sequence& s) {
    return s.positions.size() * 4 + s.indices.size() * 4;
}

// ------------------------------------------------------------------------------------------------
// Encoding options

const std::vector<OptionSpec> kEncodeOptions = {
    {"step", "S", "quantizer step size (default: bounding-box diagonal / 1000)"},
    {"structure", "NAME", "prediction structure: ipp (default), ibp, ltr, hmocc, base"},
    {"b", "N", "ibp: consecutive B frames (default 1)"},
    {"ltr-period", "N", "ltr: distance between LTR frames (default 8)"},
    {"mode", "NAME",
     "coding mode: paper (default, the paper's DCT) or best (neighbour prediction along the "
     "mesh; needs triangles)"},
    {"predictor", "NAME", "P/STR predictor: zero (default, the paper's) or first"},
    {"k-source", "NAME", "eq. (2) average over: values (default, literal) or indices"},
    {"bipred", "NAME", "B-frame prediction: average (default) or distance"},
    {"separate-remainder", nullptr, "code Golomb remainder bits with their own 0/1 model"},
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
    o.structure = parse_structure(args.get("structure", "ipp"));
    o.b_frames = args.count("b", 1, 1, 0xffff);
    o.ltr_period = args.count("ltr-period", 8, 1, 0xffff);
    std::string mode = args.get("mode", "paper");
    if (mode == "paper")
        o.mode = HDMC_MODE_PAPER;
    else if (mode == "best")
        o.mode = HDMC_MODE_BEST;
    else
        throw Error("unknown mode '" + mode + "' (paper, best)", 2);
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
    return o;
}

Sequence decode_stream(const std::vector<uint8_t>& stream) {
    hdmc_stream_info info;
    hdmc_result r = hdmc_read_info(&info, stream.data(), stream.size());
    if (r != HDMC_OK) throw Error(hdmc_result_message(r));
    Sequence s;
    s.vertex_count = info.vertex_count;
    s.frame_count = info.frame_count;
    s.positions.resize(size_t(info.vertex_count) * 3 * info.frame_count);
    s.indices.resize(size_t(info.triangle_count) * 3);
    r = hdmc_decode_connectivity(s.indices.data(), s.indices.size(), stream.data(), stream.size());
    if (r == HDMC_OK)
        r = hdmc_decode(s.positions.data(), s.positions.size(), stream.data(), stream.size());
    if (r != HDMC_OK) throw Error(hdmc_result_message(r));
    return s;
}

} // namespace hdmc::cli
