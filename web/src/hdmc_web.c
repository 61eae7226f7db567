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
 *     component, IEEE float round to nearest).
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
