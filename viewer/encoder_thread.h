// hdmc-view: the background thread that loads inputs and (re-)encodes the original whenever
// the step or the structure changes, so the UI never waits for either.
//
// Jobs run one at a time in the order given; a new job cancels the one that is running (through
// hdmc_encode's progress callback) and replaces any that has not started, so dragging the step
// slider only ever encodes the latest value.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "app_state.h"

namespace hdmc::view {

struct JobResult {
    enum Kind { Loaded, Encoded, Failed } kind = Failed;
    std::shared_ptr<const Sequence> sequence;    // Loaded
    std::shared_ptr<const EncodedStream> stream; // Encoded
    std::string error;                           // Failed: for the user
};

// Encodes sequence with options on the calling thread (what the thread runs; also used by
// tests and benchmarks), and its normals, when it has them, at normal_step (0: the sequence's
// normal_step). progress is polled between frames; it may be null.
// Returns null and sets error when hdmc_encode fails or progress said stop.
std::shared_ptr<EncodedStream> encode_sequence(const Sequence& sequence,
                                               const hdmc_encode_options& options,
                                               hdmc_progress_fn progress, void* progress_user,
                                               std::string& error, double normal_step = 0);

// A new EncodedStream::generation (thread-safe; every stream, encoded or stored, takes one).
uint64_t next_stream_generation();

class EncoderThread {
  public:
    EncoderThread();
    ~EncoderThread(); // cancels the running job and joins
    EncoderThread(const EncoderThread&) = delete;
    EncoderThread& operator=(const EncoderThread&) = delete;

    // Loads source (see load_input); original: the --original folder, or empty.
    void load(const std::string& source, const std::string& original = "");
    void encode(std::shared_ptr<const Sequence> sequence, const hdmc_encode_options& options,
                double normal_step = 0);

    // Drops the pending job and stops the running one; neither reports a result.
    void cancel();
    // Moves the oldest finished result into out; false when there is none.
    bool poll(JobResult& out);
    JobStatus status() const;

  private:
    struct Job {
        uint64_t id = 0;
        bool is_load = false;
        std::string source, original;
        std::shared_ptr<const Sequence> sequence;
        hdmc_encode_options options{};
        double normal_step = 0;
    };
    void submit(Job job);
    void run();
    void run_job(const Job& job);
    static int progress(void* self, size_t done, size_t total);

    mutable std::mutex mutex_;
    std::condition_variable wake_;
    bool stop_ = false;
    uint64_t next_id_ = 1;
    uint64_t latest_id_ = 0;  // jobs older than this are cancelled
    uint64_t running_id_ = 0; // the job inside run_job, 0 when idle
    std::deque<Job> pending_; // at most one
    std::deque<JobResult> results_;
    JobStatus status_;
    std::thread thread_; // last: starts after every member above exists
};

} // namespace hdmc::view
