/* Native reference for the WASM encode timing (web/bench/encoder.mjs):
 *   native_encode INPUT.raw OUT.hdmc STEP STRUCTURE MODE [REPEAT]
 * INPUT.raw: uint32 V, F, T (little-endian), then F * V * 3 float32 positions (frame-major) and
 * 3T uint32 indices. Encodes REPEAT times (default 5) in this process with the library defaults
 * but STEP, STRUCTURE (hdmc_structure) and MODE (hdmc_mode), writes the stream to OUT.hdmc and
 * prints the fastest and the median wall time of hdmc_encode in ms. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "hdmc.h"

static double now_ms(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec * 1e3 + t.tv_nsec / 1e6;
}

static int cmp(const void* a, const void* b) {
    double x = *(const double*)a, y = *(const double*)b;
    return x < y ? -1 : x > y;
}

static void* read_all(const char* path, size_t* size) {
    FILE* f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    void* p = malloc(n > 0 ? (size_t)n : 1);
    if (p && fread(p, 1, (size_t)n, f) != (size_t)n) {
        free(p);
        p = NULL;
    }
    fclose(f);
    *size = (size_t)n;
    return p;
}

int main(int argc, char** argv) {
    if (argc < 6) {
        fprintf(stderr, "usage: native_encode INPUT.raw OUT.hdmc STEP STRUCTURE MODE [REPEAT]\n");
        return 2;
    }
    size_t size = 0;
    uint32_t* in = read_all(argv[1], &size);
    if (!in || size < 12) {
        fprintf(stderr, "native_encode: cannot read %s\n", argv[1]);
        return 1;
    }
    size_t v = in[0], frames = in[1], t = in[2];
    if (size != 12 + frames * v * 12 + t * 12) {
        fprintf(stderr, "native_encode: %s: size does not match its counts\n", argv[1]);
        return 1;
    }
    const float* positions = (const float*)(in + 3);
    const uint32_t* indices = in + 3 + frames * v * 3;
    hdmc_encode_options o;
    hdmc_encode_options_default(&o);
    o.step = atof(argv[3]);
    o.structure = (hdmc_structure)atoi(argv[4]);
    o.mode = (hdmc_mode)atoi(argv[5]);
    int repeat = argc > 6 ? atoi(argv[6]) : 5;
    if (repeat < 1) repeat = 1;
    size_t bound = hdmc_encode_bound(v, frames, t), written = 0;
    unsigned char* out = malloc(bound);
    double* ms = malloc(sizeof(double) * (size_t)repeat);
    if (!out || !ms) return 1;
    for (int i = 0; i < repeat; ++i) {
        double t0 = now_ms();
        hdmc_result r = hdmc_encode(out, bound, &written, positions, v, frames, t ? indices : NULL,
                                    t, &o, NULL, NULL);
        ms[i] = now_ms() - t0;
        if (r != HDMC_OK) {
            fprintf(stderr, "native_encode: %s\n", hdmc_result_message(r));
            return 1;
        }
    }
    FILE* f = fopen(argv[2], "wb");
    if (!f || fwrite(out, 1, written, f) != written || fclose(f) != 0) {
        fprintf(stderr, "native_encode: cannot write %s\n", argv[2]);
        return 1;
    }
    qsort(ms, (size_t)repeat, sizeof(double), cmp);
    printf("%.3f %.3f %zu\n", ms[0], ms[repeat / 2], written);
    free(ms);
    free(out);
    free(in);
    return 0;
}
