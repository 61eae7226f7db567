// Every bitstream constant of the HDMC format, in one place. These values are written into
// streams: never renumber or reuse them; add new ones at the end with a new format version.
// docs/FORMAT.md is the normative description; keep it in step with this file.
#pragma once

#include <cstdint>

namespace hdmc::format {

constexpr uint8_t kMagic[4] = {'H', 'D', 'M', 'C'};
constexpr uint8_t kVersion1 = 1;
constexpr uint8_t kVersion2 = 2; // adds mode 1 (best); paper-mode streams are still written as 1
constexpr uint8_t kVersion3 = 3; // best mode: traversal connectivity, context coding
// Paper mode (mode 0) predicts in the DCT coefficient domain: the reference chain is exact
// binary64 arithmetic, identical in every conforming decoder, and the inverse DCT only maps each
// frame to its output (FORMAT.md 5.5). Versions 1-3 keep predicting from IDCT outputs, whose
// rounding differs between IDCT implementations and can grow without bound down the chain.
constexpr uint8_t kVersion4 = 4;

// Stream header: fixed size, little-endian, CRC-32 over the bytes before the CRC.
constexpr uint32_t kHeaderBytes = 40;

// Header flag bits (byte 7).
constexpr uint8_t kFlagFirstOrderPredictor = 1u << 0;
constexpr uint8_t kFlagKFromValues = 1u << 1;
constexpr uint8_t kFlagBipredDistance = 1u << 2;
constexpr uint8_t kFlagSeparateRemainderModel = 1u << 3;
constexpr uint8_t kFlagsKnown = 0x0f;            // versions 1 and 2
constexpr uint8_t kFlagContextCoding = 1u << 4;  // version 3, best mode
constexpr uint8_t kFlagParallelograms = 1u << 5; // version 3, best mode
constexpr uint8_t kFlagsKnownV3 = 0x3f;

// Values of hdmc_mode, hdmc_structure and hdmc_frame_type (mirrored in hdmc.h).
constexpr uint8_t kModePaper = 0;
constexpr uint8_t kModeBest = 1; // version 2 and later only
constexpr uint8_t kStructureIpp = 0, kStructureIbp = 1, kStructureLtr = 2, kStructureHmocc = 3;
constexpr uint8_t kStructureBase = 4;
constexpr uint8_t kFrameI = 0, kFrameP = 1, kFrameB = 2, kFrameLtr = 3, kFrameStr = 4;

// Connectivity block, byte 0: how the triangles are coded.
constexpr uint8_t kConnectivityDelta = 0;     // index deltas, Exp-Golomb, range coded
constexpr uint8_t kConnectivityRaw = 1;       // little-endian u32 indices
constexpr uint8_t kConnectivityTraversal = 2; // version 3: triangle traversal (FORMAT.md 4.2)
// Traversal: neighbours remembered per vertex for the candidate list of a known vertex.
constexpr uint32_t kTraversalRecent = 8;

// Context coding (version 3): unary positions with their own model per context (later positions
// share the last one), and the ones after which the rest of a magnitude is Exp-Golomb coded.
constexpr uint32_t kContextPositions = 8;
constexpr uint32_t kContextEscape = 24;
constexpr uint32_t kContextSpatialClasses = 7, kContextAxisClasses = 4;
constexpr uint32_t kSignContexts = 5 * 3 * 3; // neighbour sum x previous axis x magnitude

// Frame payload, byte 0.
constexpr uint8_t kPayloadNonzero = 1u << 0; // the paper's first bit: some index is non-zero
constexpr uint8_t kPayloadRaw = 1u << 1;     // indices stored as zigzag varints (see FORMAT.md)
constexpr unsigned kPayloadKShift = 2;       // I frames: Golomb-Rice k in bits 2..7
// Context coding (version 3) has no k: bits 2..7 hold the frame's step code c instead, the
// frame quantizing with step * 2^(c/4) (exactly: step * kStepScale[c % 4] * 2^(c / 4)).
constexpr unsigned kPayloadStepShift = 2;
constexpr uint32_t kMaxStepCode = 63;
constexpr double kStepScale[4] = {1.0, 1.189207115002721, 1.4142135623730951, 1.681792830507429};

// Golomb-Rice binarisation.
constexpr uint32_t kMaxGolombK = 62;
// A quotient of kUnaryEscape or more is sent as kUnaryEscape ones followed by the excess in
// Exp-Golomb order 0; this bounds the symbols per index for absurd inputs only.
constexpr uint32_t kUnaryEscape = 64;

// Adaptive frequency model (paper section 2.4).
constexpr uint32_t kSymbol0 = 0, kSymbol1 = 1, kSymbolEof = 2;
constexpr uint32_t kRescaleLimit = 0xffff; // a count reaching 2^16-1 halves the 0/1 counts

} // namespace hdmc::format
