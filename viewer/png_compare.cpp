// hdmc-png-compare: the check behind tests/viewer/headless_test.sh.
//
//   hdmc-png-compare A.png            exit 0 when A is not blank
//   hdmc-png-compare A.png B.png      exit 0 when A and B are both not blank and differ
//
// "Not blank": at least 1% of the pixels differ from the top-left (background) colour and the
// image has at least 16 distinct colours (a lit mesh has many; a cleared frame has one).
// "Differ": at least --min-diff (default 0.2%) of the pixels differ by more than 8 levels.

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <set>
#include <string>

#include <stb_image.h>

namespace {

struct Image {
    int w = 0, h = 0;
    unsigned char* rgb = nullptr;
    ~Image() { stbi_image_free(rgb); }
};

bool load(const char* path, Image& img) {
    int channels = 0;
    img.rgb = stbi_load(path, &img.w, &img.h, &channels, 3);
    if (!img.rgb) {
        std::fprintf(stderr, "hdmc-png-compare: %s: %s\n", path, stbi_failure_reason());
        return false;
    }
    return true;
}

bool not_blank(const char* path, const Image& img) {
    const size_t n = size_t(img.w) * img.h;
    size_t foreground = 0;
    std::set<unsigned> colours;
    for (size_t i = 0; i < n; ++i) {
        const unsigned char* p = img.rgb + i * 3;
        if (std::memcmp(p, img.rgb, 3) != 0) ++foreground;
        if (colours.size() < 100000) colours.insert(p[0] << 16 | p[1] << 8 | p[2]);
    }
    double fraction = double(foreground) / double(n);
    std::printf("%s: %dx%d, %.1f%% non-background pixels, %zu%s colours\n", path, img.w, img.h,
                100.0 * fraction, colours.size(), colours.size() >= 100000 ? "+" : "");
    if (fraction < 0.01 || colours.size() < 16) {
        std::fprintf(stderr, "hdmc-png-compare: %s looks blank\n", path);
        return false;
    }
    return true;
}

} // namespace

int main(int argc, char** argv) {
    double min_diff = 0.002;
    const char* paths[2] = {nullptr, nullptr};
    int count = 0;
    for (int i = 1; i < argc; ++i) {
        if (std::strcmp(argv[i], "--min-diff") == 0 && i + 1 < argc) {
            min_diff = std::atof(argv[++i]);
        } else if (count < 2 && argv[i][0] != '-') {
            paths[count++] = argv[i];
        } else {
            count = -1;
            break;
        }
    }
    if (count < 1) {
        std::fprintf(stderr, "usage: hdmc-png-compare A.png [B.png] [--min-diff FRACTION]\n");
        return 2;
    }
    Image a, b;
    if (!load(paths[0], a) || !not_blank(paths[0], a)) return 1;
    if (count == 1) return 0;
    if (!load(paths[1], b) || !not_blank(paths[1], b)) return 1;
    if (a.w != b.w || a.h != b.h) {
        std::printf("%s and %s differ in size\n", paths[0], paths[1]);
        return 0;
    }
    size_t n = size_t(a.w) * a.h, different = 0;
    for (size_t i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k)
            if (std::abs(int(a.rgb[i * 3 + k]) - int(b.rgb[i * 3 + k])) > 8) {
                ++different;
                break;
            }
    double fraction = double(different) / double(n);
    std::printf("%s vs %s: %.2f%% of the pixels differ\n", paths[0], paths[1], 100.0 * fraction);
    if (fraction < min_diff) {
        std::fprintf(stderr, "hdmc-png-compare: the images are (nearly) the same\n");
        return 1;
    }
    return 0;
}
