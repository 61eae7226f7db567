/*
 * libhdmc - hybrid compression of dynamic 3D meshes
 * Copyright (c) 2026 the hdmc authors. MIT License: see LICENSE at the root of the project.
 *
 * Implements the codec of C.-H. Kwak and I. V. Bajic, "Hybrid compression of dynamic 3D mesh
 * data" (HDMC): temporal prediction (IPP, IBP, LTR/STR), axis reordering, an orthonormal 1D DCT
 * over the whole residual vector, an unrestricted midtread quantizer, and adaptive Golomb-Rice
 * binarisation followed by an adaptive range coder over {0, 1, EOF}.
 *
 * A dynamic mesh is F frames of V vertex positions sharing one triangle connectivity.
 * Positions are frame-major: positions[(frame * V + vertex) * 3 + axis].
 *
 * Conventions (after meshoptimizer): C linkage; the caller owns every buffer; destination
 * first, then its size, then inputs. Functions that take untrusted bytes (every decoder entry
 * point) are safe on hostile input: they never read or write out of bounds and return a
 * distinct negative hdmc_result on bad data. Misuse by the caller (null pointers where a
 * buffer is required, impossible counts) is caught by assert.
 *
 * The bitstream is specified in docs/FORMAT.md.
 */
#ifndef HDMC_H
#define HDMC_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Newest bitstream version this library writes and reads. Paper-mode streams are written as
 * version 4 (prediction in the DCT domain: decoders agree to a stated tolerance, docs/FORMAT.md
 * 5.5), or version 1 on request (hdmc_encode_options.paper_version); best-mode streams as
 * version 3 (or 2). Versions 1 to 4 are read. */
#define HDMC_FORMAT_VERSION 4

/* ------------------------------------------------------------------------------------------ */
/* Results                                                                                    */

/* Every function that can fail returns one of these; data problems are negative and distinct. */
typedef enum hdmc_result {
    HDMC_OK = 0,
    HDMC_ERROR_INVALID_ARGUMENT = -1,    /* options or counts out of their documented range */
    HDMC_ERROR_BUFFER_TOO_SMALL = -2,    /* destination cannot hold the result */
    HDMC_ERROR_OUT_OF_MEMORY = -3,       /* an internal allocation failed */
    HDMC_ERROR_BAD_MAGIC = -4,           /* input does not start with the HDMC magic */
    HDMC_ERROR_UNSUPPORTED_VERSION = -5, /* stream version newer than this library */
    HDMC_ERROR_TRUNCATED = -6,           /* input ends inside a header, block or packet */
    HDMC_ERROR_CORRUPT = -7,             /* a field holds an impossible value */
    HDMC_ERROR_CHECKSUM = -8,            /* a header, block or packet fails its CRC-32 */
    HDMC_ERROR_TRAILING_DATA = -9,       /* bytes follow the last packet */
    HDMC_ERROR_LIMIT = -10,              /* counts exceed the format limits (see HDMC_MAX_*) */
    HDMC_ERROR_FRAME_RANGE = -11,        /* a frame index is not in [0, frame_count) */
    HDMC_ERROR_MISSING_REFERENCE = -12,  /* a packet refers to a frame that cannot be decoded */
    HDMC_ERROR_MEMORY_LIMIT = -13        /* decoding would need more memory than the caller's
                                            hdmc_decoder_options.max_memory allows */
} hdmc_result;

/* Returns a static one-line English description of a hdmc_result (never NULL). */
const char* hdmc_result_message(int result);

/* Format limits; streams beyond them are rejected with HDMC_ERROR_LIMIT. */
#define HDMC_MAX_VERTICES (1u << 24)
#define HDMC_MAX_FRAMES (1u << 24)
#define HDMC_MAX_TRIANGLES (1u << 26)

/* ------------------------------------------------------------------------------------------ */
/* Options                                                                                    */

/* Prediction structure (paper section 2.5). Values are written into the stream: never renumber. */
typedef enum hdmc_structure {
    HDMC_STRUCTURE_IPP = 0, /* I, then P frames predicted from the previous reconstruction */
    HDMC_STRUCTURE_IBP = 1, /* I/P anchors with b_frames B frames between them */
    HDMC_STRUCTURE_LTR =
        2, /* LTR frames every ltr_period frames from the previous LTR, STR between */
    HDMC_STRUCTURE_HMOCC =
        3,                  /* the MoCap codec: all LTR, entropy statistics carried across frames */
    HDMC_STRUCTURE_BASE = 4 /* every frame after the first is a P frame predicted from frame 0
                               (blend shapes: each target is a variation of the base) */
} hdmc_structure;

/* Coding mode. Values are written into the stream: never renumber. */
typedef enum hdmc_mode {
    HDMC_MODE_PAPER = 0, /* exactly the paper's tools */
    HDMC_MODE_BEST = 1   /* temporal prediction as paper mode, then connectivity-guided neighbour
                            prediction in BFS order instead of the DCT, plus the tools of
                            hdmc_best_tool (format version 3; needs triangle_count >= 1, else
                            HDMC_ERROR_INVALID_ARGUMENT) */
} hdmc_mode;

/* Best-mode tools, as bits of hdmc_encode_options.best_tools; each can be switched off to
 * measure what it contributes. Paper mode ignores them. */
typedef enum hdmc_best_tool {
    HDMC_TOOL_TRAVERSAL_CONNECTIVITY = 1u << 0, /* triangles coded by a mesh traversal; the
                                                   decoder may return them reordered and rotated
                                                   (orientation kept) */
    HDMC_TOOL_CONTEXTS = 1u << 1,               /* context-adaptive coding of the residual */
    HDMC_TOOL_PARALLELOGRAMS = 1u << 2,         /* spatial prediction blends the neighbour mean
                                                   with parallelograms (large motion) */
    HDMC_BEST_TOOLS_ALL = 0x7
} hdmc_best_tool;

/* Temporal predictor of P/STR frames. */
typedef enum hdmc_predictor {
    HDMC_PREDICTOR_ZERO_ORDER = 0, /* prediction = reconstruction of the reference (the paper) */
    HDMC_PREDICTOR_FIRST_ORDER = 1 /* 2*ref - ref's own reference, when both exist */
} hdmc_predictor;

/* What avg() in eq. (2) averages. */
typedef enum hdmc_k_source {
    HDMC_K_FROM_INDICES = 0, /* mean |q| of the reference: a divisor in index units */
    HDMC_K_FROM_VALUES = 1   /* mean |q|*step of the reference: eq. (2) read literally (default) */
} hdmc_k_source;

/* How a B frame combines its two references. */
typedef enum hdmc_bipred {
    HDMC_BIPRED_AVERAGE = 0, /* (past + future) / 2 */
    HDMC_BIPRED_DISTANCE = 1 /* linear interpolation weighted by temporal distance */
} hdmc_bipred;

/* Called by long operations; done counts frames coded so far. Return non-zero to keep going. */
typedef int (*hdmc_progress_fn)(void* user, size_t done, size_t total);

typedef struct hdmc_encode_options {
    double step;                  /* quantizer step size (Delta), > 0, in position units */
    hdmc_structure structure;     /* prediction structure */
    hdmc_mode mode;               /* coding mode */
    uint32_t b_frames;            /* IBP: consecutive B frames between anchors, >= 1 */
    uint32_t ltr_period;          /* LTR: distance between LTR frames, >= 1 (1 = all LTR) */
    hdmc_predictor predictor;     /* P/STR predictor */
    hdmc_k_source k_source;       /* eq. (2) reading */
    hdmc_bipred bipred;           /* B-frame combination */
    int separate_remainder_model; /* non-zero: Golomb remainder bits get their own 0/1 model */
    uint32_t best_tools;          /* best mode: hdmc_best_tool bits (default HDMC_BEST_TOOLS_ALL) */
    uint32_t b_step_code;         /* best mode with HDMC_TOOL_CONTEXTS: B frames quantize with
                                     step * 2^(b_step_code / 4), <= 63; ignored otherwise */
    double deadzone;              /* best mode: rounding offset of the quantizer, in [0, 0.5]:
                                     |x| / step - deadzone rounds to nearest (0 = plain
                                     rounding); encoder only, the stream does not record it */
    uint32_t paper_version;       /* paper mode: format version to write, 0 (default) = 4 (DCT-
                                     domain prediction), or 1 (the paper's loop, byte for byte as
                                     before; decoders may drift apart on it); ignored in best mode */
    hdmc_progress_fn progress;    /* optional, may be NULL */
    void* progress_user;          /* passed to progress */
} hdmc_encode_options;

/* Returns the lower-case name of a structure ("ipp", "ibp", "ltr", "hmocc", "base"), or "?". */
const char* hdmc_structure_name(hdmc_structure structure);

/* Fills options with the defaults: step 0.001, IBP, best mode with every tool, b_step_code 2 and
 * deadzone 0.3, b_frames 1, ltr_period 8, zero-order predictor, k from values (eq. 2 literally),
 * average bi-prediction, shared model, paper_version 0 (version 4). */
void hdmc_encode_options_default(hdmc_encode_options* options);

/* ------------------------------------------------------------------------------------------ */
/* Encoding                                                                                   */

/* Frame types. Values are written into the stream: never renumber. */
typedef enum hdmc_frame_type {
    HDMC_FRAME_I = 0,   /* intra: no reference */
    HDMC_FRAME_P = 1,   /* one reference (IPP, IBP anchors) */
    HDMC_FRAME_B = 2,   /* two references, never itself a reference */
    HDMC_FRAME_LTR = 3, /* long-term reference: predicted from the previous LTR (or the I frame) */
    HDMC_FRAME_STR = 4  /* short-term reference: predicted from the previous frame */
} hdmc_frame_type;

/* Returns the name of a frame type ("I", "P", "B", "LTR", "STR"), or "?". */
const char* hdmc_frame_type_name(hdmc_frame_type type);

/* Per-frame facts, reported by the encoder and by the decoder. */
typedef struct hdmc_frame_info {
    uint32_t index;           /* display index of the frame */
    uint32_t coding_order;    /* position of its packet in the stream */
    hdmc_frame_type type;     /* frame type */
    uint32_t reference_count; /* 0, 1 or 2 */
    uint32_t references[2];   /* display indices of the references */
    uint32_t payload_bytes;   /* bytes of the packet payload (excluding the packet header) */
    uint32_t golomb_k;        /* Golomb-Rice parameter used for the frame (0 with context coding) */
    uint32_t nonzero_count;   /* number of non-zero quantization indices */
    uint64_t symbol_count;    /* binary symbols (EOF included) through the range coder */
} hdmc_frame_info;

/* Returns an upper bound on the size of a stream hdmc_encode can produce for these counts. */
size_t hdmc_encode_bound(size_t vertex_count, size_t frame_count, size_t triangle_count);

/* Returns an upper bound on the bytes hdmc_encode allocates for these counts and options->mode,
 * beyond the caller's buffers and the stream itself: it holds every frame's reconstruction
 * (24 bytes per vertex and frame), and per vertex its working buffers (plus the whole-frame DCT
 * plan in paper mode, the mesh predictor in best mode), per triangle the connectivity coder's
 * and the predictor's tables. The stream is built in memory and copied to destination: add up
 * to twice its size while it grows (at most hdmc_encode_bound()). A caller with a memory budget
 * checks this before reading its frames (tests/test_hostile_stream.cpp measures it). Saturates
 * at SIZE_MAX. */
size_t hdmc_encoder_memory(size_t vertex_count, size_t frame_count, size_t triangle_count,
                           const hdmc_encode_options* options);

/* Encodes a dynamic mesh into one HDMC stream.
 * Returns HDMC_OK and sets *written, or a negative hdmc_result (nothing useful is written then).
 * destination: receives the stream; needs hdmc_encode_bound() bytes to be sure to suffice
 * destination_size: bytes available at destination
 * written: receives the stream size
 * positions: frame_count * vertex_count * 3 floats, frame-major; every value must be finite
 * vertex_count, frame_count: both >= 1 and within HDMC_MAX_*
 * indices: triangle_count * 3 vertex indices, each < vertex_count (may be NULL if triangle_count is
 * 0) options: coding options (see hdmc_encode_options_default) reconstruction: optional (NULL),
 * receives frame_count * vertex_count * 3 floats: exactly what a decoder will output, from the
 * encoder's closed loop frames: optional (NULL), receives frame_count entries indexed by display
 * index Errors: HDMC_ERROR_INVALID_ARGUMENT (bad options, non-finite input, index out of range),
 * HDMC_ERROR_LIMIT, HDMC_ERROR_BUFFER_TOO_SMALL, HDMC_ERROR_OUT_OF_MEMORY, and
 * HDMC_ERROR_INVALID_ARGUMENT when the progress callback asked to stop.
 * Time: O(F * (V + T) + T log T) in best mode whatever the vertex valences or repeated triangles
 * (O(F * V log V + T) in paper mode). */
hdmc_result hdmc_encode(unsigned char* destination, size_t destination_size, size_t* written,
                        const float* positions, size_t vertex_count, size_t frame_count,
                        const uint32_t* indices, size_t triangle_count,
                        const hdmc_encode_options* options, float* reconstruction,
                        hdmc_frame_info* frames);

/* ------------------------------------------------------------------------------------------ */
/* Decoding                                                                                   */

/* What a decoder keeps of each decoded frame as the reference for later frames (docs/FORMAT.md
 * 5.5); hdmc_decoder_decode_reconstruction returns it. */
typedef enum hdmc_reconstruction_domain {
    HDMC_DOMAIN_POSITIONS = 0,   /* 3V binary64 positions in axis order, index a * V + v (best
                                    mode; paper mode of versions 1 to 3) */
    HDMC_DOMAIN_COEFFICIENTS = 1 /* 3V binary64 DCT coefficients of those positions (paper mode,
                                    version 4 and later); positions = their inverse DCT */
} hdmc_reconstruction_domain;

typedef struct hdmc_stream_info {
    uint32_t version;             /* bitstream version */
    hdmc_mode mode;               /* coding mode */
    hdmc_structure structure;     /* prediction structure */
    uint32_t vertex_count;        /* V */
    uint32_t frame_count;         /* F */
    uint32_t triangle_count;      /* T */
    double step;                  /* quantizer step size */
    uint32_t b_frames;            /* IBP parameter */
    uint32_t ltr_period;          /* LTR parameter */
    hdmc_predictor predictor;     /* predictor */
    hdmc_k_source k_source;       /* eq. (2) reading */
    hdmc_bipred bipred;           /* B-frame combination */
    int separate_remainder_model; /* remainder model flag */
    uint32_t best_tools;          /* hdmc_best_tool bits the stream uses (0 in paper mode) */
    hdmc_reconstruction_domain domain; /* what the decoder's reference frames hold */
    size_t header_bytes;          /* bytes of the stream header */
    size_t connectivity_bytes;    /* bytes of the connectivity block, its header included */
    size_t total_bytes;           /* bytes of the whole stream */
} hdmc_stream_info;

/* Reads and checks the stream header and the packet framing (lengths, checksums, references)
 * without decoding any frame.
 * Returns HDMC_OK, or HDMC_ERROR_BAD_MAGIC, _UNSUPPORTED_VERSION, _TRUNCATED, _CORRUPT,
 * _CHECKSUM, _TRAILING_DATA, _LIMIT.
 * info: receives the header fields
 * data, size: the stream */
hdmc_result hdmc_read_info(hdmc_stream_info* info, const unsigned char* data, size_t size);

/* Decodes the triangle connectivity.
 * Beyond the caller's indices it allocates at most hdmc_decoder_memory() of the same info with
 * mode set to HDMC_MODE_BEST (traversal coding keeps O(V + T) state); a caller decoding untrusted
 * streams checks that, and index_count, against its budget first.
 * Returns HDMC_OK, or a negative hdmc_result as hdmc_read_info, or HDMC_ERROR_BUFFER_TOO_SMALL.
 * indices: receives triangle_count * 3 vertex indices
 * index_count: capacity of indices, in indices (not triangles) */
hdmc_result hdmc_decode_connectivity(uint32_t* indices, size_t index_count,
                                     const unsigned char* data, size_t size);

/* Decodes every frame into positions (frame_count * vertex_count * 3 floats, frame-major).
 * Returns HDMC_OK or a negative hdmc_result; on error the content of positions is unspecified.
 * position_count: capacity of positions, in floats; checked before the decoder allocates
 * anything that depends on V, so its memory (hdmc_decoder_memory) is O(position_count + T).
 * For untrusted streams prefer hdmc_decode_with_options with a max_memory. */
hdmc_result hdmc_decode(float* positions, size_t position_count, const unsigned char* data,
                        size_t size);

/* Streaming decoder: holds only the reconstructions that later frames still reference, so
 * its memory is O(V) for every structure; frames can be requested in any order. */
typedef struct hdmc_decoder hdmc_decoder;

/* Creates a decoder over data, which must outlive it (it is not copied).
 * Decoding every frame takes time O(F * (V + T) + T log T) in best mode whatever the vertex
 * valences or repeated triangles (the connectivity and the predictor are built once, O(T log T),
 * then a frame costs O(V + T)); O(F * V log V + T) in paper mode.
 * Returns HDMC_OK and sets *decoder, or a negative hdmc_result as hdmc_read_info. */
hdmc_result hdmc_decoder_create(hdmc_decoder** decoder, const unsigned char* data, size_t size);

/* Destroys a decoder; NULL is allowed. */
void hdmc_decoder_destroy(hdmc_decoder* decoder);

/* Returns the stream header of a decoder. */
const hdmc_stream_info* hdmc_decoder_info(const hdmc_decoder* decoder);

/* Fills *info for the frame with display index frame (its payload_bytes, type, references;
 * golomb_k, nonzero_count and symbol_count are filled once that frame has been decoded, 0 before).
 * Returns HDMC_OK or HDMC_ERROR_FRAME_RANGE. */
hdmc_result hdmc_decoder_frame_info(const hdmc_decoder* decoder, uint32_t frame,
                                    hdmc_frame_info* info);

/* Decodes the frame with display index frame into positions (vertex_count * 3 floats).
 * Consecutive frames reuse the decoder's references; any other frame is reached by decoding
 * only its reference chain (from the nearest I/LTR frame that is still held, or the start).
 * Returns HDMC_OK, HDMC_ERROR_FRAME_RANGE, HDMC_ERROR_BUFFER_TOO_SMALL, or a data error
 * (HDMC_ERROR_CORRUPT, HDMC_ERROR_MISSING_REFERENCE, HDMC_ERROR_OUT_OF_MEMORY).
 * position_count: capacity of positions, in floats */
hdmc_result hdmc_decoder_decode_frame(hdmc_decoder* decoder, uint32_t frame, float* positions,
                                      size_t position_count);

/* Decodes the frame with display index frame as hdmc_decoder_decode_frame does, but returns the
 * binary64 reconstruction the decoder keeps as that frame's reference, in the stream's
 * hdmc_stream_info.domain (3V values). In paper mode from version 4 and in best mode it is
 * exactly reproducible: every conforming decoder computes the same bits (docs/FORMAT.md 5.5,
 * the conformance rule); in paper mode of versions 1 to 3 it depends on the inverse DCT used.
 * Returns as hdmc_decoder_decode_frame.
 * values: receives 3V doubles, in index order (coefficient k, or position a * V + v)
 * value_count: capacity of values, in doubles */
hdmc_result hdmc_decoder_decode_reconstruction(hdmc_decoder* decoder, uint32_t frame,
                                               double* values, size_t value_count);

/* ------------------------------------------------------------------------------------------ */
/* Damaged streams                                                                            */

/* What the streaming decoder does with a lost or damaged frame packet (docs/FORMAT.md,
 * "Damaged streams"). A packet is damaged when its CRC-32 fails, its lengths do not frame it, or
 * its payload cannot be decoded; the header and the connectivity block are never concealed. */
typedef enum hdmc_concealment {
    HDMC_CONCEAL_NONE = 0,       /* damage is an error, exactly as hdmc_decoder_create (default) */
    HDMC_CONCEAL_REPEAT = 1,     /* a lost frame repeats the nearest earlier decoded frame */
    HDMC_CONCEAL_EXTRAPOLATE = 2 /* a lost frame is extrapolated linearly from the two nearest
                                    earlier decoded frames (repeat when only one exists) */
} hdmc_concealment;

/* How a decoded frame relates to the decode of the undamaged stream. */
typedef enum hdmc_frame_status {
    HDMC_FRAME_EXACT = 0,     /* bit-identical to the clean decode: its reference chain is intact */
    HDMC_FRAME_CONCEALED = 1, /* its packet was lost, damaged or undecodable: a concealment */
    HDMC_FRAME_DRIFTED = 2    /* decoded from its own packet on top of a concealed or drifted
                                 reference: close to, but not, the clean decode */
} hdmc_frame_status;

typedef struct hdmc_decoder_options {
    hdmc_concealment concealment; /* default HDMC_CONCEAL_NONE */
    /* Optional (NULL): display indices of frames whose packets are to be treated as lost even if
     * they arrived intact (a transport that knows what it dropped, or a loss simulation). Read
     * during hdmc_decoder_create_with_options only. Needs a concealment other than NONE. */
    const uint32_t* lost_frames;
    size_t lost_frame_count;
    /* Bytes the decoder may allocate, 0 = no limit (the default, as hdmc_decoder_create). A
     * stream for which hdmc_decoder_memory() exceeds it is refused with HDMC_ERROR_MEMORY_LIMIT
     * before any allocation that depends on V or T. The header's counts of frames and of raw
     * triangles are checked against the bytes that follow, but V cannot be: an all-zero frame
     * costs one byte for any V, so 40 bytes can honestly claim 2^24 vertices (gigabytes of
     * decoder state). A caller decoding untrusted streams should set this. */
    size_t max_memory;
} hdmc_decoder_options;

/* Fills options with the defaults: no concealment, no frame marked lost, no memory limit. */
void hdmc_decoder_options_default(hdmc_decoder_options* options);

/* Returns an upper bound on the bytes a decoder of a stream with these header fields allocates
 * over its whole life, with or without concealment, whatever frames are requested in whatever
 * order: O(V + T + F). Uses vertex_count, triangle_count, frame_count, mode and best_tools of
 * info (from hdmc_read_info, or filled by hand to plan ahead): 64 KB plus, per vertex, 1272
 * bytes in paper mode (the whole-frame DCT) or 733 in best mode, 444 per triangle in best mode
 * (paper mode never decodes the connectivity) and about 500 per frame. An upper bound: about
 * 2x and 3x the measured peak in paper and best mode (tests/test_hostile_stream.cpp).
 * hdmc_decode adds nothing to it but the caller's output. Saturates at SIZE_MAX. */
size_t hdmc_decoder_memory(const hdmc_stream_info* info);

/* Creates a decoder as hdmc_decoder_create does, with options.
 * With HDMC_CONCEAL_NONE it is hdmc_decoder_create. Otherwise only the 40-byte header and the
 * connectivity block must be intact (their errors are returned as by hdmc_read_info); damaged,
 * missing, duplicated or trailing packet bytes are skipped, the packet framing is re-found by
 * scanning for the next packet whose CRC verifies, and every frame without an intact packet is
 * concealed. hdmc_decoder_decode_frame then never returns a data error. The scan takes time
 * linear in size whatever the damage; a stream that needs it holds size / 16 bytes more (prefix
 * CRCs, beyond hdmc_decoder_memory()) during this call.
 * Returns HDMC_OK and sets *decoder, a header error, HDMC_ERROR_INVALID_ARGUMENT (unknown
 * concealment, lost frames with NONE), HDMC_ERROR_FRAME_RANGE (a lost frame >= frame_count),
 * HDMC_ERROR_TRUNCATED (with concealment: frame_count above max(4096, bytes after the
 * connectivity block)), HDMC_ERROR_MEMORY_LIMIT (hdmc_decoder_memory() > options->max_memory
 * != 0), or HDMC_ERROR_LIMIT (the packets keep more than HDMC_DECODER_MAX_LIVE decoded frames
 * referenced at once in decode order; the encoder's structures need at most 4).
 * data: must outlive the decoder (it is not copied)
 * options: may be NULL (the defaults) */
hdmc_result hdmc_decoder_create_with_options(hdmc_decoder** decoder, const unsigned char* data,
                                             size_t size, const hdmc_decoder_options* options);

/* A decoder keeps at most this many decoded frames that later packets still reference (plus
 * the frame just returned and a few spare buffers), which is what bounds its memory. */
#define HDMC_DECODER_MAX_LIVE 6

/* hdmc_decode with options: concealment (every frame is then returned, lost ones concealed) and
 * a memory limit. position_count is checked before anything is allocated. Returns as hdmc_decode
 * and hdmc_decoder_create_with_options. */
hdmc_result hdmc_decode_with_options(float* positions, size_t position_count,
                                     const unsigned char* data, size_t size,
                                     const hdmc_decoder_options* options);

/* Returns the status of a frame: final once hdmc_decoder_decode_frame has returned that frame;
 * before, the status predicted from the packet framing (a packet that turns out undecodable
 * can only make it worse). Without concealment every frame is HDMC_FRAME_EXACT.
 * Returns HDMC_OK or HDMC_ERROR_FRAME_RANGE. */
hdmc_result hdmc_decoder_frame_status(const hdmc_decoder* decoder, uint32_t frame,
                                      hdmc_frame_status* status);

/* What the decoder found wrong with the stream's packets (all zero for an intact stream). */
typedef struct hdmc_damage_info {
    uint32_t lost_frames; /* frames without an intact packet (marked lost included) */
    uint32_t marked_lost; /* of which marked lost through hdmc_decoder_options */
    uint32_t resyncs;     /* times the packet framing was lost and re-found by scanning */
    size_t damaged_bytes; /* packet bytes outside every intact packet */
} hdmc_damage_info;

/* Fills *damage for the decoder's stream. */
void hdmc_decoder_damage(const hdmc_decoder* decoder, hdmc_damage_info* damage);

/* Byte range of the whole packet (type byte to CRC) of the frame with display index frame,
 * for transports and loss simulations that drop or damage whole packets.
 * Returns HDMC_OK, HDMC_ERROR_FRAME_RANGE, or HDMC_ERROR_MISSING_REFERENCE (the frame has no
 * intact packet in this stream). */
hdmc_result hdmc_decoder_packet_range(const hdmc_decoder* decoder, uint32_t frame, size_t* offset,
                                      size_t* size);

/* ------------------------------------------------------------------------------------------ */
/* Metrics                                                                                    */

typedef struct hdmc_error_metrics {
    double rms; /* sqrt(mean over frames and vertices of the squared Euclidean vertex error) */
    double rms_coordinate; /* sqrt(mean over frames, vertices and axes of the squared error) =
                              rms/sqrt(3) */
    double max_error;      /* largest Euclidean vertex error */
    double kg; /* Karni-Gotsman: 100 * ||A - A~|| / ||A - E(A)||, E(A) = per-frame centroid */
    double bounding_box_diagonal; /* diagonal of the original's bounding box over all frames */
    double psnr;                  /* 20 * log10(bounding_box_diagonal / rms); +inf when rms is 0 */
} hdmc_error_metrics;

/* Measures the error of decoded against original (both frame_count * vertex_count * 3 floats).
 * Returns HDMC_OK or HDMC_ERROR_INVALID_ARGUMENT (zero counts). */
hdmc_result hdmc_measure_error(hdmc_error_metrics* metrics, const float* original,
                               const float* decoded, size_t vertex_count, size_t frame_count);

/* Returns bits per vertex per frame of a stream of the given size. */
double hdmc_bits_per_vertex_frame(size_t bytes, size_t vertex_count, size_t frame_count);

/* Interpolation used by the Bjontegaard measurements. */
typedef enum hdmc_bd_method {
    HDMC_BD_PCHIP = 0, /* piecewise cubic Hermite interpolation (JCT-VC CTC sheet) */
    HDMC_BD_CUBIC = 1  /* least-squares cubic polynomial fit (VCEG-M33) */
} hdmc_bd_method;

/* Bjontegaard delta rate of curve b relative to curve a, in percent (negative: b is smaller
 * at equal quality). Rates must be > 0; quality is any metric monotone in rate (PSNR, or RMS);
 * points may come in any order. The integral runs over the overlap of the quality ranges.
 * Returns HDMC_OK, or HDMC_ERROR_INVALID_ARGUMENT (fewer than 2 points, 4 for CUBIC, a rate
 * <= 0, duplicate quality values, or no overlap).
 * result: receives the delta rate in percent */
hdmc_result hdmc_bd_rate(double* result, const double* rate_a, const double* quality_a,
                         size_t count_a, const double* rate_b, const double* quality_b,
                         size_t count_b, hdmc_bd_method method);

/* Bjontegaard delta quality of curve b relative to curve a (mean difference of quality over
 * the overlap of log-rate ranges; with RMS as quality, negative means b has lower RMS).
 * Returns and errors as hdmc_bd_rate. */
hdmc_result hdmc_bd_quality(double* result, const double* rate_a, const double* quality_a,
                            size_t count_a, const double* rate_b, const double* quality_b,
                            size_t count_b, hdmc_bd_method method);

/* ------------------------------------------------------------------------------------------ */
/* Built-in sample                                                                            */

/* A dynamic mesh the library makes itself, for demos and tests: a closed tube of rings x
 * segments vertices plus two cap centres that twists and waves over time. Positions depend
 * only on the arguments (no randomness). */

/* Returns the vertex count of the sample: rings * segments + 2. */
size_t hdmc_sample_vertex_count(uint32_t rings, uint32_t segments);

/* Returns the triangle count of the sample: 2 * rings * segments. */
size_t hdmc_sample_triangle_count(uint32_t rings, uint32_t segments);

/* Generates the sample.
 * positions: receives frame_count * hdmc_sample_vertex_count() * 3 floats, frame-major
 * indices: receives hdmc_sample_triangle_count() * 3 indices
 * rings: >= 2; segments: >= 3; frame_count: >= 1 */
void hdmc_generate_sample(float* positions, uint32_t* indices, uint32_t rings, uint32_t segments,
                          uint32_t frame_count);

#ifdef __cplusplus
}
#endif

#endif /* HDMC_H */
