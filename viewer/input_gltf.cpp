// hdmc-view: glTF input through hdmc_gltf (gltf_ext/gltf_codec.h). Built only when that
// library is part of the build (see CMakeLists.txt).
//
// The viewer needs frames of one vertex set, so it takes one primitive with morph targets and
// plays what the file itself would play: its `weights` animation, sampled at the key times when
// every key is one-hot (a mesh cache: each key is a frame) and at 30 fps otherwise (blend
// shapes). Without an animation the targets are taken as the frames, in order. Each frame is
// base + sum of weight * target delta. An EXT_hdmc_morph_compression primitive plays its
// stream as stored instead: the stream's frames in order (frame 0 the base, frame t + 1
// target t), its bytes, step and structure.

#include <algorithm>
#include <cmath>
#include <tuple>

#include "cli.h" // decode_stream
#include "gltf_codec.h"
#include "input.h"

namespace hdmc::view {

namespace {

constexpr double kSampleFps = 30.0;
constexpr size_t kMaxFrames = 4000;

// Weights of track at time t (values only for CUBICSPLINE: a linear stand-in for the curve).
void weights_at(const gltf::WeightsTrack& track, size_t targets, double t, std::vector<float>& w) {
    w.assign(targets, 0.0f);
    const size_t keys = track.times.size();
    const size_t stride = track.interpolation == "CUBICSPLINE" ? 3 : 1;
    const size_t offset = stride == 3 ? 1 : 0; // in-tangent, value, out-tangent
    if (keys == 0 || track.values.size() < keys * targets * stride) return;
    auto key = [&](size_t k, size_t i) {
        return track.values[(k * stride + offset) * targets + i];
    };
    size_t k =
        std::upper_bound(track.times.begin(), track.times.end(), float(t)) - track.times.begin();
    if (k == 0 || k >= keys || track.interpolation == "STEP") {
        size_t at = k == 0 ? 0 : k - 1;
        for (size_t i = 0; i < targets; ++i)
            w[i] = key(at, i);
        return;
    }
    const double t0 = track.times[k - 1], t1 = track.times[k];
    const float u = t1 > t0 ? float((t - t0) / (t1 - t0)) : 0.0f;
    for (size_t i = 0; i < targets; ++i)
        w[i] = key(k - 1, i) + (key(k, i) - key(k - 1, i)) * u;
}

bool one_hot_keys(const gltf::WeightsTrack& track, size_t targets) {
    if (track.interpolation == "CUBICSPLINE" || track.values.size() < track.times.size() * targets)
        return false;
    for (size_t k = 0; k < track.times.size(); ++k) {
        int ones = 0;
        for (size_t i = 0; i < targets; ++i) {
            float v = track.values[k * targets + i];
            if (v == 1.0f)
                ++ones;
            else if (v != 0.0f)
                return false;
        }
        // A mesh cache has one target per key; only a first key may show the base (none).
        if (ones > 1 || (ones == 0 && k > 0)) return false;
    }
    return true;
}

// Frame f of primitive m as a player shows it with one-hot weights: base (f = 0) or base +
// target f - 1; `targets` empty shows the base throughout.
float shown(const std::vector<float>& base, const std::vector<float>& targets, size_t n, size_t f,
            size_t k) {
    return f && !targets.empty() ? base[k] + targets[(f - 1) * n + k] : base[k];
}

// The --original glTF of a compressed primitive p: the same primitive of that file, frame k =
// base + target k - 1, in the order of p's vertices (decoded: its stream's frames, decoded_normals
// its NORMAL stream's or empty). normals receives the original's normals when both have them.
std::shared_ptr<Sequence> original_from_gltf(const std::string& path, const gltf::MorphPrimitive& p,
                                             const std::vector<float>& decoded,
                                             const std::vector<float>& decoded_normals,
                                             std::vector<float>& normals) {
    gltf::MorphDocument doc;
    try {
        doc = gltf::load_morph_document(path, /*decode_targets=*/true);
    } catch (const std::exception& e) {
        throw InputError("--original " + std::string(e.what()));
    }
    const gltf::MorphPrimitive* o = nullptr;
    for (const gltf::MorphPrimitive& q : doc.primitives)
        if (q.mesh == p.mesh && q.primitive == p.primitive) o = &q;
    if (!o) throw InputError("--original " + path + ": " + p.where + " has no morph targets");
    // p as match_vertices reads it: the stream's frames as its targets.
    const size_t n = p.vertex_count * 3, F = p.target_count + 1;
    gltf::MorphPrimitive q;
    q.where = p.where;
    q.vertex_count = p.vertex_count;
    q.target_count = p.target_count;
    q.draco_base = p.draco_base;
    q.base = p.base;
    q.targets.resize(p.target_count * n);
    for (size_t k = 0; k < q.targets.size(); ++k)
        q.targets[k] = decoded[n + k] - p.base[k % n];
    if (!decoded_normals.empty() && p.normals.size() == n) {
        q.normals = p.normals;
        q.normal_targets.resize(p.target_count * n);
        for (size_t k = 0; k < q.normal_targets.size(); ++k)
            q.normal_targets[k] = decoded_normals[n + k] - p.normals[k % n];
    }
    std::vector<uint32_t> map;
    try {
        map = gltf::match_vertices(*o, q);
    } catch (const std::exception& e) {
        throw InputError(path + ": --original " + o->where + " does not match " + e.what());
    }
    auto s = std::make_shared<Sequence>();
    const size_t slash = path.find_last_of('/');
    s->name = slash == std::string::npos ? path : path.substr(slash + 1);
    s->vertex_count = p.vertex_count;
    s->frame_count = F;
    s->indices = p.indices;
    s->positions.resize(F * n);
    const size_t on = o->vertex_count * 3; // Draco may have split some of its vertices
    const bool with_normals = !q.normals.empty() && o->normals.size() == on;
    if (with_normals) normals.resize(F * n);
    for (size_t f = 0; f < F; ++f)
        for (size_t i = 0; i < p.vertex_count; ++i)
            for (size_t c = 0; c < 3; ++c) {
                const size_t from = map[i] * 3 + c, to = f * n + i * 3 + c;
                s->positions[to] = shown(o->base, o->targets, on, f, from);
                if (with_normals) normals[to] = shown(o->normals, o->normal_targets, on, f, from);
            }
    return s;
}

} // namespace

size_t normal_angles(const float* a, const float* b, size_t vertex_count, float* degrees,
                     double& sum, double& max) {
    size_t count = 0;
    for (size_t i = 0; i < vertex_count; ++i) {
        const double d = gltf::degrees_between(a + i * 3, b + i * 3);
        if (degrees) degrees[i] = d < 0 ? 0.0f : float(d);
        if (d < 0) continue; // no direction to compare
        sum += d;
        max = std::max(max, d);
        ++count;
    }
    return count;
}

std::shared_ptr<Sequence> load_gltf(const std::string& path, const std::string& display_name,
                                    const Sequence* original, const std::string& original_gltf) {
    gltf::MorphDocument doc;
    try {
        // Compressed targets stay undecoded here: they play from their stream.
        doc = gltf::load_morph_document(path, /*decode_targets=*/false);
    } catch (const std::exception& e) {
        throw InputError(e.what());
    }
    if (doc.primitives.empty())
        throw InputError(path + ": no mesh primitive with morph targets (nothing moves)");

    // The primitive to show: one that an animation drives, then the most targets, then the most
    // vertices. Of its animations, the one that moves the weights most (most non-zero values).
    auto track_of = [&](const gltf::MorphPrimitive& p) -> const gltf::WeightsTrack* {
        const gltf::WeightsTrack* found = nullptr;
        size_t found_score = 0;
        for (const gltf::WeightsTrack& t : doc.tracks) {
            if (t.mesh != p.mesh || t.times.empty()) continue;
            size_t score = 0;
            for (float x : t.values)
                score += x != 0.0f;
            if (!found || score > found_score) found = &t, found_score = score;
        }
        return found;
    };
    const gltf::MorphPrimitive* best = nullptr;
    for (const gltf::MorphPrimitive& p : doc.primitives) {
        if (p.target_count == 0 || p.vertex_count == 0 || p.indices.size() < 3) continue;
        auto rank = [&](const gltf::MorphPrimitive& q) {
            return std::make_tuple(track_of(q) != nullptr, q.target_count, q.vertex_count);
        };
        if (!best || rank(p) > rank(*best)) best = &p;
    }
    if (!best) throw InputError(path + ": no triangle primitive with morph targets");
    const gltf::MorphPrimitive& p = *best;
    if (p.compressed) {
        cli::Sequence decoded;
        try {
            decoded = cli::decode_stream(p.stream, path + ": " + p.where);
        } catch (const std::exception& e) {
            throw InputError(e.what());
        }
        if (decoded.vertex_count != p.vertex_count || decoded.frame_count != p.target_count + 1)
            throw InputError(path + ": " + p.where + ": the stream's counts do not match");
        // A delta stream's frames are relative to its frame 0: shown, they sit on the base.
        std::vector<float> offset;
        if (p.delta) {
            const size_t n = p.vertex_count * 3;
            offset.resize(n);
            for (size_t k = 0; k < n; ++k)
                offset[k] = p.base[k] - decoded.positions[k];
            for (size_t k = 0; k < decoded.positions.size(); ++k)
                decoded.positions[k] += offset[k % n];
        }
        cli::Sequence decoded_normals; // frame 0 the base's normals, frame t + 1 target t's
        if (!p.normal_stream.empty()) {
            try {
                decoded_normals =
                    cli::decode_stream(p.normal_stream, path + ": " + p.where + " NORMAL stream");
            } catch (const std::exception& e) {
                throw InputError(e.what());
            }
        }
        std::shared_ptr<Sequence> from_gltf;
        std::vector<float> original_normals;
        if (!original_gltf.empty()) {
            from_gltf = original_from_gltf(original_gltf, p, decoded.positions,
                                           decoded_normals.positions, original_normals);
            original = from_gltf.get();
        }
        auto s = std::make_shared<Sequence>();
        s->vertex_count = p.vertex_count;
        s->frame_count = decoded.frame_count;
        s->indices = p.indices;
        s->name = display_name + " " + p.where +
                  (p.mesh_name.empty() ? "" : " '" + p.mesh_name + "'") +
                  " (stored EXT_hdmc_morph_compression stream: frame 0 the base, frame k target k)";
        attach_stored(*s, std::vector<unsigned char>(p.stream.begin(), p.stream.end()),
                      std::move(decoded.positions), original, path);
        std::const_pointer_cast<EncodedStream>(s->stored)->offset = std::move(offset);
        if (!p.normal_stream.empty())
            attach_stored_normals(
                *s, std::vector<unsigned char>(p.normal_stream.begin(), p.normal_stream.end()),
                std::move(decoded_normals.positions),
                original_normals.empty() ? nullptr : &original_normals, path);
        return s;
    }
    const gltf::WeightsTrack* track = track_of(p);
    const size_t v = p.vertex_count, targets = p.target_count;
    if (p.targets.size() != targets * v * 3 || p.base.size() != v * 3)
        throw InputError(path + ": " + p.where + ": morph target data does not match its counts");

    std::vector<std::vector<float>> weights; // per frame
    std::string how;
    if (track) {
        const double start = track->times.front(), end = track->times.back();
        if (one_hot_keys(*track, targets)) {
            for (float t : track->times) {
                weights.emplace_back();
                weights_at(*track, targets, t, weights.back());
            }
            how = "mesh cache, one frame per key";
        } else {
            size_t n = size_t(std::lround((end - start) * kSampleFps)) + 1;
            n = std::clamp<size_t>(n, 2, kMaxFrames);
            for (size_t i = 0; i < n; ++i) {
                weights.emplace_back();
                weights_at(*track, targets, start + (end - start) * double(i) / double(n - 1),
                           weights.back());
            }
            how = "weights animation sampled at 30 fps";
        }
        if (!track->animation_name.empty()) how += ", animation '" + track->animation_name + "'";
    } else {
        for (size_t i = 0; i < targets; ++i) {
            weights.emplace_back(targets, 0.0f);
            weights.back()[i] = 1.0f;
        }
        how = "no animation: one frame per target";
    }
    if (weights.size() > kMaxFrames) weights.resize(kMaxFrames);

    auto s = std::make_shared<Sequence>();
    s->vertex_count = v;
    s->frame_count = weights.size();
    s->indices = p.indices;
    s->positions.resize(s->frame_count * v * 3);
    for (size_t f = 0; f < s->frame_count; ++f) {
        float* out = s->positions.data() + f * v * 3;
        std::copy(p.base.begin(), p.base.end(), out);
        for (size_t t = 0; t < targets; ++t) {
            const float w = weights[f][t];
            if (w == 0.0f) continue;
            const float* d = p.targets.data() + t * v * 3;
            for (size_t k = 0; k < v * 3; ++k)
                out[k] += w * d[k];
        }
    }
    if (p.normals.size() == v * 3 && p.normal_targets.size() == targets * v * 3) {
        // The same weights on the NORMAL deltas: what a player shows before normalising.
        s->normals.resize(s->frame_count * v * 3);
        for (size_t f = 0; f < s->frame_count; ++f) {
            float* out = s->normals.data() + f * v * 3;
            std::copy(p.normals.begin(), p.normals.end(), out);
            for (size_t t = 0; t < targets; ++t) {
                const float w = weights[f][t];
                if (w == 0.0f) continue;
                const float* d = p.normal_targets.data() + t * v * 3;
                for (size_t k = 0; k < v * 3; ++k)
                    out[k] += w * d[k];
            }
        }
        s->normal_step = gltf::EncodeOptions().normal_step;
    }
    s->name = display_name + " " + p.where + (p.mesh_name.empty() ? "" : " '" + p.mesh_name + "'") +
              " (" + how + ")";
    return s;
}

} // namespace hdmc::view
