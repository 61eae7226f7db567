// hdmc-view: inputs that hold an HDMC stream (a .hdmc file, or a glTF primitive with
// EXT_hdmc_morph_compression): the stream plays as stored (see input.h).

#include <algorithm>
#include <cmath>

#include "cli.h" // read_file, decode_stream: the same checks and memory budget as `hdmc decode`
#include "encoder_thread.h"
#include "input.h"

namespace hdmc::view {

std::shared_ptr<EncodedStream> stored_stream(std::vector<unsigned char> bytes, const float* decoded,
                                             const Sequence* original, const std::string& name) {
    auto out = std::make_shared<EncodedStream>();
    out->stored = true;
    out->bytes = std::move(bytes);
    hdmc_result r = hdmc_read_info(&out->info, out->bytes.data(), out->bytes.size());
    if (r != HDMC_OK) throw InputError(name + ": " + hdmc_result_message(r));
    const hdmc_stream_info& info = out->info;
    // What re-creates this stream with the encoder, as far as the header tells; the deadzone is
    // not in it (the heat map's step scale says it assumes the default).
    hdmc_encode_options& o = out->options;
    hdmc_encode_options_default(&o);
    o.step = info.step;
    o.structure = info.structure;
    o.mode = info.mode;
    o.b_frames = std::max<uint32_t>(info.b_frames, 1);
    o.ltr_period = std::max<uint32_t>(info.ltr_period, 1);
    o.predictor = info.predictor;
    o.k_source = info.k_source;
    o.bipred = info.bipred;
    o.separate_remainder_model = info.separate_remainder_model;
    if (info.mode == HDMC_MODE_BEST) o.best_tools = info.best_tools;
    out->deadzone_known = false;

    hdmc_decoder* decoder = nullptr;
    r = hdmc_decoder_create(&decoder, out->bytes.data(), out->bytes.size());
    if (r != HDMC_OK) throw InputError(name + ": " + hdmc_result_message(r));
    const size_t v = info.vertex_count, f = info.frame_count;
    out->frames.resize(f);
    out->frame_bits.resize(f);
    for (uint32_t i = 0; i < f; ++i) {
        hdmc_decoder_frame_info(decoder, i, &out->frames[i]); // type and size need no decoding
        out->frame_bits[i] = float(out->frames[i].payload_bytes) * 8.0f;
    }
    hdmc_decoder_destroy(decoder);

    out->measured = original != nullptr;
    out->frame_rms.assign(f, 0.0f);
    out->frame_max_error.assign(f, 0.0f);
    if (original) {
        hdmc_measure_error(&out->metrics, original->positions.data(), decoded, v, f);
        for (size_t i = 0; i < f; ++i) {
            const float* a = original->frame(i);
            const float* b = decoded + i * v * 3;
            double sum = 0, worst = 0;
            for (size_t k = 0; k < v * 3; k += 3) {
                double dx = a[k] - b[k], dy = a[k + 1] - b[k + 1], dz = a[k + 2] - b[k + 2];
                double e2 = dx * dx + dy * dy + dz * dz;
                sum += e2;
                worst = std::max(worst, e2);
            }
            out->frame_rms[i] = float(std::sqrt(sum / double(v)));
            out->frame_max_error[i] = float(std::sqrt(worst));
        }
    }
    out->generation = next_stream_generation();
    return out;
}

void attach_stored(Sequence& s, std::vector<unsigned char> bytes, std::vector<float> decoded,
                   const Sequence* original, const std::string& name) {
    if (original) {
        if (original->vertex_count != s.vertex_count || original->frame_count != s.frame_count)
            throw InputError(name + ": the stream has " + std::to_string(s.frame_count) +
                             " frames x " + std::to_string(s.vertex_count) +
                             " vertices, but --original " + original->name + " has " +
                             std::to_string(original->frame_count) + " x " +
                             std::to_string(original->vertex_count));
        s.positions = original->positions;
        s.has_original = true;
        s.original_source = original->name;
    } else {
        s.positions = decoded;
        s.has_original = false;
    }
    s.stored = stored_stream(std::move(bytes), decoded.data(), original ? &s : nullptr, name);
}

void measure_normals(EncodedStream& out, const float* reference, const float* decoded, size_t v,
                     size_t f) {
    out.frame_max_degrees.assign(f, 0.0f);
    double sum = 0, worst = 0;
    size_t count = 0;
    for (size_t i = 0; i < f; ++i) {
        double frame_sum = 0, frame_max = 0;
        count += normal_angles(reference + i * v * 3, decoded + i * v * 3, v, nullptr, frame_sum,
                               frame_max);
        sum += frame_sum;
        worst = std::max(worst, frame_max);
        out.frame_max_degrees[i] = float(frame_max);
    }
    out.normal_mean_degrees = count ? sum / double(count) : 0;
    out.normal_max_degrees = worst;
    out.normal_measured = true;
}

void attach_stored_normals(Sequence& s, std::vector<unsigned char> bytes,
                           std::vector<float> decoded, const std::vector<float>* original,
                           const std::string& name) {
    auto st = std::make_shared<EncodedStream>(*s.stored);
    hdmc_result r = hdmc_read_info(&st->normal_info, bytes.data(), bytes.size());
    if (r != HDMC_OK) throw InputError(name + ": NORMAL stream: " + hdmc_result_message(r));
    const size_t n = s.vertex_count * 3 * s.frame_count;
    if (decoded.size() != n || (original && original->size() != n))
        throw InputError(name + ": the NORMAL stream's counts do not match the positions'");
    st->normal_bytes = std::move(bytes);
    s.normal_step = st->normal_info.step;
    if (original) {
        measure_normals(*st, original->data(), decoded.data(), s.vertex_count, s.frame_count);
        s.normals = *original;
        s.normals_original = true;
    } else {
        s.normals = std::move(decoded);
        s.normals_original = false;
    }
    s.stored = std::move(st);
}

std::shared_ptr<Sequence> load_hdmc(const std::string& path, const std::string& display_name,
                                    const Sequence* original) {
    std::vector<uint8_t> bytes;
    cli::Sequence decoded;
    try {
        bytes = cli::read_file(path, cli::kDefaultMaxMemory);
        decoded = cli::decode_stream(bytes, path);
    } catch (const std::exception& e) {
        throw InputError(e.what());
    }
    auto s = std::make_shared<Sequence>();
    s->name = display_name;
    s->vertex_count = decoded.vertex_count;
    s->frame_count = decoded.frame_count;
    s->indices = std::move(decoded.indices);
    if (s->indices.empty() && original) s->indices = original->indices; // points: draw its faces
    attach_stored(*s, std::vector<unsigned char>(bytes.begin(), bytes.end()),
                  std::move(decoded.positions), original, path);
    return s;
}

} // namespace hdmc::view
