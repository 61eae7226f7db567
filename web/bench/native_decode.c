/* Native reference for the browser decode timing (web/bench/README.md):
 *   native_decode STREAM.hdmc [REPEAT]
 * decodes the stream REPEAT times (default 20) with the streaming decoder, one frame after the
 * other, as the three.js plugin does, and prints the fastest and the median wall time in ms. */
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

int main(int argc, char** argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: native_decode STREAM.hdmc [REPEAT]\n");
        return 2;
    }
    int repeat = argc > 2 ? atoi(argv[2]) : 20;
    if (repeat < 1) repeat = 1;
    FILE* f = fopen(argv[1], "rb");
    if (!f) {
        perror(argv[1]);
        return 1;
    }
    fseek(f, 0, SEEK_END);
    long size = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char* data = malloc((size_t)size);
    if (!data || fread(data, 1, (size_t)size, f) != (size_t)size) {
        fprintf(stderr, "read failed\n");
        return 1;
    }
    fclose(f);
    double* times = malloc(sizeof(double) * (size_t)repeat);
    hdmc_stream_info info;
    for (int r = 0; r < repeat; ++r) {
        double t0 = now_ms();
        hdmc_decoder* d = NULL;
        int res = hdmc_decoder_create(&d, data, (size_t)size);
        if (res != HDMC_OK) {
            fprintf(stderr, "%s\n", hdmc_result_message(res));
            return 1;
        }
        info = *hdmc_decoder_info(d);
        size_t n = (size_t)info.vertex_count * 3;
        float* frame = malloc(n * sizeof(float));
        for (uint32_t i = 0; i < info.frame_count; ++i) {
            res = hdmc_decoder_decode_frame(d, i, frame, n);
            if (res != HDMC_OK) {
                fprintf(stderr, "%s\n", hdmc_result_message(res));
                return 1;
            }
        }
        free(frame);
        hdmc_decoder_destroy(d);
        times[r] = now_ms() - t0;
    }
    qsort(times, (size_t)repeat, sizeof(double), cmp);
    printf("{\"frames\": %u, \"vertices\": %u, \"bytes\": %ld, \"repeat\": %d, \"min_ms\": %.3f, "
           "\"median_ms\": %.3f}\n",
           info.frame_count, info.vertex_count, size, repeat, times[0], times[repeat / 2]);
    free(times);
    free(data);
    return 0;
}
