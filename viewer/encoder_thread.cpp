// hdmc-view: background loading and re-encoding (see encoder_thread.h).

#include "encoder_thread.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

#include "input.h" // measure_normals

namespace hdmc::view {

namespace {

std::atomic<uint64_t> g_generation{0};

double seconds_now() {
    using namespace std::chrono;
    return duration<double>(steady_clock::now().time_since_epoch()).count();
}

// The sequence's normals as a NORMAL stream beside out (already encoded): the options of its
// positions at the normal step, as `hdmc encode` codes NORMAL targets with the
// structure of their POSITION stream. Measured against the normals coded.
bool encode_normals(const Sequence& seq, double step, EncodedStream& out, hdmc_progress_fn progress,
                    void* progress_user, std::string& error) {
    const size_t v = seq.vertex_count, f = seq.frame_count, t = seq.indices.size() / 3;
    hdmc_encode_options o = out.options;
    o.step = step;
    o.progress = progress; // a newer job stops this one here too
    o.progress_user = progress_user;
    std::vector<unsigned char> buffer;
    std::unique_ptr<float[]> reconstruction;
    try {
        buffer.resize(hdmc_encode_bound(v, f, t));
        reconstruction.reset(new float[seq.normals.size()]);
    } catch (const std::bad_alloc&) {
        error = "not enough memory to encode the normals";
        return false;
    }
    size_t written = 0;
    hdmc_result r = hdmc_encode(buffer.data(), buffer.size(), &written, seq.normals.data(), v, f,
                                seq.indices.data(), t, &o, reconstruction.get(), nullptr);
    if (r == HDMC_OK) {
        buffer.resize(written);
        r = hdmc_read_info(&out.normal_info, buffer.data(), buffer.size());
    }
    if (r != HDMC_OK) {
        error = std::string("encoding the normals failed: ") + hdmc_result_message(r);
        return false;
    }
    out.normal_bytes = std::move(buffer);
    measure_normals(out, seq.normals.data(), reconstruction.get(), v, f);
    return true;
}

} // namespace

uint64_t next_stream_generation() {
    return ++g_generation;
}

std::shared_ptr<EncodedStream> encode_sequence(const Sequence& seq,
                                               const hdmc_encode_options& options_in,
                                               hdmc_progress_fn progress, void* progress_user,
                                               std::string& error, double normal_step) {
    const double start = seconds_now();
    const size_t v = seq.vertex_count, f = seq.frame_count, t = seq.indices.size() / 3;
    auto out = std::make_shared<EncodedStream>();
    out->options = options_in;
    out->options.progress = progress;
    out->options.progress_user = progress_user;

    // The encoder's closed-loop reconstruction is exactly what the decoder will output; it gives
    // the per-frame RMS plot and the sequence metrics without decoding the stream up front, and
    // is dropped when this function returns (playback decodes frame by frame). Both buffers are
    // left uninitialised: zero-filling tens of megabytes is a visible part of a re-encode.
    std::unique_ptr<float[]> reconstruction;
    std::unique_ptr<unsigned char[]> buffer;
    const size_t bound = hdmc_encode_bound(v, f, t);
    try {
        buffer.reset(new unsigned char[bound]);
        reconstruction.reset(new float[seq.positions.size()]);
        out->frames.resize(f);
    } catch (const std::bad_alloc&) {
        error = "not enough memory to encode this sequence";
        return nullptr;
    }
    size_t written = 0;
    hdmc_result r =
        hdmc_encode(buffer.get(), bound, &written, seq.positions.data(), v, f, seq.indices.data(),
                    t, &out->options, reconstruction.get(), out->frames.data());
    out->options.progress = nullptr;
    out->options.progress_user = nullptr;
    if (r != HDMC_OK) {
        error = std::string("encoding failed: ") + hdmc_result_message(r);
        return nullptr;
    }
    out->bytes.assign(buffer.get(), buffer.get() + written);
    buffer.reset();
    r = hdmc_read_info(&out->info, out->bytes.data(), out->bytes.size());
    if (r != HDMC_OK) {
        error = std::string("the new stream does not read back: ") + hdmc_result_message(r);
        return nullptr;
    }

    // The sequence metrics on the second core while this one does the per-frame ones.
    std::thread sequence_metrics([&] {
        hdmc_measure_error(&out->metrics, seq.positions.data(), reconstruction.get(), v, f);
    });
    out->frame_bits.resize(f);
    out->frame_rms.resize(f);
    out->frame_max_error.resize(f);
    for (size_t i = 0; i < f; ++i) {
        out->frame_bits[i] = float(out->frames[i].payload_bytes) * 8.0f;
        const float* a = seq.frame(i);
        const float* b = reconstruction.get() + i * v * 3;
        double sum = 0, worst = 0;
        for (size_t k = 0; k < v * 3; k += 3) {
            double dx = a[k] - b[k], dy = a[k + 1] - b[k + 1], dz = a[k + 2] - b[k + 2];
            double e2 = dx * dx + dy * dy + dz * dz;
            sum += e2;
            if (e2 > worst) worst = e2;
        }
        out->frame_rms[i] = float(std::sqrt(sum / double(v)));
        out->frame_max_error[i] = float(std::sqrt(worst));
    }
    sequence_metrics.join();
    if (!seq.normals.empty() &&
        !encode_normals(seq, normal_step > 0 ? normal_step : seq.normal_step, *out, progress,
                        progress_user, error))
        return nullptr;
    out->encode_seconds = seconds_now() - start;
    out->generation = next_stream_generation();
    return out;
}

EncoderThread::EncoderThread() : thread_([this] { run(); }) {}

EncoderThread::~EncoderThread() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stop_ = true;
        latest_id_ = UINT64_MAX; // cancels the running encode at its next frame
        pending_.clear();
    }
    wake_.notify_all();
    thread_.join();
}

void EncoderThread::submit(Job job) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        job.id = next_id_++;
        latest_id_ = job.id;
        pending_.clear();
        pending_.push_back(std::move(job));
        status_.busy = true;
    }
    wake_.notify_all();
}

void EncoderThread::load(const std::string& source, const std::string& original) {
    Job job;
    job.is_load = true;
    job.source = source;
    job.original = original;
    submit(std::move(job));
}

void EncoderThread::cancel() {
    std::lock_guard<std::mutex> lock(mutex_);
    latest_id_ = next_id_++; // newer than the running job: its progress callback says stop
    pending_.clear();
    if (running_id_ == 0) status_ = JobStatus{};
}

void EncoderThread::encode(std::shared_ptr<const Sequence> sequence,
                           const hdmc_encode_options& options, double normal_step) {
    Job job;
    job.sequence = std::move(sequence);
    job.options = options;
    job.normal_step = normal_step;
    submit(std::move(job));
}

bool EncoderThread::poll(JobResult& out) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (results_.empty()) return false;
    out = std::move(results_.front());
    results_.pop_front();
    return true;
}

JobStatus EncoderThread::status() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return status_;
}

int EncoderThread::progress(void* self_ptr, size_t done, size_t total) {
    auto* self = static_cast<EncoderThread*>(self_ptr);
    std::lock_guard<std::mutex> lock(self->mutex_);
    self->status_.done = done;
    self->status_.total = total;
    return self->running_id_ == self->latest_id_; // 0 (stop) once a newer job exists
}

void EncoderThread::run() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
        wake_.wait(lock, [this] { return stop_ || !pending_.empty(); });
        if (stop_) return;
        Job job = std::move(pending_.front());
        pending_.pop_front();
        running_id_ = job.id;
        status_.busy = true;
        status_.label = job.is_load ? "loading" : "encoding";
        status_.done = 0;
        status_.total = 0;
        lock.unlock();
        run_job(job);
        lock.lock();
        running_id_ = 0;
        if (pending_.empty()) status_ = JobStatus{};
    }
}

void EncoderThread::run_job(const Job& job) {
    JobResult result;
    if (job.is_load) {
        try {
            auto seq = load_input(job.source, job.original,
                                  [this](const char* label, size_t done, size_t total) {
                                      std::lock_guard<std::mutex> lock(mutex_);
                                      status_.label = label;
                                      status_.done = done;
                                      status_.total = total;
                                      return true;
                                  });
            result.kind = JobResult::Loaded;
            result.sequence = std::move(seq);
        } catch (const std::exception& e) {
            result.kind = JobResult::Failed;
            result.error = e.what();
        }
    } else {
        std::string error;
        auto stream = encode_sequence(*job.sequence, job.options, &EncoderThread::progress, this,
                                      error, job.normal_step);
        if (stream) {
            result.kind = JobResult::Encoded;
            result.stream = std::move(stream);
        } else {
            result.kind = JobResult::Failed;
            result.error = error;
        }
    }
    std::lock_guard<std::mutex> lock(mutex_);
    // A cancelled or superseded job reports nothing: its successor's result is what counts.
    if (job.id == latest_id_) results_.push_back(std::move(result));
}

} // namespace hdmc::view
