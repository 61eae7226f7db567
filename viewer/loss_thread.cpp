// hdmc-view: measuring a simulated loss in the background (see loss_thread.h).

#include "loss_thread.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace hdmc::view {

hdmc_result create_loss_decoder(hdmc_decoder** decoder, const EncodedStream& stream,
                                const LossSettings& loss) {
    return create_loss_decoder(decoder, stream.bytes, loss);
}

hdmc_result create_loss_decoder(hdmc_decoder** decoder, const std::vector<unsigned char>& bytes,
                                const LossSettings& loss) {
    hdmc_decoder_options options;
    hdmc_decoder_options_default(&options);
    if (loss.active()) {
        options.concealment = loss.concealment;
        options.lost_frames = loss.frames.data();
        options.lost_frame_count = loss.frames.size();
    }
    return hdmc_decoder_create_with_options(decoder, bytes.data(), bytes.size(), &options);
}

LossThread::LossThread() : thread_([this] { run(); }) {}

LossThread::~LossThread() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stop_ = true;
        latest_id_ = UINT64_MAX; // the running job stops at its next frame
    }
    wake_.notify_all();
    thread_.join();
}

void LossThread::analyse(std::shared_ptr<const EncodedStream> stream,
                         std::shared_ptr<const Sequence> original, const LossSettings& loss) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        latest_id_ = next_id_++;
        published_.reset();
        if (!stream || !loss.active()) {
            pending_ = false;
            job_ = Job{};
        } else {
            job_.id = latest_id_;
            job_.stream = std::move(stream);
            job_.original = std::move(original);
            job_.loss = loss;
            pending_ = true;
            status_.busy = true;
            status_.label = "measuring loss";
            status_.done = 0;
            status_.total = job_.stream->info.frame_count;
        }
        if (!pending_) status_ = JobStatus{};
    }
    wake_.notify_all();
}

bool LossThread::poll(std::shared_ptr<const LossAnalysis>& out) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!published_) return false;
    out = std::move(published_);
    published_.reset();
    return true;
}

JobStatus LossThread::status() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return status_;
}

bool LossThread::current(uint64_t id) const {
    std::lock_guard<std::mutex> lock(mutex_);
    return id == latest_id_;
}

void LossThread::run() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
        wake_.wait(lock, [this] { return stop_ || pending_; });
        if (stop_) return;
        Job job = std::move(job_);
        job_ = Job{};
        pending_ = false;
        lock.unlock();
        run_job(job);
        lock.lock();
        if (job.id == latest_id_ && !pending_) status_ = JobStatus{};
    }
}

void LossThread::run_job(const Job& job) {
    const EncodedStream& stream = *job.stream;
    const uint32_t count = stream.info.frame_count;
    const size_t v = stream.info.vertex_count;
    LossAnalysis a;
    a.generation = stream.generation;
    a.loss_id = job.loss.id;
    a.status.assign(count, HDMC_FRAME_EXACT);
    a.frame_rms.assign(count, 0.0f);
    a.frame_max_error.assign(count, 0.0f);

    auto publish = [&](bool complete) {
        a.concealed = a.drifted = 0;
        for (uint8_t s : a.status) {
            a.concealed += s == HDMC_FRAME_CONCEALED;
            a.drifted += s == HDMC_FRAME_DRIFTED;
        }
        auto snapshot = std::make_shared<LossAnalysis>(a);
        snapshot->complete = complete;
        std::lock_guard<std::mutex> lock(mutex_);
        if (job.id != latest_id_) return false;
        published_ = std::move(snapshot);
        status_.done = a.decoded;
        return true;
    };

    hdmc_decoder* decoder = nullptr;
    a.result = create_loss_decoder(&decoder, stream, job.loss);
    if (a.result != HDMC_OK) {
        publish(true);
        return;
    }
    hdmc_decoder_damage(decoder, &a.damage);
    for (uint32_t f = 0; f < count; ++f) { // the status the framing predicts, shown at once
        hdmc_frame_status s = HDMC_FRAME_EXACT;
        hdmc_decoder_frame_status(decoder, f, &s);
        a.status[f] = uint8_t(s);
    }
    if (!publish(false)) {
        hdmc_decoder_destroy(decoder);
        return;
    }

    const Sequence* original = job.original.get();
    const bool measure = original && stream.measured && original->vertex_count == v &&
                         original->frame_count == count;
    std::vector<float> positions(v * 3);
    double sum_squares = 0;
    auto last_publish = std::chrono::steady_clock::now();
    for (uint32_t f = 0; f < count; ++f) {
        if (!current(job.id)) { // superseded: drop it
            hdmc_decoder_destroy(decoder);
            return;
        }
        int r = hdmc_decoder_decode_frame(decoder, f, positions.data(), positions.size());
        for (size_t k = 0; r == HDMC_OK && k < stream.offset.size() && k < positions.size(); ++k)
            positions[k] += stream.offset[k];
        hdmc_frame_status s = r == HDMC_OK ? HDMC_FRAME_EXACT : HDMC_FRAME_CONCEALED;
        if (r == HDMC_OK) hdmc_decoder_frame_status(decoder, f, &s);
        a.status[f] = uint8_t(s);
        if (measure && r == HDMC_OK) {
            const float* o = original->frame(f);
            double sum = 0, worst = 0;
            for (size_t k = 0; k < v * 3; k += 3) {
                double dx = o[k] - positions[k], dy = o[k + 1] - positions[k + 1],
                       dz = o[k + 2] - positions[k + 2];
                double e2 = dx * dx + dy * dy + dz * dz;
                sum += e2;
                worst = std::max(worst, e2);
            }
            a.frame_rms[f] = float(std::sqrt(sum / double(v)));
            a.frame_max_error[f] = float(std::sqrt(worst));
            a.max_error = std::max(a.max_error, std::sqrt(worst));
            sum_squares += sum / double(v);
        }
        a.decoded = f + 1;
        a.rms = std::sqrt(sum_squares / double(a.decoded));
        auto now = std::chrono::steady_clock::now();
        if (f + 1 < count && now - last_publish > std::chrono::milliseconds(50)) {
            if (!publish(false)) break;
            last_publish = now;
        }
    }
    hdmc_decoder_destroy(decoder);
    if (a.decoded == count) publish(true);
}

} // namespace hdmc::view
