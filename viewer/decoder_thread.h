// hdmc-view: the thread that decodes frames from the HDMC stream as playback advances.
//
// It holds one streaming decoder (hdmc_decoder: O(V) state) over the stream being played. The
// main loop asks for the frame it wants to show next; while it is otherwise idle the thread
// decodes a few frames ahead, so steady playback finds each frame ready and a seek costs one
// reference chain (the decoder starts from the nearest I/LTR frame it still holds). With a
// simulated loss the same decoder conceals the lost frames, so the heat map shows the damage.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include "app_state.h"

namespace hdmc::view {

class DecoderThread {
  public:
    DecoderThread();
    ~DecoderThread();
    DecoderThread(const DecoderThread&) = delete;
    DecoderThread& operator=(const DecoderThread&) = delete;

    // Plays stream from now on; original (may be null) gives the per-vertex error. The decoder
    // is created with hdmc_decoder_create_with_options, loss.frames marked lost (the stream's
    // bytes are used as they are); frames carry loss.id and their hdmc_frame_status.
    void set_stream(std::shared_ptr<const EncodedStream> stream,
                    std::shared_ptr<const Sequence> original, const LossSettings& loss = {});
    // Wants frame; then the `ahead` frames after it (wrapping past the end when wrap).
    void request(uint32_t frame, uint32_t ahead, bool wrap);
    // Copies frame of the current stream into out if it has been decoded; never blocks.
    bool take(uint32_t frame, DecodedFrame& out);
    // As take, but waits up to timeout_seconds for it (headless mode).
    bool wait(uint32_t frame, DecodedFrame& out, double timeout_seconds);

  private:
    void run();
    bool next_wanted(uint32_t& frame) const; // under mutex_
    bool wanted(uint32_t frame) const;       // under mutex_

    std::mutex mutex_;
    std::condition_variable wake_, done_;
    bool stop_ = false;
    std::shared_ptr<const EncodedStream> stream_;
    std::shared_ptr<const Sequence> original_;
    LossSettings loss_;
    uint32_t target_ = 0, ahead_ = 0;
    bool wrap_ = false;
    std::map<uint32_t, DecodedFrame> cache_; // frames of stream_ decoded and still wanted
    std::thread thread_;                     // last: starts after every member above exists
};

} // namespace hdmc::view
