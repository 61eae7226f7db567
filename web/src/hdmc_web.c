/*
 * WebAssembly glue for libhdmc (web/build.sh links it with every lib .cpp file).
 *
 * The JS side (hdmc-decoder.mjs) calls the library's own decoder entry points (hdmc_read_info,
 * hdmc_decoder_*, hdmc_decode_connectivity, hdmc_result_message) directly; this file only adds
 * what is awkward to do from JS:
 *   - reading the header structs, whose wasm32 layout JS should not have to know, into a flat
 *     array of doubles;
 *   - decoding one frame and subtracting the glTF base in float32, in C, so a morph target is
 *     computed exactly as gltf_ext/gltf_codec.cpp computes it (decoded frame - base, per
 *     component, IEEE float round to nearest);
 *   - per-frame facts (hdmc_web_frame_info) for the streaming player (hdmc-mesh-cache.mjs), which
 *     keeps one decoder open for the whole playback and asks it for one frame at a time;
 *   - encoding (hdmc_web_encode): the options arrive as a flat array of doubles, for the same
 *     reason, and are checked here so that a JS caller gets HDMC_ERROR_INVALID_ARGUMENT instead
 *     of the library's asserts on misuse.
 */
#include <stddef.h>
#include <stdint.h>

#include <emscripten/emscripten.h>

#include "hdmc.h"

/* Number of doubles hdmc_web_*_info writes. */
#define HDMC_WEB_INFO_FIELDS 16

static void write_info(const hdmc_stream_info* info, double* out) {
    out[0] = info->version;
    out[1] = info->mode;
    out[2] = info->structure;
    out[3] = info->vertex_count;
    out[4] = info->frame_count;
    out[5] = info->triangle_count;
    out[6] = info->step;
    out[7] = info->b_frames;
    out[8] = info->ltr_period;
    out[9] = info->predictor;
    out[10] = info->k_source;
    out[11] = info->bipred;
    out[12] = info->separate_remainder_model;
    out[13] = (double)info->header_bytes;
    out[14] = (double)info->connectivity_bytes;
    out[15] = (double)info->total_bytes;
}

/* hdmc_read_info into out[HDMC_WEB_INFO_FIELDS]; returns a hdmc_result. */
EMSCRIPTEN_KEEPALIVE int hdmc_web_read_info(double* out, const unsigned char* data, size_t size) {
    hdmc_stream_info info;
    hdmc_result r = hdmc_read_info(&info, data, size);
    if (r == HDMC_OK) write_info(&info, out);
    return r;
}

/* The header of an open decoder into out[HDMC_WEB_INFO_FIELDS]. */
EMSCRIPTEN_KEEPALIVE void hdmc_web_decoder_info(double* out, const hdmc_decoder* decoder) {
    write_info(hdmc_decoder_info(decoder), out);
}

/* Creates a decoder; returns it, or NULL with the hdmc_result in *result. */
EMSCRIPTEN_KEEPALIVE hdmc_decoder* hdmc_web_decoder_create(int* result, const unsigned char* data,
                                                           size_t size) {
    hdmc_decoder* decoder = NULL;
    *result = hdmc_decoder_create(&decoder, data, size);
    return *result == HDMC_OK ? decoder : NULL;
}

/* Decodes frame `frame` into out (count floats = vertex_count * 3); when base is not NULL,
 * subtracts it (count floats) in float32, giving the glTF morph target of frame - 1.
 * Returns a hdmc_result. */
EMSCRIPTEN_KEEPALIVE int hdmc_web_decode_frame(float* out, size_t count, hdmc_decoder* decoder,
                                               uint32_t frame, const float* base) {
    hdmc_result r = hdmc_decoder_decode_frame(decoder, frame, out, count);
    if (r != HDMC_OK || base == NULL) return r;
    for (size_t i = 0; i < count; ++i)
        out[i] = out[i] - base[i];
    return HDMC_OK;
}

/* Number of doubles hdmc_web_frame_info writes. */
#define HDMC_WEB_FRAME_FIELDS 6

/* hdmc_decoder_frame_info into out[HDMC_WEB_FRAME_FIELDS]: type, coding order, reference count,
 * the two references, payload bytes; what a player needs to price a seek (the frames of the
 * reference chain back to the I frame) without knowing the struct's wasm32 layout.
 * Returns a hdmc_result. */
EMSCRIPTEN_KEEPALIVE int hdmc_web_frame_info(double* out, const hdmc_decoder* decoder,
                                             uint32_t frame) {
    hdmc_frame_info f;
    hdmc_result r = hdmc_decoder_frame_info(decoder, frame, &f);
    if (r != HDMC_OK) return r;
    out[0] = f.type;
    out[1] = f.coding_order;
    out[2] = f.reference_count;
    out[3] = f.references[0];
    out[4] = f.references[1];
    out[5] = f.payload_bytes;
    return HDMC_OK;
}

/* hdmc_decoder_memory of an open decoder's stream: the bound on what it allocates, reported by
 * the streaming player next to its own O(V) buffers. */
EMSCRIPTEN_KEEPALIVE double hdmc_web_decoder_memory(const hdmc_decoder* decoder) {
    return (double)hdmc_decoder_memory(hdmc_decoder_info(decoder));
}

/* Fields of the options array hdmc_web_encode reads, in this order. */
enum {
    OPT_STEP,
    OPT_STRUCTURE,
    OPT_MODE,
    OPT_B_FRAMES,
    OPT_LTR_PERIOD,
    OPT_PREDICTOR,
    OPT_K_SOURCE,
    OPT_BIPRED,
    OPT_SEPARATE_REMAINDER,
    OPT_BEST_TOOLS,
    OPT_B_STEP_CODE,
    OPT_DEADZONE,
    OPT_PAPER_VERSION,
    HDMC_WEB_OPTION_FIELDS
};

/* Writes the library defaults (hdmc_encode_options_default) into out[HDMC_WEB_OPTION_FIELDS], so
 * that JS never restates them. Returns HDMC_WEB_OPTION_FIELDS. */
EMSCRIPTEN_KEEPALIVE int hdmc_web_encode_defaults(double* out) {
    hdmc_encode_options o;
    hdmc_encode_options_default(&o);
    out[OPT_STEP] = o.step;
    out[OPT_STRUCTURE] = o.structure;
    out[OPT_MODE] = o.mode;
    out[OPT_B_FRAMES] = o.b_frames;
    out[OPT_LTR_PERIOD] = o.ltr_period;
    out[OPT_PREDICTOR] = o.predictor;
    out[OPT_K_SOURCE] = o.k_source;
    out[OPT_BIPRED] = o.bipred;
    out[OPT_SEPARATE_REMAINDER] = o.separate_remainder_model;
    out[OPT_BEST_TOOLS] = o.best_tools;
    out[OPT_B_STEP_CODE] = o.b_step_code;
    out[OPT_DEADZONE] = o.deadzone;
    out[OPT_PAPER_VERSION] = o.paper_version;
    return HDMC_WEB_OPTION_FIELDS;
}

/* A double that holds an integer a uint32_t can take (converting any other is undefined). */
static int is_uint32(double v) {
    return v >= 0 && v <= 4294967295.0 && v == (double)(uint32_t)v;
}

/* hdmc_encode with the options of in[HDMC_WEB_OPTION_FIELDS] (laid out as
 * hdmc_web_encode_defaults writes them). Returns HDMC_OK and sets *written, or a negative
 * hdmc_result: hdmc_encode's, or HDMC_ERROR_INVALID_ARGUMENT for an integer field that is not
 * an integer of uint32_t's range and for a missing buffer (where the library would assert).
 * reconstruction: optional (NULL), frame_count * vertex_count * 3 floats. */
EMSCRIPTEN_KEEPALIVE int hdmc_web_encode(unsigned char* destination, size_t destination_size,
                                         size_t* written, const float* positions,
                                         size_t vertex_count, size_t frame_count,
                                         const uint32_t* indices, size_t triangle_count,
                                         const double* in, float* reconstruction) {
    if (!destination || !written || !positions || !in || (triangle_count && !indices))
        return HDMC_ERROR_INVALID_ARGUMENT;
    for (int i = 0; i < HDMC_WEB_OPTION_FIELDS; ++i)
        if (i != OPT_STEP && i != OPT_DEADZONE && !is_uint32(in[i]))
            return HDMC_ERROR_INVALID_ARGUMENT;
    hdmc_encode_options o;
    hdmc_encode_options_default(&o);
    o.step = in[OPT_STEP];
    o.structure = (hdmc_structure)(uint32_t)in[OPT_STRUCTURE];
    o.mode = (hdmc_mode)(uint32_t)in[OPT_MODE];
    o.b_frames = (uint32_t)in[OPT_B_FRAMES];
    o.ltr_period = (uint32_t)in[OPT_LTR_PERIOD];
    o.predictor = (hdmc_predictor)(uint32_t)in[OPT_PREDICTOR];
    o.k_source = (hdmc_k_source)(uint32_t)in[OPT_K_SOURCE];
    o.bipred = (hdmc_bipred)(uint32_t)in[OPT_BIPRED];
    o.separate_remainder_model = in[OPT_SEPARATE_REMAINDER] != 0;
    o.best_tools = (uint32_t)in[OPT_BEST_TOOLS];
    o.b_step_code = (uint32_t)in[OPT_B_STEP_CODE];
    o.deadzone = in[OPT_DEADZONE];
    o.paper_version = (uint32_t)in[OPT_PAPER_VERSION];
    return hdmc_encode(destination, destination_size, written, positions, vertex_count, frame_count,
                       indices, triangle_count, &o, reconstruction, NULL);
}
