// I-frame comparison: HDMC intra coding of one mesh versus Draco (Edgebreaker and sequential
// connectivity, position quantisation min_bits..max_bits), connectivity included in both.
// Draco runs at speed 3, the default of draco_encoder (-cl 7).

#include <cmath>

#include "draco_io.h"
#include "gltf_codec.h"

namespace hdmc::gltf {

namespace {

constexpr int kDracoSpeed = 3;

double rms_error(const float* a, const float* b, size_t vertex_count) {
    double s = 0;
    for (size_t i = 0; i < vertex_count * 3; ++i)
        s += (double(a[i]) - double(b[i])) * (double(a[i]) - double(b[i]));
    return std::sqrt(s / double(vertex_count));
}

} // namespace

std::vector<IFrameResult> compare_iframe(const float* positions, size_t vertex_count,
                                         const uint32_t* indices, size_t triangle_count,
                                         const std::vector<double>& steps, int min_bits,
                                         int max_bits, size_t max_memory) {
    std::vector<IFrameResult> out;
    std::vector<uint8_t> stream(hdmc_encode_bound(vertex_count, 1, triangle_count));
    std::vector<float> recon(vertex_count * 3);
    for (double step : steps) {
        hdmc_encode_options o;
        hdmc_encode_options_default(&o);
        o.step = step;
        size_t written = 0;
        hdmc_result r = hdmc_encode(stream.data(), stream.size(), &written, positions, vertex_count,
                                    1, indices, triangle_count, &o, recon.data(), nullptr);
        if (r != HDMC_OK) throw Error(std::string("HDMC intra coding: ") + hdmc_result_message(r));
        IFrameResult res;
        res.codec = "hdmc";
        res.step = step;
        res.bytes = written;
        res.rms = rms_error(positions, recon.data(), vertex_count);
        out.push_back(res);
    }
    detail::DracoAttribute pos;
    pos.name = "POSITION";
    pos.values.assign(positions, positions + vertex_count * 3);
    for (int edgebreaker = 1; edgebreaker >= 0; --edgebreaker)
        for (int bits = min_bits; bits <= max_bits; ++bits) {
            pos.bits = bits;
            detail::DracoEncoded enc;
            std::string error;
            if (!detail::draco_encode({pos}, vertex_count, indices, triangle_count,
                                      edgebreaker != 0, kDracoSpeed, true, false, max_memory, enc,
                                      error))
                throw Error(error);
            // Error per input vertex through the decoded order (a vertex Draco split into
            // several points counts once per point).
            const std::vector<float>& dp = enc.decoded.attributes[enc.ids["POSITION"]];
            double s = 0;
            for (size_t p = 0; p < enc.point_to_vertex.size(); ++p)
                for (int a = 0; a < 3; ++a) {
                    double e = double(dp[p * 3 + size_t(a)]) -
                               double(positions[enc.point_to_vertex[p] * 3 + size_t(a)]);
                    s += e * e;
                }
            IFrameResult res;
            res.codec = edgebreaker ? "draco-edgebreaker" : "draco-sequential";
            res.bits = bits;
            res.bytes = enc.bytes.size();
            res.rms =
                enc.point_to_vertex.empty() ? 0 : std::sqrt(s / double(enc.point_to_vertex.size()));
            out.push_back(res);
        }
    return out;
}

} // namespace hdmc::gltf
