// hdmc-view: decoding frames while playing (see decoder_thread.h).

#include "decoder_thread.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "input.h" // normal_angles
#include "loss_thread.h"

namespace hdmc::view {

DecoderThread::DecoderThread() : thread_([this] { run(); }) {}

DecoderThread::~DecoderThread() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stop_ = true;
    }
    wake_.notify_all();
    thread_.join();
}

void DecoderThread::set_stream(std::shared_ptr<const EncodedStream> stream,
                               std::shared_ptr<const Sequence> original, const LossSettings& loss) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stream_ = std::move(stream);
        original_ = std::move(original);
        loss_ = loss;
        cache_.clear();
    }
    wake_.notify_all();
}

void DecoderThread::request(uint32_t frame, uint32_t ahead, bool wrap) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        if (frame == target_ && ahead == ahead_ && wrap == wrap_) return;
        target_ = frame;
        ahead_ = ahead;
        wrap_ = wrap;
        for (auto it = cache_.begin(); it != cache_.end();)
            it = wanted(it->first) ? std::next(it) : cache_.erase(it);
    }
    wake_.notify_all();
}

bool DecoderThread::take(uint32_t frame, DecodedFrame& out) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = cache_.find(frame);
    if (it == cache_.end()) return false;
    out = it->second;
    return true;
}

bool DecoderThread::wait(uint32_t frame, DecodedFrame& out, double timeout_seconds) {
    std::unique_lock<std::mutex> lock(mutex_);
    bool found = done_.wait_for(lock, std::chrono::duration<double>(timeout_seconds),
                                [&] { return cache_.count(frame) != 0; });
    if (found) out = cache_[frame];
    return found;
}

bool DecoderThread::wanted(uint32_t frame) const {
    if (!stream_) return false;
    const uint32_t count = stream_->info.frame_count;
    uint32_t distance =
        frame >= target_ ? frame - target_ : (wrap_ ? frame + count - target_ : UINT32_MAX);
    return distance <= ahead_;
}

bool DecoderThread::next_wanted(uint32_t& frame) const {
    if (!stream_) return false;
    const uint32_t count = stream_->info.frame_count;
    for (uint32_t k = 0; k <= ahead_ && k < count; ++k) {
        uint32_t f = target_ + k;
        if (f >= count) {
            if (!wrap_) break;
            f -= count;
        }
        if (!cache_.count(f)) {
            frame = f;
            return true;
        }
    }
    return false;
}

void DecoderThread::run() {
    std::shared_ptr<const EncodedStream> stream; // keeps the bytes under decoder alive
    std::shared_ptr<const Sequence> original;
    LossSettings loss;
    hdmc_decoder* decoder = nullptr;
    hdmc_decoder* normal_decoder = nullptr; // over stream->normal_bytes, when it has them
    int create_result = HDMC_OK;
    uint32_t previous = UINT32_MAX; // the frame decoded last by this decoder

    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
        uint32_t frame = 0;
        wake_.wait(lock, [&] { return stop_ || next_wanted(frame); });
        if (stop_) break;
        if (stream != stream_ || loss.id != loss_.id) {
            stream = stream_;
            original = original_;
            loss = loss_;
            lock.unlock();
            hdmc_decoder_destroy(decoder);
            hdmc_decoder_destroy(normal_decoder);
            decoder = normal_decoder = nullptr;
            previous = UINT32_MAX;
            create_result = create_loss_decoder(&decoder, *stream, loss);
            if (create_result == HDMC_OK && !stream->normal_bytes.empty())
                create_result = create_loss_decoder(&normal_decoder, stream->normal_bytes, loss);
            lock.lock();
            continue; // the wanted frames may have changed meanwhile
        }
        lock.unlock();

        DecodedFrame out;
        out.generation = stream->generation;
        out.loss_id = loss.id;
        out.frame = frame;
        const size_t v = stream->info.vertex_count;
        out.positions.resize(v * 3);
        out.vertex_error.assign(v, 0.0f);
        if (create_result != HDMC_OK) {
            out.result = create_result;
        } else {
            auto start = std::chrono::steady_clock::now();
            out.sequential = previous != UINT32_MAX && frame == previous + 1;
            out.result = hdmc_decoder_decode_frame(decoder, frame, out.positions.data(),
                                                   out.positions.size());
            previous = frame;
            out.decode_ms =
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                    .count();
            if (out.result == HDMC_OK) {
                for (size_t k = 0; k < stream->offset.size() && k < out.positions.size(); ++k)
                    out.positions[k] += stream->offset[k];
                hdmc_decoder_frame_info(decoder, frame, &out.info);
                hdmc_decoder_frame_status(decoder, frame, &out.status);
            }
        }
        if (out.result == HDMC_OK && original && stream->measured && original->vertex_count == v &&
            frame < original->frame_count) {
            const float* a = original->frame(frame);
            double sum = 0, worst = 0;
            for (size_t i = 0; i < v; ++i) {
                double dx = a[i * 3] - out.positions[i * 3];
                double dy = a[i * 3 + 1] - out.positions[i * 3 + 1];
                double dz = a[i * 3 + 2] - out.positions[i * 3 + 2];
                double e2 = dx * dx + dy * dy + dz * dz;
                sum += e2;
                worst = std::max(worst, e2);
                out.vertex_error[i] = float(std::sqrt(e2));
            }
            out.rms = std::sqrt(sum / double(v));
            out.max_error = std::sqrt(worst);
        }
        if (out.result == HDMC_OK && normal_decoder && stream->normal_measured && original &&
            original->normals.size() == original->positions.size() && original->vertex_count == v &&
            frame < original->frame_count) {
            // The normals of the same frame, against the sequence's (the heat map's second kind).
            std::vector<float> normals(v * 3);
            out.result =
                hdmc_decoder_decode_frame(normal_decoder, frame, normals.data(), normals.size());
            if (out.result == HDMC_OK) {
                out.normal_error.resize(v);
                double sum = 0, worst = 0;
                size_t count =
                    normal_angles(original->normals.data() + size_t(frame) * v * 3, normals.data(),
                                  v, out.normal_error.data(), sum, worst);
                out.normal_mean_degrees = count ? sum / double(count) : 0;
                out.normal_max_degrees = worst;
            }
        }

        lock.lock();
        if (stream == stream_ && loss.id == loss_.id && wanted(frame))
            cache_[frame] = std::move(out);
        done_.notify_all();
    }
    lock.unlock();
    hdmc_decoder_destroy(decoder);
    hdmc_decoder_destroy(normal_decoder);
}

} // namespace hdmc::view
