// hdmc conformance: checks a decoder's output on the conformance suite (tests/conformance)
// against the SHA-256 digests of its manifest. The decoder is libhdmc, or, with --outputs,
// any other implementation that wrote its decoded frames and triangles as raw files.

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <set>

#include "cli.h"
#include "commands.h"
#include "sha256.h"

namespace hdmc::cli {

namespace {

// hdmc_result codes by the names the manifest and the .err files use (hdmc.h).
const char* result_name(int r) {
    switch (r) {
    case HDMC_OK:
        return "ok";
    case HDMC_ERROR_INVALID_ARGUMENT:
        return "HDMC_ERROR_INVALID_ARGUMENT";
    case HDMC_ERROR_BUFFER_TOO_SMALL:
        return "HDMC_ERROR_BUFFER_TOO_SMALL";
    case HDMC_ERROR_OUT_OF_MEMORY:
        return "HDMC_ERROR_OUT_OF_MEMORY";
    case HDMC_ERROR_BAD_MAGIC:
        return "HDMC_ERROR_BAD_MAGIC";
    case HDMC_ERROR_UNSUPPORTED_VERSION:
        return "HDMC_ERROR_UNSUPPORTED_VERSION";
    case HDMC_ERROR_TRUNCATED:
        return "HDMC_ERROR_TRUNCATED";
    case HDMC_ERROR_CORRUPT:
        return "HDMC_ERROR_CORRUPT";
    case HDMC_ERROR_CHECKSUM:
        return "HDMC_ERROR_CHECKSUM";
    case HDMC_ERROR_TRAILING_DATA:
        return "HDMC_ERROR_TRAILING_DATA";
    case HDMC_ERROR_LIMIT:
        return "HDMC_ERROR_LIMIT";
    case HDMC_ERROR_FRAME_RANGE:
        return "HDMC_ERROR_FRAME_RANGE";
    case HDMC_ERROR_MISSING_REFERENCE:
        return "HDMC_ERROR_MISSING_REFERENCE";
    case HDMC_ERROR_MEMORY_LIMIT:
        return "HDMC_ERROR_MEMORY_LIMIT";
    }
    return "?";
}

bool known_result_name(const std::string& s) {
    for (int r = 0; r >= HDMC_ERROR_MEMORY_LIMIT; --r)
        if (s == result_name(r)) return true;
    return false;
}

// The byte layouts the digests are taken over, independent of the host's byte order.
std::vector<uint8_t> frames_bytes(const std::vector<float>& positions) {
    std::vector<uint8_t> out(positions.size() * 4);
    for (size_t i = 0; i < positions.size(); ++i) {
        uint32_t u;
        std::memcpy(&u, &positions[i], 4);
        for (int b = 0; b < 4; ++b)
            out[4 * i + b] = uint8_t(u >> (8 * b));
    }
    return out;
}

std::vector<uint8_t> triangles_bytes(const std::vector<uint32_t>& indices) {
    std::vector<uint8_t> out(indices.size() * 4);
    for (size_t i = 0; i < indices.size(); ++i)
        for (int b = 0; b < 4; ++b)
            out[4 * i + b] = uint8_t(indices[i] >> (8 * b));
    return out;
}

std::vector<float> floats_from(const std::vector<uint8_t>& bytes) {
    std::vector<float> out(bytes.size() / 4);
    for (size_t i = 0; i < out.size(); ++i) {
        uint32_t u = 0;
        for (int b = 0; b < 4; ++b)
            u |= uint32_t(bytes[4 * i + b]) << (8 * b);
        std::memcpy(&out[i], &u, 4);
    }
    return out;
}

// What one entry of the manifest says. Fields a check does not need may be absent.
struct Entry {
    size_t position = 0;
    std::string name, file, expect;
    uint32_t version = 0, vertices = 0, frames = 0, triangles = 0;
    std::string mode, structure;
    std::string frames_compare, frames_sha256, triangles_sha256;
    // Streams whose reference frames are DCT coefficients (paper mode, version 4): SHA-256 of
    // those binary64 frames, the part of their decoding every decoder reproduces exactly.
    std::string coefficients_sha256;
    std::string frames_reference;
    double tolerance = 0;
};

struct Manifest {
    std::string dir;
    std::vector<Entry> entries;
};

bool is_hex_digest(const std::string& s) {
    if (s.size() != 64) return false;
    for (char c : s)
        if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
    return true;
}

std::string join_path(const std::string& dir, const std::string& file) {
    if (!file.empty() && file[0] == '/') return file;
    return dir + "/" + file;
}

// Reads DIR/manifest.json. With `checking`, every field a check needs must be there and well
// formed; --write-outputs needs only names and files.
Manifest read_manifest(const std::string& dir, bool checking) {
    const std::string path = dir + "/manifest.json";
    std::vector<uint8_t> bytes = read_file(path, size_t(64) << 20);
    json j = json::parse(bytes.begin(), bytes.end(), nullptr, false);
    if (j.is_discarded()) throw Error(path + ": not valid JSON");
    if (!j.is_object() || !j.contains("entries") || !j["entries"].is_array())
        throw Error(path + ": no \"entries\" array");
    Manifest m;
    m.dir = dir;
    std::set<std::string> names;
    size_t position = 0;
    for (const json& e : j["entries"]) {
        ++position;
        std::string where = path + ": entry " + std::to_string(position);
        if (!e.is_object()) throw Error(where + " is not an object");
        auto text = [&](const char* key, bool required) -> std::string {
            if (!e.contains(key)) {
                if (required) throw Error(where + ": missing \"" + key + "\"");
                return "";
            }
            if (!e[key].is_string()) throw Error(where + ": \"" + key + "\" is not a string");
            return e[key].get<std::string>();
        };
        auto count = [&](const char* key) -> uint32_t {
            if (!e.contains(key) || !e[key].is_number_unsigned() ||
                e[key].get<uint64_t>() > 0xffffffffu)
                throw Error(where + ": \"" + key + "\" must be an unsigned 32-bit number");
            return e[key].get<uint32_t>();
        };
        Entry x;
        x.position = position;
        x.name = text("name", true);
        where += " (" + x.name + ")";
        if (x.name.empty() || x.name.size() > 200) throw Error(where + ": bad name");
        for (char c : x.name)
            if (!std::isalnum((unsigned char)c) && c != '-' && c != '_' && c != '.')
                throw Error(where + ": a name holds only letters, digits, '-', '_' and '.'");
        if (!names.insert(x.name).second) throw Error(where + ": the name is not unique");
        x.file = text("file", true);
        if (checking) {
            x.expect = text("expect", true);
            if (!known_result_name(x.expect))
                throw Error(where + ": \"expect\" must be \"ok\" or an HDMC_ERROR_* name, not '" +
                            x.expect + "'");
        }
        if (checking && x.expect == "ok") {
            x.version = count("version");
            x.vertices = count("vertices");
            x.frames = count("frames");
            x.triangles = count("triangles");
            x.mode = text("mode", true);
            x.structure = text("structure", true);
            x.frames_compare = text("frames_compare", true);
            x.frames_sha256 = text("frames_sha256", true);
            x.triangles_sha256 = text("triangles_sha256", true);
            if (!is_hex_digest(x.frames_sha256))
                throw Error(where + ": \"frames_sha256\" is not 64 lower-case hex digits");
            if (x.triangles == 0 ? x.triangles_sha256 != "none"
                                 : !is_hex_digest(x.triangles_sha256))
                throw Error(where + ": \"triangles_sha256\" must be 64 lower-case hex digits, "
                                    "or \"none\" exactly when triangles is 0");
            if (e.contains("coefficients_sha256")) {
                x.coefficients_sha256 = text("coefficients_sha256", true);
                if (!is_hex_digest(x.coefficients_sha256))
                    throw Error(where +
                                ": \"coefficients_sha256\" is not 64 lower-case hex digits");
            }
            if (x.frames_compare == "tolerance") {
                x.frames_reference = text("frames_reference", true);
                if (!e.contains("tolerance") || !e["tolerance"].is_number() ||
                    !(e["tolerance"].get<double>() >= 0))
                    throw Error(where + ": \"tolerance\" must be a number >= 0");
                x.tolerance = e["tolerance"].get<double>();
            } else if (x.frames_compare != "sha256") {
                throw Error(where + ": unknown \"frames_compare\" '" + x.frames_compare +
                            "' (sha256, tolerance)");
            }
        }
        m.entries.push_back(std::move(x));
    }
    if (m.entries.empty()) throw Error(path + ": no entries");
    return m;
}

// One decode by libhdmc, in the order a decoder meets the parts: header and framing, the
// connectivity block, then the frames.
struct Decoded {
    int result = HDMC_OK;
    std::string message; // why, when result is not HDMC_OK
    hdmc_stream_info info{};
    std::vector<float> positions;
    std::vector<uint32_t> indices;
    std::vector<double> coefficients; // coefficient-domain streams only, F x 3V, display order
};

// The binary64 frames of a coefficient-domain stream (FORMAT.md 5.5), frame after frame.
int decode_coefficients(Decoded& d, const std::vector<uint8_t>& stream, size_t max_memory) {
    const size_t n = size_t(d.info.vertex_count) * 3;
    hdmc_decoder_options o = decoder_options(max_memory);
    hdmc_decoder* dec = nullptr;
    int r = hdmc_decoder_create_with_options(&dec, stream.data(), stream.size(), &o);
    if (r != HDMC_OK) return r;
    d.coefficients.resize(n * d.info.frame_count);
    for (uint32_t f = 0; f < d.info.frame_count && r == HDMC_OK; ++f)
        r = hdmc_decoder_decode_reconstruction(dec, f, d.coefficients.data() + f * n, n);
    hdmc_decoder_destroy(dec);
    return r;
}

std::vector<uint8_t> doubles_bytes(const std::vector<double>& v) {
    std::vector<uint8_t> b(v.size() * 8);
    for (size_t i = 0; i < v.size(); ++i) {
        uint64_t u;
        std::memcpy(&u, &v[i], 8);
        for (int k = 0; k < 8; ++k)
            b[i * 8 + size_t(k)] = uint8_t(u >> (8 * k)); // little-endian whatever the host
    }
    return b;
}

Decoded decode_libhdmc(const std::vector<uint8_t>& stream, size_t max_memory) {
    Decoded d;
    auto fail = [&](int r) {
        d.result = r;
        d.message = hdmc_result_message(r);
        return d;
    };
    int r = hdmc_read_info(&d.info, stream.data(), stream.size());
    if (r != HDMC_OK) return fail(r);
    const double output = double(d.info.vertex_count) * 12 * double(d.info.frame_count) +
                          double(d.info.triangle_count) * 12;
    if (max_memory && output + double(hdmc_decoder_memory(&d.info)) > double(max_memory)) {
        d.result = HDMC_ERROR_MEMORY_LIMIT;
        d.message =
            "decoding needs " + bytes_text(output) + " of output, " + over_budget(max_memory);
        return d;
    }
    d.indices.resize(size_t(d.info.triangle_count) * 3);
    if (d.info.triangle_count) {
        r = hdmc_decode_connectivity(d.indices.data(), d.indices.size(), stream.data(),
                                     stream.size());
        if (r != HDMC_OK) return fail(r);
    }
    d.positions.resize(size_t(d.info.vertex_count) * 3 * d.info.frame_count);
    hdmc_decoder_options o = decoder_options(max_memory);
    r = hdmc_decode_with_options(d.positions.data(), d.positions.size(), stream.data(),
                                 stream.size(), &o);
    if (r != HDMC_OK) return fail(r);
    if (d.info.domain == HDMC_DOMAIN_COEFFICIENTS) {
        // Twice the frames' memory: the suite's streams are small, and this is a test tool.
        r = decode_coefficients(d, stream, max_memory);
        if (r != HDMC_OK) return fail(r);
    }
    return d;
}

// Where two frame sequences first differ and by how much at most (NaN counts as a
// difference larger than any tolerance).
struct Difference {
    bool any = false;
    size_t first = 0;
    float got = 0, want = 0;
    double max_abs = 0;
};

Difference compare_floats(const std::vector<float>& got, const std::vector<float>& want) {
    Difference d;
    for (size_t i = 0; i < got.size() && i < want.size(); ++i) {
        uint32_t a, b;
        std::memcpy(&a, &got[i], 4);
        std::memcpy(&b, &want[i], 4);
        if (a == b) continue;
        if (!d.any) {
            d.any = true;
            d.first = i;
            d.got = got[i];
            d.want = want[i];
        }
        double diff = std::fabs(double(got[i]) - double(want[i]));
        d.max_abs = std::isnan(diff) ? INFINITY : std::max(d.max_abs, diff);
    }
    return d;
}

std::string describe_position(size_t i, uint32_t vertices) {
    size_t frame = i / (size_t(vertices) * 3), vertex = i / 3 % vertices;
    char buf[96];
    std::snprintf(buf, sizeof buf, "frame %zu, vertex %zu, %c", frame, vertex, "xyz"[i % 3]);
    return buf;
}

std::string number_text(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

struct Outcome {
    bool pass = false;
    std::string frames = "-", triangles = "-"; // per part: exact, within tolerance, mismatch...
    std::string coefficients;                  // coefficient-domain entries: exact, mismatch...
    std::string result;                        // what the decoder reported
    std::string detail;                        // why it failed, or a note
};

// The outputs of the decoder under test: libhdmc's decode, or the files of another decoder.
struct Outputs {
    std::string error;                 // HDMC_ERROR_* name, or "" when it decoded
    std::string error_detail;          // what else it said
    std::vector<uint8_t> frames, tris; // raw little-endian bytes
    std::vector<uint8_t> coefficients; // NAME.f64: binary64 little-endian
    bool has_tris = false, has_coefficients = false;
};

bool file_exists(const std::string& path) {
    FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return false;
    std::fclose(f);
    return true;
}

std::string trim(const std::string& s) {
    size_t b = s.find_first_not_of(" \t\r\n"), e = s.find_last_not_of(" \t\r\n");
    return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

Outcome check_entry(const Entry& e, const Manifest& m, const std::string& outputs_dir,
                    size_t max_memory) {
    Outcome o;
    std::vector<uint8_t> stream;
    try {
        stream = read_file(join_path(m.dir, e.file), max_memory);
    } catch (const Error& err) {
        o.detail = err.what();
        return o;
    }
    // libhdmc's decode: the output under test, or (with --outputs) the reference for saying
    // where another decoder's output differs.
    Decoded lib = decode_libhdmc(stream, max_memory);
    Outputs out;
    if (outputs_dir.empty()) {
        if (lib.result != HDMC_OK) {
            out.error = result_name(lib.result);
            out.error_detail = lib.message;
        } else {
            out.frames = frames_bytes(lib.positions);
            out.tris = triangles_bytes(lib.indices);
            out.has_tris = true;
            out.coefficients = doubles_bytes(lib.coefficients);
            out.has_coefficients = !lib.coefficients.empty();
        }
    } else {
        const std::string base = outputs_dir + "/" + e.name;
        try {
            if (file_exists(base + ".err")) {
                std::vector<uint8_t> t = read_file(base + ".err", 4096);
                std::string text = trim(std::string(t.begin(), t.end()));
                out.error = text.substr(0, text.find_first_of(" \t\r\n"));
                if (out.error.empty()) out.error = "(empty " + e.name + ".err)";
                if (file_exists(base + ".f32"))
                    throw Error(base + ".err and " + e.name + ".f32 both exist");
            } else {
                if (!file_exists(base + ".f32"))
                    throw Error("neither " + e.name + ".f32 nor " + e.name + ".err in " +
                                outputs_dir);
                out.frames = read_file(base + ".f32", max_memory);
                if (file_exists(base + ".tri")) {
                    out.tris = read_file(base + ".tri", max_memory);
                    out.has_tris = true;
                }
                if (file_exists(base + ".f64")) {
                    out.coefficients = read_file(base + ".f64", max_memory);
                    out.has_coefficients = true;
                }
            }
        } catch (const Error& err) {
            o.result = "no output";
            o.detail = err.what();
            return o;
        }
    }
    o.result = out.error.empty() ? "decoded" : out.error;

    if (e.expect != "ok") {
        o.pass = out.error == e.expect;
        if (!o.pass)
            o.detail = out.error.empty() ? "decoded a stream that must be rejected with " + e.expect
                                         : "reported " + out.error + ", expected " + e.expect;
        return o;
    }
    if (!out.error.empty()) {
        o.detail = "reported " + out.error +
                   (out.error_detail.empty() ? "" : " (" + out.error_detail + ")") +
                   ", expected a decode";
        return o;
    }
    if (lib.result == HDMC_OK && outputs_dir.empty()) {
        // The stream must be the one the manifest describes: a swapped file is a suite error,
        // not a decoder's.
        const hdmc_stream_info& i = lib.info;
        std::string mode = i.mode == HDMC_MODE_BEST ? "best" : "paper";
        if (i.version != e.version || mode != e.mode || i.vertex_count != e.vertices ||
            i.frame_count != e.frames || i.triangle_count != e.triangles ||
            hdmc_structure_name(i.structure) != e.structure) {
            o.detail = "the stream's header (version " + std::to_string(i.version) + ", " + mode +
                       ", " + hdmc_structure_name(i.structure) + ", V " +
                       std::to_string(i.vertex_count) + ", F " + std::to_string(i.frame_count) +
                       ", T " + std::to_string(i.triangle_count) + ") is not the manifest's";
            return o;
        }
    }

    std::vector<std::string> problems;
    // Frames.
    const size_t frame_bytes = size_t(e.vertices) * 12 * e.frames;
    if (out.frames.size() != frame_bytes) {
        o.frames = "wrong size";
        problems.push_back("frames: " + std::to_string(out.frames.size()) + " bytes, expected " +
                           std::to_string(frame_bytes) + " (" + std::to_string(e.frames) +
                           " frames x " + std::to_string(e.vertices) + " vertices x 3 float32)");
    } else {
        std::string digest = sha256_hex(out.frames.data(), out.frames.size());
        if (digest == e.frames_sha256) {
            o.frames = "exact";
        } else {
            std::vector<float> got = floats_from(out.frames);
            if (e.frames_compare == "tolerance") {
                std::vector<uint8_t> ref;
                o.frames = "no reference";
                try {
                    ref = read_file(join_path(m.dir, e.frames_reference), max_memory);
                    if (sha256_hex(ref.data(), ref.size()) != e.frames_sha256)
                        throw Error(e.frames_reference + " does not have the manifest's "
                                                         "frames_sha256");
                    if (ref.size() != frame_bytes)
                        throw Error(e.frames_reference + " has " + std::to_string(ref.size()) +
                                    " bytes, not " + std::to_string(frame_bytes));
                } catch (const Error& err) {
                    ref.clear();
                    problems.push_back(err.what());
                }
                if (!ref.empty()) {
                    // The digest matched, so the reference has the frames' size.
                    Difference d = compare_floats(got, floats_from(ref));
                    if (d.max_abs <= e.tolerance) {
                        o.frames = "within tolerance";
                        o.detail = "max |difference| " + number_text(d.max_abs) +
                                   " <= " + number_text(e.tolerance);
                    } else {
                        o.frames = "beyond tolerance";
                        problems.push_back("frames: max |difference| " + number_text(d.max_abs) +
                                           " > tolerance " + number_text(e.tolerance) +
                                           "; first at " + describe_position(d.first, e.vertices));
                    }
                }
            } else {
                o.frames = "mismatch";
                std::string p = "frames sha256 " + digest.substr(0, 16) + "..., expected " +
                                e.frames_sha256.substr(0, 16) + "...";
                if (!outputs_dir.empty() && lib.result == HDMC_OK &&
                    lib.positions.size() == got.size()) {
                    Difference d = compare_floats(got, lib.positions);
                    if (d.any)
                        p += "; first difference from libhdmc at " +
                             describe_position(d.first, e.vertices) + ": " + number_text(d.got) +
                             " vs " + number_text(d.want) + ", max |difference| " +
                             number_text(d.max_abs);
                }
                problems.push_back(p);
            }
        }
    }
    // Coefficient frames: exact, whatever the float output's tolerance.
    if (!e.coefficients_sha256.empty()) {
        const size_t bytes = size_t(e.vertices) * 24 * e.frames;
        o.coefficients = "mismatch";
        if (!out.has_coefficients) {
            o.coefficients = "missing";
            problems.push_back("coefficients: no " + e.name + ".f64");
        } else if (out.coefficients.size() != bytes) {
            o.coefficients = "wrong size";
            problems.push_back("coefficients: " + std::to_string(out.coefficients.size()) +
                               " bytes, expected " + std::to_string(bytes) + " (" +
                               std::to_string(e.frames) + " frames x " +
                               std::to_string(e.vertices) + " vertices x 3 binary64)");
        } else if (sha256_hex(out.coefficients.data(), out.coefficients.size()) !=
                   e.coefficients_sha256) {
            problems.push_back("coefficients sha256 differs (they must be bit-exact)");
        } else {
            o.coefficients = "exact";
        }
    }
    // Triangles.
    if (e.triangles == 0) {
        o.triangles = "none";
        if (out.has_tris && !out.tris.empty()) {
            o.triangles = "unexpected";
            problems.push_back("triangles: the stream has none, but " +
                               std::to_string(out.tris.size()) + " bytes were output");
        }
    } else if (!out.has_tris) {
        o.triangles = "missing";
        problems.push_back("triangles: no " + e.name + ".tri");
    } else if (out.tris.size() != size_t(e.triangles) * 12) {
        o.triangles = "wrong size";
        problems.push_back("triangles: " + std::to_string(out.tris.size()) + " bytes, expected " +
                           std::to_string(size_t(e.triangles) * 12) + " (" +
                           std::to_string(e.triangles) + " x 3 u32)");
    } else if (sha256_hex(out.tris.data(), out.tris.size()) == e.triangles_sha256) {
        o.triangles = "exact";
    } else {
        o.triangles = "mismatch";
        std::string p = "triangles sha256 differs";
        if (!outputs_dir.empty() && lib.result == HDMC_OK) {
            std::vector<uint8_t> want = triangles_bytes(lib.indices);
            for (size_t i = 0; i + 12 <= want.size(); i += 12)
                if (std::memcmp(want.data() + i, out.tris.data() + i, 12) != 0) {
                    p += "; first difference from libhdmc at triangle " + std::to_string(i / 12);
                    break;
                }
        }
        problems.push_back(p);
    }
    o.pass = problems.empty();
    for (const std::string& p : problems)
        o.detail += (o.detail.empty() ? "" : "; ") + p;
    return o;
}

// Writes libhdmc's outputs of every entry: what the manifest's digests are taken over, and
// what a second implementation can compare its own files with.
int write_outputs(const Manifest& m, const std::string& outputs_dir, bool json_out,
                  size_t max_memory) {
    // All of them or none: a run that fails on a later entry leaves no partial set to compare.
    OutputFiles files;
    files.make_folder(outputs_dir);
    json written = json::array();
    std::string lines;
    for (const Entry& e : m.entries) {
        std::vector<uint8_t> stream = read_file(join_path(m.dir, e.file), max_memory);
        Decoded d = decode_libhdmc(stream, max_memory);
        const std::string base = outputs_dir + "/" + e.name;
        json w{{"name", e.name}, {"result", result_name(d.result)}};
        if (d.result != HDMC_OK) {
            std::string text = std::string(result_name(d.result)) + "\n";
            files.add(base + ".err", text.data(), text.size());
            w["files"] = json::array({e.name + ".err"});
        } else {
            std::vector<uint8_t> f = frames_bytes(d.positions);
            files.add(base + ".f32", f.data(), f.size());
            w["files"] = json::array({e.name + ".f32"});
            w["frames_sha256"] = sha256_hex(f.data(), f.size());
            if (!d.coefficients.empty()) {
                std::vector<uint8_t> c = doubles_bytes(d.coefficients);
                files.add(base + ".f64", c.data(), c.size());
                w["files"].push_back(e.name + ".f64");
                w["coefficients_sha256"] = sha256_hex(c.data(), c.size());
            }
            if (d.info.triangle_count) {
                std::vector<uint8_t> t = triangles_bytes(d.indices);
                files.add(base + ".tri", t.data(), t.size());
                w["files"].push_back(e.name + ".tri");
                w["triangles_sha256"] = sha256_hex(t.data(), t.size());
            }
        }
        char line[256];
        std::snprintf(line, sizeof line, "%-40s %s\n", e.name.c_str(),
                      d.result == HDMC_OK ? "decoded" : result_name(d.result));
        lines += line;
        written.push_back(w);
    }
    files.commit();
    if (!json_out) std::fputs(lines.c_str(), stdout);
    if (json_out)
        std::printf(
            "%s\n",
            json{{"suite", m.dir}, {"outputs", outputs_dir}, {"entries", written}}.dump(2).c_str());
    else
        std::printf("wrote libhdmc's outputs of %zu entries to %s\n", m.entries.size(),
                    outputs_dir.c_str());
    return 0;
}

} // namespace

int cmd_conformance(int argc, char** argv) {
    CommandSpec spec{
        "conformance",
        "DIR [--outputs OUTDIR] [--entry NAME] [--json]   (or --write-outputs OUTDIR, --hash FILE)",
        "Checks a decoder against the conformance suite in DIR (tests/conformance): for every "
        "entry of DIR/manifest.json, the SHA-256 of the decoded frames (float32 little-endian, "
        "display order, frame-major, x y z per vertex) and of the decoded triangles (u32 "
        "little-endian), or the error a damaged stream must be rejected with. The decoder is "
        "libhdmc, or with --outputs another implementation's files OUTDIR/NAME.f32 and "
        "NAME.tri, or NAME.err holding the HDMC_ERROR_* name it reported. Prints pass/fail per "
        "entry and exits 1 if any fails. See tests/conformance/README.md.",
        {{"outputs", "OUTDIR", "check another decoder's output files instead of libhdmc's"},
         {"write-outputs", "OUTDIR",
          "write libhdmc's outputs of every entry (NAME.f32, NAME.tri, NAME.err) and check "
          "nothing"},
         {"entry", "NAME", "check only this entry"},
         {"hash", "FILE", "print the SHA-256 of FILE's bytes (as the suite computes it) and exit"},
         kMaxMemoryOption},
        0,
        1};
    Args args;
    if (!parse_args(spec, argc, argv, args)) return 0;
    const size_t max_memory = max_memory_from(args);
    if (args.has("hash")) {
        if (!args.positional.empty() || args.has("outputs") || args.has("write-outputs"))
            throw Error("--hash FILE takes no DIR, --outputs or --write-outputs", 2);
        const std::string file = args.get("hash", "");
        std::vector<uint8_t> bytes = read_file(file, max_memory);
        std::string digest = sha256_hex(bytes.data(), bytes.size());
        if (args.json)
            std::printf(
                "%s\n",
                json{{"file", file}, {"bytes", bytes.size()}, {"sha256", digest}}.dump(2).c_str());
        else
            std::printf("%s  %s\n", digest.c_str(), file.c_str());
        return 0;
    }
    if (args.positional.empty())
        throw Error(std::string("usage: hdmc conformance ") + spec.usage, 2);
    if (args.has("outputs") && args.has("write-outputs"))
        throw Error("--outputs and --write-outputs exclude each other", 2);
    const std::string dir = args.positional[0];
    if (!is_directory(dir)) throw Error(dir + ": not a folder");
    Manifest m = read_manifest(dir, !args.has("write-outputs"));
    if (args.has("entry")) {
        std::string only = args.get("entry", "");
        std::vector<Entry> kept;
        for (Entry& e : m.entries)
            if (e.name == only) kept.push_back(e);
        if (kept.empty()) throw Error(dir + "/manifest.json: no entry named '" + only + "'");
        m.entries = kept;
    }
    if (args.has("write-outputs"))
        return write_outputs(m, args.get("write-outputs", ""), args.json, max_memory);

    const std::string outputs_dir = args.get("outputs", "");
    if (!outputs_dir.empty() && !is_directory(outputs_dir))
        throw Error(outputs_dir + ": not a folder");
    json results = json::array();
    size_t passed = 0;
    for (const Entry& e : m.entries) {
        Outcome o = check_entry(e, m, outputs_dir, max_memory);
        passed += o.pass;
        if (args.json) {
            json r{{"name", e.name},          {"file", e.file},     {"expect", e.expect},
                   {"pass", o.pass},          {"result", o.result}, {"frames", o.frames},
                   {"triangles", o.triangles}};
            if (!o.coefficients.empty()) r["coefficients"] = o.coefficients;
            if (!o.detail.empty()) r["detail"] = o.detail;
            results.push_back(r);
        } else {
            std::printf("%s %-40s %s%s%s\n", o.pass ? "PASS" : "FAIL", e.name.c_str(),
                        e.expect == "ok"
                            ? ("frames " + o.frames +
                               (o.coefficients.empty() ? "" : ", coefficients " + o.coefficients) +
                               ", triangles " + o.triangles)
                                  .c_str()
                            : ("rejected: " + o.result).c_str(),
                        o.detail.empty() ? "" : ": ", o.detail.c_str());
        }
    }
    const size_t failed = m.entries.size() - passed;
    const std::string decoder = outputs_dir.empty() ? "libhdmc" : "outputs in " + outputs_dir;
    if (args.json) {
        std::printf("%s\n", json{{"suite", dir},
                                 {"decoder", decoder},
                                 {"entries", results},
                                 {"passed", passed},
                                 {"failed", failed}}
                                .dump(2)
                                .c_str());
    } else {
        std::printf("conformance (%s): %zu of %zu entries pass", decoder.c_str(), passed,
                    m.entries.size());
        if (failed) std::printf(", %zu FAIL", failed);
        std::printf("\n");
    }
    return failed ? 1 : 0;
}

} // namespace hdmc::cli
