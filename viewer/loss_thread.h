// hdmc-view: the thread that measures a simulated loss over the whole sequence.
//
// Given a stream and a LossSettings, it creates its own streaming decoder with
// hdmc_decoder_create_with_options (the lost frames marked lost, the chosen concealment), decodes
// every frame in display order and measures each against the original, so the RMS plot and the
// per-frame status strip show how far the damage travels. The decoder thread does the same for
// the frames on screen (and the heat map); this one never holds up playback. A new request
// cancels the running one at its next frame; partial results are published as it goes.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>

#include "app_state.h"

namespace hdmc::view {

// Creates a decoder over stream's bytes that treats loss.frames as lost (concealment NONE and
// no lost frames when !loss.active(), which is hdmc_decoder_create).
hdmc_result create_loss_decoder(hdmc_decoder** decoder, const EncodedStream& stream,
                                const LossSettings& loss);
// The same over other bytes (the NORMAL stream beside it: a lost frame loses both packets).
hdmc_result create_loss_decoder(hdmc_decoder** decoder, const std::vector<unsigned char>& bytes,
                                const LossSettings& loss);

class LossThread {
  public:
    LossThread();
    ~LossThread();
    LossThread(const LossThread&) = delete;
    LossThread& operator=(const LossThread&) = delete;

    // Measures stream under loss from now on (cancelling any earlier request); nothing when
    // stream is null or loss is not active.
    void analyse(std::shared_ptr<const EncodedStream> stream,
                 std::shared_ptr<const Sequence> original, const LossSettings& loss);
    // Moves the newest snapshot published since the last poll into out; false when none.
    bool poll(std::shared_ptr<const LossAnalysis>& out);
    JobStatus status() const;

  private:
    struct Job {
        uint64_t id = 0;
        std::shared_ptr<const EncodedStream> stream;
        std::shared_ptr<const Sequence> original;
        LossSettings loss;
    };
    void run();
    void run_job(const Job& job);
    bool current(uint64_t id) const; // takes mutex_

    mutable std::mutex mutex_;
    std::condition_variable wake_;
    bool stop_ = false;
    uint64_t next_id_ = 1, latest_id_ = 0;
    bool pending_ = false;
    Job job_;
    std::shared_ptr<const LossAnalysis> published_;
    JobStatus status_;
    std::thread thread_; // last: starts after every member above exists
};

} // namespace hdmc::view
