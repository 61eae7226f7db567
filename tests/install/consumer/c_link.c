/* hdmc.h from C, linked with pkg-config --static (the C++ runtime comes from Libs.private). */
#include <hdmc.h>

#include <stdio.h>
#include <stdlib.h>

int main(void) {
    enum { RINGS = 2, SEGMENTS = 3, FRAMES = 4 };
    size_t v = hdmc_sample_vertex_count(RINGS, SEGMENTS),
           t = hdmc_sample_triangle_count(RINGS, SEGMENTS);
    float* positions = malloc(sizeof(float) * 3 * v * FRAMES);
    float* decoded = malloc(sizeof(float) * 3 * v * FRAMES);
    uint32_t* indices = malloc(sizeof(uint32_t) * 3 * t);
    size_t bound = hdmc_encode_bound(v, FRAMES, t), written = 0;
    unsigned char* stream = malloc(bound);
    hdmc_encode_options options;
    hdmc_result r;
    if (!positions || !decoded || !indices || !stream) return 1;
    hdmc_generate_sample(positions, indices, RINGS, SEGMENTS, FRAMES);
    hdmc_encode_options_default(&options);
    r = hdmc_encode(stream, bound, &written, positions, v, FRAMES, indices, t, &options, NULL,
                    NULL);
    if (r == HDMC_OK) r = hdmc_decode(decoded, 3 * v * FRAMES, stream, written);
    if (r != HDMC_OK) {
        fprintf(stderr, "c_link: %s\n", hdmc_result_message(r));
        return 1;
    }
    printf("c_link: %zu bytes\n", written);
    free(stream);
    free(indices);
    free(decoded);
    free(positions);
    return 0;
}
