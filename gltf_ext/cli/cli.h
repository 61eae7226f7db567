// Shared plumbing of the hdmc command-line tool: argument parsing, errors, progress, atomic
// file output, and the OBJ-sequence reader/writer.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hdmc.h"

namespace hdmc::cli {

using json = nlohmann::ordered_json;

// A data or usage problem: main prints "hdmc: error: <what>" and exits with `code`.
struct Error : std::runtime_error {
    int code;
    explicit Error(const std::string& what, int exit_code = 1)
        : std::runtime_error(what), code(exit_code) {}
};

struct OptionSpec {
    const char* name;  // without the leading "--"
    const char* value; // placeholder of its value, or nullptr for a flag
    const char* help;
};

struct CommandSpec {
    const char* name;
    const char* usage;               // e.g. "FRAMES_DIR OUT.hdmc [options]"
    const char* description;         // one paragraph
    std::vector<OptionSpec> options; // --help and --json are implied
    size_t min_positional, max_positional;
};

struct Args {
    std::vector<std::string> positional;
    std::map<std::string, std::string> values; // options with a value
    std::map<std::string, bool> flags;
    bool json = false;

    bool has(const std::string& name) const { return values.count(name) || flags.count(name); }
    std::string get(const std::string& name, const std::string& fallback) const;
    double number(const std::string& name, double fallback) const; // checks the syntax
    uint32_t count(const std::string& name, uint32_t fallback, uint32_t min, uint32_t max) const;
};

// Parses argv (after the command name). Returns false when --help was given (usage printed).
// Throws Error (exit code 2) on unknown options, missing values or positional-count mismatch.
bool parse_args(const CommandSpec& spec, int argc, char** argv, Args& args);
void print_usage(const CommandSpec& spec);

// Outputs that appear together or not at all; every file the CLI (and the viewer) writes goes
// through one. add() writes a temporary file beside its path under a fresh random name,
// ".NAME.tmp-XXXXXXXXXXXX", created with O_CREAT|O_EXCL|O_NOFOLLOW (so nothing planted at that name
// is opened or written through: it only makes the creation retry under another name) and mode 0666
// minus the umask, as a plain fopen output gets. commit() makes them durable (fsync, or one syncfs
// for many), so a final name never points at data a crash could still lose, then renames them into
// place in the order added: whatever is at a final name (a file, a symlink, a FIFO) is replaced by
// the rename, never opened or followed. Missing folders are created (mkdir -p); a folder given to
// make_folder must not be a symlink, since its frames would land wherever it points. When the set
// is destroyed without a successful commit, it removes its temporaries, the files it already
// renamed and the folders it created (those still empty), so a failed run leaves nothing of its
// own. A run killed by a signal can leave its temporaries. Errors throw Error naming the output.
class OutputFiles {
  public:
    OutputFiles() = default;
    OutputFiles(const OutputFiles&) = delete;
    OutputFiles& operator=(const OutputFiles&) = delete;
    ~OutputFiles();
    // mkdir -p; the folders it creates are taken away again on failure.
    void make_folder(const std::string& dir);
    void add(const std::string& path, const void* data, size_t size);
    // A file to unlink at commit, after the renames: the stale frames of a longer earlier run.
    void remove_on_commit(const std::string& path);
    void commit();
    // The folder path's open descriptor (make_folder's, or opened for add), for listing it.
    int folder_fd(const std::string& dir);

  private:
    struct File {
        std::string path, dir, name, temp; // dir without trailing '/'; temp's name in dir
    };
    std::vector<std::pair<std::string, int>> folders_; // path without trailing '/', fd
    std::vector<std::string> created_;                 // folders made here, outermost first
    std::vector<File> files_;
    std::vector<File> stale_;
    size_t renamed_ = 0;
    bool committed_ = false;
    static File split(const std::string& path); // throws Error when path names no file
    int open_folder(const std::string& dir, const std::string& output, bool follow);
};

// One file through an OutputFiles: a reader never sees it half-written, and a failure leaves
// nothing. Its folder must exist. Throws Error naming path.
void write_file_atomic(const std::string& path, const void* data, size_t size);
// Throws Error naming the path: cannot open, a folder, larger than max_bytes (0: no limit).
std::vector<uint8_t> read_file(const std::string& path, size_t max_bytes = 0);

// The memory budget of one command (--max-memory): bytes of decoded data it may hold, e.g.
// frames x vertices x 12 for a sequence. Inputs that would need more are refused before
// anything is allocated for them.
constexpr size_t kDefaultMaxMemory = size_t(1) << 30;
extern const OptionSpec kMaxMemoryOption;
// Lifts the rule that a glTF file's URIs stay inside its folder (gltf::Limits).
extern const OptionSpec kOutsideFolderOption;
// --max-memory BYTES with an optional binary suffix (K, M, G, T: 512M, 2G); 0 means no limit.
size_t max_memory_from(const Args& args);
std::string bytes_text(double bytes); // "1.5 GiB"
// "more than the memory budget (--max-memory 1 GiB)", for the messages of refused inputs.
std::string over_budget(size_t max_memory);

// Progress on stderr ("label 12/400"), redrawn at most every 100 ms on a terminal, one line at
// the end otherwise, held back until the command succeeds (flush_progress_log), so an error
// stays the only line even when it comes after a finished stage; silent when quiet.
class Progress {
  public:
    Progress(const char* label, size_t total, bool quiet = false);
    ~Progress();
    void update(size_t done);
    // For work whose size is only known at its end (a search that stops when it converges).
    void set_total(size_t total) { total_ = total; }
    void finish();
    static int callback(void* self, size_t done, size_t total); // for hdmc_progress_fn

  private:
    const char* label_;
    size_t total_, done_ = 0;
    bool quiet_, tty_, finished_ = false;
    double start_, last_ = -1;
};

double now_seconds();
void flush_progress_log(); // prints the held-back lines; main calls it when a command succeeds

// A dynamic mesh in memory: frame-major positions and one triangle list.
struct Sequence {
    size_t vertex_count = 0, frame_count = 0;
    std::vector<float> positions;
    std::vector<uint32_t> indices;
    std::vector<std::string> files; // source files, when read from a folder
};

// Reads a folder of OBJ files (one per frame, natural sort order: 2.obj before 10.obj).
// Faces with more than three vertices are split into fans (linear in the line's length).
// A UTF-8 byte order mark at the start of a file is skipped. Throws Error naming the file and
// line, or the folder when frames x vertices x 12 bytes would exceed max_memory (0: no limit).
Sequence read_obj_sequence(const std::string& dir, bool quiet = false,
                           size_t max_memory = kDefaultMaxMemory);
// Writes 1.obj ... F.obj into dir through one OutputFiles (all appear at the end, or none and
// no new folder). An existing dir keeps its other files, but reading it back must give this
// sequence: frames N.obj beyond F (a longer earlier run's) are removed at the commit, and any
// other .obj file (or a folder named like a frame) refuses the run before anything is written.
void write_obj_sequence(const std::string& dir, const Sequence& s, bool quiet = false);
bool natural_less(const std::string& a, const std::string& b);
bool is_directory(const std::string& path);
std::string extension_lower(const std::string& path); // ".glb"

// Quantities every command reports.
double bounding_box_diagonal(const Sequence& s);
double max_abs_coordinate(const std::vector<float>& positions);
// Uncompressed size the ratio refers to: float32 positions of every frame + uint32 indices.
size_t raw_bytes(const Sequence& s);

// Option parsing shared by commands that encode.
extern const std::vector<OptionSpec> kEncodeOptions;
hdmc_encode_options encode_options_from(const Args& args, double default_step);
hdmc_structure parse_structure(const std::string& name);

// The steps that make sense for data whose largest |coordinate| is max_abs and whose frames
// have vertex_count vertices: from 2^-32 of max_abs (far finer than float32 holds; the
// quantization indices stay far from the format's 2^62) to 8 sqrt(3V) max_abs (every index
// is zero already: see search_step).
struct StepRange {
    double lo, hi;
};
StepRange step_range(double max_abs, size_t vertex_count);
// Refuses with a message the user can act on what hdmc_encode would refuse with a bare code:
// best mode without triangles, a --step outside step_range (only when user_step). source
// names the input in the message.
void check_encodable(const Sequence& s, const hdmc_encode_options& o, bool user_step,
                     const std::string& source);
void check_step(double step, double max_abs, size_t vertex_count, const std::string& source);

// Refuses a stream whose decoder (hdmc_decoder_memory) plus output_bytes of the caller's would
// exceed max_memory (0: no limit), naming `name` and what each part needs.
void check_decoder_memory(const hdmc_stream_info& info, size_t output_bytes, size_t max_memory,
                          const std::string& name);
// Decoder options with the budget, for hdmc_decoder_create_with_options.
hdmc_decoder_options decoder_options(size_t max_memory);

// What `hdmc decode` checks of a stream before its frames: the header and the packet framing
// (hdmc_read_info), the decoded frames (frames x vertices x 12 bytes) plus the indices and the
// decoder against max_memory, and the connectivity block decoded (into triangles when not
// null). Returns the header. Throws Error naming `name` with the library's message.
hdmc_stream_info open_stream(const std::vector<uint8_t>& stream, const std::string& name,
                             size_t max_memory, std::vector<uint32_t>* triangles);
// Decodes every frame of a stream open_stream accepted, frame f into out + 3V f, or with out
// null into one frame of scratch (the frames checked, not kept). Returns each frame's facts,
// those of the decode (golomb_k, nonzero_count, symbol_count) included. Throws as open_stream.
std::vector<hdmc_frame_info> decode_frames(const std::vector<uint8_t>& stream,
                                           const std::string& name, size_t max_memory, float* out);
// Decodes a whole stream: open_stream, then decode_frames. Throws as they do.
Sequence decode_stream(const std::vector<uint8_t>& stream, const std::string& name,
                       size_t max_memory = kDefaultMaxMemory);

// ------------------------------------------------------------------------------------------------
// Rate control: --rms, --bitrate or --size chooses the quantizer step instead of --step.

extern const std::vector<OptionSpec> kRateOptions;

struct RateTarget {
    enum Kind { kNone, kRms, kBitrate, kSize } kind = kNone;
    double value = 0; // RMS in position units, bits per vertex per frame, or bytes
    explicit operator bool() const { return kind != kNone; }
    const char* option() const; // "rms", "bitrate", "size"
};

// Reads --rms / --bitrate / --size. Throws Error (exit code 2) when more than one of them is
// given, when one comes with --step, or when the value is not > 0.
RateTarget rate_target_from(const Args& args);

// What one encode at `step` achieved.
struct RateTrial {
    double step = 0, rms = 0, bpvf = 0;
    size_t bytes = 0;
};

struct RateSearch {
    RateTarget target;
    double default_step = 0;                 // the encoder's default (diagonal / 1000): first guess
    double max_abs = 0;                      // largest |coordinate| of the input: bounds the search
    size_t vertex_count = 0;                 // vertices of one frame (all primitives for glTF)
    std::function<RateTrial(double)> encode; // one encode, quiet
    std::function<void()> keep; // called right after the encode whose output is the new choice
    bool quiet = false;
};

struct RateResult {
    RateTrial chosen;
    double missed_step = 0; // the step at the other end of the final bracket (0: none, the
                            // chosen step is the end of the range searched)
    size_t trials = 0;
    double seconds = 0;
};

// Bisection on log(step) for the largest step that meets an RMS target, or the smallest that
// meets a bitrate or size target. Throws Error when no step in the range searched meets it.
RateResult search_step(const RateSearch& search);
json rate_json(const RateTarget& target, const RateResult& result);
void print_rate_summary(const RateTarget& target, const RateResult& result);

} // namespace hdmc::cli
