// SHA-256 (FIPS 180-4), for the conformance suite's digests of decoded frames and triangles.
// Small and dependency-free on purpose: a second implementation of the format checks its
// output against these digests, so how they are computed must be plain to read.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace hdmc::cli {

class Sha256 {
  public:
    Sha256();
    void update(const void* data, size_t size);
    // Pads, returns the 32-byte digest, and leaves the object to be reused only after reset().
    void finish(uint8_t digest[32]);
    std::string hex(); // finish(), as 64 lower-case hex digits
    void reset();

  private:
    void block(const uint8_t* p);
    uint32_t h_[8];
    uint8_t buffer_[64];
    size_t buffered_ = 0;
    uint64_t length_ = 0; // bytes hashed so far
};

std::string sha256_hex(const void* data, size_t size);

} // namespace hdmc::cli
